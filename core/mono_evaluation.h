// Scoring the monocular detector against the simulator's exact truth of a pair. Two views cannot
// tell a point off the floor whose true motion lies within a pixel or two of where the floor's
// homography sends it (a far obstacle; under pure rotation, every point): such features and
// pixels are "undecidable", scored by neither side and counted apart.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <vector>

#include "core/camera.h"
#include "core/fields.h"
#include "core/ground_homography.h"
#include "core/mono_detector.h"
#include "core/types.h"

namespace floorbench {

struct MonoScoringOptions {
  double min_parallax_px = 2.0;  // a non-floor point is decidable from this parallax on
  // A pair is a virtual-plane win when its model's inliers are mostly (> 50 %) not floor, or its
  // motion is off by more than these bounds.
  double max_yaw_error_deg = 1.0;
  double max_translation_error = 0.25;  // |Δ(forward, right)| over the true |(forward, right)|
  // A mixed plane: more than this share of the model's decidable inliers is off the floor (the
  // paper's "virtual plane that contains some ground points and some obstacle points").
  double max_mixed_share = 0.1;
  // A track whose frame-2 end is farther than this from where its point truly went is
  // mistracked: scored by neither side, counted apart.
  double max_track_error_px = 3.0;
  void Check() const { CheckFields(*this); }
};

template <typename V>
void Fields(V& v, MonoScoringOptions& o) {
  v.Num("min_parallax_px", o.min_parallax_px, AtLeast(0),
        "true parallax from which a non-floor point is decidable, px");
  v.Num("max_yaw_error_deg", o.max_yaw_error_deg, Above(0),
        "yaw error beyond which a pair counts as a virtual-plane win, deg");
  v.Num("max_translation_error", o.max_translation_error, Above(0),
        "translation error, relative to the true translation, beyond which a pair counts as a "
        "virtual-plane win");
  v.Num("max_mixed_share", o.max_mixed_share, Between(0, 1),
        "share of off-floor inliers beyond which a model is a mixed plane");
  v.Num("max_track_error_px", o.max_track_error_px, Above(0),
        "a track this far from its point's true position in image 2 is mistracked, px");
}

// The truth of one pair as the dataset holds it: view 1's exact labels and z-depth in the camera
// the pair was taken with, both poses and the floor.
struct PairGroundTruth {
  LabelImage labels;  // view 1
  DepthImage depth;   // view 1, exact z-depth, 0 where no surface
  Eigen::Isometry3d world_from_camera1 = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d world_from_camera2 = Eigen::Isometry3d::Identity();
  double floor_y = 0;
  CameraIntrinsics k;
};

// Per pixel of view 1: how far its true position in view 2 is from where the floor's homography
// sends it (px); 0 on the floor, the rotation-only transfer's distance where there is no surface.
cv::Mat1f ParallaxImage(const PairGroundTruth& truth, const Eigen::Matrix3d& floor_homography);

struct PairScore {
  bool ok = false;  // the detector returned a model
  MonoStatus status = MonoStatus::kOk;
  int tracks = 0;
  int true_positive = 0, false_positive = 0, false_negative = 0, true_negative = 0;
  int undecidable = 0;  // off the floor below min_parallax_px, or on a floor edge (mixed 3 x 3) //
                        // features off the floor with parallax below the bound
  int mistracked = 0;   // tracks off their point's true position by > max_track_error_px
  double inlier_precision = 0;  // of the winning model's decidable inliers
  bool virtual_plane = false;   // mostly-not-floor winner or motion beyond the bounds
  bool mixed_plane = false;     // more than max_mixed_share of the inliers off the floor
  PlanarMotion truth, found;
  double yaw_error_deg = 0, forward_error = 0, right_error = 0;  // |found - truth|
  // Dense mask over the pixels it decided and that are decidable.
  long mask_intersection = 0, mask_union = 0;
  long mask_decided = 0, mask_pixels = 0, mask_undecidable = 0;
  // The binary mask (unknown = not ground) over every decidable pixel.
  long mask_binary_intersection = 0, mask_binary_union = 0;
};

// Each track's verdict against the truth, in ScorePair's terms.
enum class FeatureOutcome {
  kTruePositive,
  kFalsePositive,
  kFalseNegative,
  kTrueNegative,
  kUndecidable,  // off the floor with parallax < min_parallax_px, or on a floor edge
  kMistracked,   // farther than max_track_error_px from where its point truly went
};

// One verdict per track of `result`; empty when it has no model.
std::vector<FeatureOutcome> ClassifyFeatures(const MonoGroundResult& result,
                                             const PairGroundTruth& truth,
                                             const MonoScoringOptions& options);

PairScore ScorePair(const MonoGroundResult& result, const PairGroundTruth& truth,
                    const MonoScoringOptions& options);

}  // namespace floorbench
