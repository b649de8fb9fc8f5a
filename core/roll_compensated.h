// Kircali & Tek's A3: roll search by row-histogram peaks (eq. 2), then A2 on the rotated frame.
#pragma once

#include <vector>

#include "core/curve_detectors.h"

namespace floorbench {

struct RollCompensatedOptions {
  PitchCompensatedOptions pitch;  // A2, run in rotated rows
  double min_angle_deg = -30.0;
  double max_angle_deg = 30.0;
  double angle_step_deg = 2.0;
  double histogram_bin_m = 0.02;  // depth bin width of each row histogram
  // Rows and samples along them are taken every this many pixels while scoring angles: the score
  // needs the rows' histogram peaks, not every pixel, so no angle needs a full image warp.
  int search_stride_px = 4;
  // Every angle of the set is first scored from points every this many pixels voting into
  // rotated bands this tall; the refinement around the best one samples 1-px rotated rows.
  int coarse_stride_px = 8;
  // Rescores a quarter-step grid over the best angle's neighbours and interpolates the peak: a
  // roll left over by the 2-degree step costs A2 tens of percent of accuracy.
  bool refine = true;
  void Check() const;
};

// A2's fields and the roll search's, side by side: A3 is A2 on rotated rows.
template <typename V>
void Fields(V& v, RollCompensatedOptions& o) {
  Fields(v, o.pitch);
  v.Num("min_angle_deg", o.min_angle_deg, Between(-89, 89), "roll search: first angle");
  v.Num("max_angle_deg", o.max_angle_deg, Between(-89, 89), "roll search: last angle");
  v.Num("angle_step_deg", o.angle_step_deg, Above(0), "roll search: angle step");
  v.Num("histogram_bin_m", o.histogram_bin_m, Above(0), "depth bin of each row histogram");
  v.Int("search_stride_px", o.search_stride_px, AtLeast(1), "roll search: row and sample step");
  v.Int("coarse_stride_px", o.coarse_stride_px, AtLeast(1),
        "coarse scoring of every angle: sample step and band height");
  v.Bool("refine", o.refine, "rescore a quarter-step grid around the best angle");
}

struct RollSearch {
  std::vector<double> angles_deg;
  std::vector<double> scores;  // sum over rotated rows of each row histogram's peak count
  double best_deg = 0;
};

// Scores every angle of the set. Angle theta maps pixel offsets (x, y) from the principal point to
// the rotated row coordinate cy + sin(theta) x + cos(theta) y; theta equals the camera's roll.
RollSearch SearchRoll(const DepthImage& depth, const CameraIntrinsics& intrinsics,
                      const RollCompensatedOptions& options);

// A3. result.roll_deg is the roll found; labels are per original pixel (no image is warped).
CurveDetectionResult DetectRollCompensated(const DepthImage& depth,
                                           const CameraIntrinsics& intrinsics,
                                           const RollCompensatedOptions& options = {});

}  // namespace floorbench
