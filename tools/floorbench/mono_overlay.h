// Pictures of the monocular detector's result on image 1: the dense mask, the tracks, the horizon
// and a caption, for floorbench homography and its experiment.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "core/camera.h"
#include "core/ground_homography.h"
#include "core/mono_detector.h"
#include "core/mono_evaluation.h"

namespace floorbench::cli {

// Image 1 (grey made BGR) with the dense mask tinted where it decided (ground green, not ground
// red, unknown untouched), each track as a line from its frame-1 to its frame-2 position with a
// cross at frame 1 (ground green, not ground red; grey when the search found no model), and a
// caption: search method, status, yaw, forward / h, inliers / tracks.
cv::Mat3b MonoOverlay(const cv::Mat& image1, const MonoGroundResult& r);
// The same with the horizon of R1 (yellow; a note when it lies outside the image).
cv::Mat3b MonoOverlay(const cv::Mat& image1, const MonoGroundResult& r, const CameraIntrinsics& k,
                      const LevelRotation& r1);

// The experiment's picture: as MonoOverlay with the horizon, the crosses coloured by outcome:
// true positive green, false positive red, false negative orange, true negative blue,
// undecidable and mistracked grey (ClassifyFeatures, core/mono_evaluation.h).
cv::Mat3b MonoTruthOverlay(const cv::Mat& image1, const MonoGroundResult& r,
                           const CameraIntrinsics& k, const LevelRotation& r1,
                           const std::vector<FeatureOutcome>& outcomes);

}  // namespace floorbench::cli
