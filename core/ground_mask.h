// The dense ground mask of a pair: image 2 warped into image 1 by the ground's pixel homography
// and compared with image 1 by zero-mean normalised cross-correlation in a local window, so that
// brightness and contrast changes do not matter and untextured floor votes neither way.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/fields.h"
#include "core/ground_homography.h"

namespace floorbench {

struct GroundMaskOptions {
  int window_px = 11;            // side of the local window, odd
  double min_ncc = 0.7;          // ground when the correlation is at least this
  double min_texture = 4.0;      // local standard deviation (grey levels) below which a pixel is
                                 // unknown: the comparison cannot tell there
  double horizon_margin = 0.02;  // pixels whose level ray has v below this are never ground
  void Check() const;
};

template <typename V>
void Fields(V& v, GroundMaskOptions& o) {
  v.Int("window_px", o.window_px, Between(3, 63), "local comparison window side, px (odd)");
  v.Num("min_ncc", o.min_ncc, Between(-1, 1), "correlation at or above which a pixel is ground");
  v.Num("min_texture", o.min_texture, AtLeast(0),
        "local grey-level std below which a pixel is unknown");
  v.Num("horizon_margin", o.horizon_margin, AtLeast(0),
        "pixels whose level ray has v below this are not ground");
}

// Values of the three-state mask.
enum class MaskState : std::uint8_t { kNotGround = 0, kUnknown = 128, kGround = 255 };

struct GroundMask {
  cv::Mat1b state;  // MaskState per pixel of image 1
  cv::Mat1f ncc;    // the correlation, NaN where it is not defined
  double milliseconds = 0;
  cv::Mat1b Binary() const;  // 255 ground, 0 not ground or unknown (ground_mask.png)
};

// 255 where the level ray r = R1ᵀ K⁻¹ (x, y, 1) of pixel (x, y) points forward (r.z > 1e-9) and
// below the horizon by more than `margin`: r.y / r.z > margin (the level frame's y is down).
cv::Mat1b BelowHorizonMask(const CameraIntrinsics& k, const LevelRotation& r1, int width,
                           int height, double margin);

// `ground_homography` maps pixels of image 1 to image 2 (the floor's H, 1 -> 2); image 2 is
// sampled at H x, bilinearly. Its scale is taken with the sign that makes det H > 0 (true of a
// plane seen from two cameras on the same side of it); then w = (H x).z > 0 in front of view 2. Per
// pixel of image 1, in this order:
//   outside `below_horizon` (255 where the pixel's level ray points below the horizon by
//   horizon_margin, BelowHorizonMask; empty = everywhere)          -> kNotGround;
//   some pixel of its window maps behind view 2 (w <= 0) or outside image 2   -> kUnknown;
//   its window's grey-level std below min_texture in image 1 or in warped image 2 -> kUnknown;
//   zero-mean NCC of the two windows >= min_ncc -> kGround, else kNotGround.
// `ncc` holds the correlation wherever it is defined (valid and textured), NaN elsewhere. Windows
// at the border of image 1 are completed by reflection. Throws InputError for empty or differently
// sized images or mask, or a non-finite homography. Thread-safe: each calling thread keeps its
// scratch images (about 8 MB at 640 x 480).
GroundMask ComputeGroundMask(const cv::Mat1b& first, const cv::Mat1b& second,
                             const Eigen::Matrix3d& ground_homography,
                             const cv::Mat1b& below_horizon, const GroundMaskOptions& options);

}  // namespace floorbench
