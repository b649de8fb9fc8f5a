// The monocular ground detector of an image pair (Zhou & Li): features and tracks, the search for
// the ground's homography, per-feature ground labels, the robot's motion and the dense mask.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/fields.h"
#include "core/ground_homography.h"
#include "core/ground_mask.h"
#include "core/homography_search.h"
#include "core/mono_features.h"
#include "core/segmentation.h"

namespace floorbench {

struct MonoDetectorOptions {
  FeatureOptions features;
  HomographySearchOptions search;
  GroundMaskOptions mask;
  bool dense_mask = true;  // the per-pixel mask (and labels); off: features and motion only
  int min_features = 20;   // fewer corners in image 1: too_few_features
  void Check() const;
};

template <typename V>
void Fields(V& v, MonoDetectorOptions& o) {
  Nested(v, "features", o.features);
  Nested(v, "search", o.search);
  Nested(v, "mask", o.mask);
  v.Bool("dense_mask", o.dense_mask, "compute the dense ground mask");
  v.Int("min_features", o.min_features, Between(4, 100000), "fewer corners: too_few_features");
}

// labels: the dense mask as labels of image 1 (ground, obstacle = not ground, invalid = unknown);
// fit_rms: RMS symmetric transfer error of the ground features (px).
struct MonoGroundResult : SegmentationResult {
  MonoStatus mono_status = MonoStatus::kOk;
  int features = 0;
  std::vector<FeatureTrack> tracks;
  std::vector<char> ground;  // per track
  HomographySearchResult search;
  PlanarMotion planar;                       // from search.motion
  std::optional<double> forward_m, right_m;  // with R1's height
  GroundMask mask;                           // empty without dense_mask or on failure
  double features_ms = 0, tracking_ms = 0, search_ms = 0, mask_ms = 0, total_ms = 0;
};

// Images are grey or colour, of one size; k's size (when set) must be theirs (else InputError).
MonoGroundResult DetectGroundMono(const cv::Mat& image1, const cv::Mat& image2,
                                  const CameraIntrinsics& k, const LevelRotation& r1,
                                  const MonoDetectorOptions& options);

// The status of the depth detectors' kind for a monocular one (for SegmentationResult).
Status ToStatus(MonoStatus status);

}  // namespace floorbench
