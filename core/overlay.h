// Pictures of a segmentation: labels painted over a depth colormap.
#pragma once

#include <opencv2/core.hpp>

#include "core/types.h"

namespace floorbench {

// Depth as a colormap (near = warm), invalid black, spanning [min_m, max_m] (0 = from the frame).
cv::Mat3b ColorizeDepth(const DepthImage& depth, double min_m = 0, double max_m = 0,
                        int colormap = 20 /* cv::COLORMAP_TURBO */);

// Ground green, obstacle red, drop-off blue blended over the depth colormap; invalid dark grey.
cv::Mat3b RenderOverlay(const DepthImage& depth, const LabelImage& labels, double alpha = 0.55);

// The colour of each label in overlays (BGR), for legends.
cv::Vec3b LabelColor(Label label);

}  // namespace floorbench
