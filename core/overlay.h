// Pictures of a segmentation: labels painted over a depth colormap.
#pragma once

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "core/camera.h"
#include "core/types.h"

namespace floorbench {

// Depth as a colormap (near = warm), invalid black, spanning [min_m, max_m] (0 = from the frame).
cv::Mat3b ColorizeDepth(const DepthImage& depth, double min_m = 0, double max_m = 0,
                        int colormap = 20 /* cv::COLORMAP_TURBO */);

// Ground green, obstacle red, drop-off blue blended over the depth colormap; invalid dark grey.
cv::Mat3b RenderOverlay(const DepthImage& depth, const LabelImage& labels, double alpha = 0.55);

// Labels of a depth frame painted over the colour image of a second camera (the Kinect's RGB):
// each labelled pixel with depth is moved into the colour camera (rgb_from_depth), nearest
// surface first, and blended in with `alpha`; pixels nothing lands on keep their colour.
cv::Mat3b PaintLabelsOnRgb(const cv::Mat3b& rgb, const CameraIntrinsics& rgb_intrinsics,
                           const LabelImage& labels, const DepthImage& depth,
                           const CameraIntrinsics& depth_intrinsics,
                           const Eigen::Isometry3d& rgb_from_depth, double alpha = 0.45);

// The colour of each label in overlays (BGR), for legends.
cv::Vec3b LabelColor(Label label);

}  // namespace floorbench
