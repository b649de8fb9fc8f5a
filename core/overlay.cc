#include "core/overlay.h"

#include <opencv2/imgproc.hpp>

namespace floorbench {

cv::Vec3b LabelColor(Label label) {
  switch (label) {
    case Label::kGround:
      return {60, 200, 60};
    case Label::kObstacle:
      return {40, 40, 230};
    case Label::kDropOff:
      return {230, 120, 20};
    case Label::kInvalid:
      break;
  }
  return {50, 50, 50};
}

cv::Mat3b ColorizeDepth(const DepthImage& depth, double min_m, double max_m, int colormap) {
  const cv::Mat1b valid = depth > 0.f;
  if (min_m <= 0 && max_m <= 0 && cv::countNonZero(valid) > 0) {
    cv::minMaxLoc(depth, &min_m, &max_m, nullptr, nullptr, valid);
  }
  if (max_m <= min_m) max_m = min_m + 1.0;
  cv::Mat1b scaled;
  depth.convertTo(scaled, CV_8U, -255.0 / (max_m - min_m), 255.0 * max_m / (max_m - min_m));
  cv::Mat3b colored;
  cv::applyColorMap(scaled, colored, colormap);
  colored.setTo(cv::Scalar(0, 0, 0), ~valid);
  return colored;
}

cv::Mat3b RenderOverlay(const DepthImage& depth, const LabelImage& labels, double alpha) {
  // A near-neutral colormap under the labels keeps their colours readable.
  const cv::Mat3b base = ColorizeDepth(depth, 0, 0, cv::COLORMAP_BONE);
  cv::Mat3b out(depth.size());
  for (int r = 0; r < depth.rows; ++r) {
    for (int c = 0; c < depth.cols; ++c) {
      const Label label = static_cast<Label>(labels(r, c) <= 3 ? labels(r, c) : 0);
      const cv::Vec3b color = LabelColor(label);
      if (label == Label::kInvalid) {
        out(r, c) = color;
        continue;
      }
      for (int i = 0; i < 3; ++i) {
        out(r, c)[i] =
            cv::saturate_cast<std::uint8_t>(alpha * color[i] + (1 - alpha) * base(r, c)[i]);
      }
    }
  }
  return out;
}

}  // namespace floorbench
