#include "core/overlay.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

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

cv::Mat3b PaintLabelsOnRgb(const cv::Mat3b& rgb, const CameraIntrinsics& rgb_k,
                           const LabelImage& labels, const DepthImage& depth,
                           const CameraIntrinsics& depth_k, const Eigen::Isometry3d& rgb_from_depth,
                           double alpha) {
  if (labels.size() != depth.size() || rgb.cols != rgb_k.width || rgb.rows != rgb_k.height) {
    throw std::invalid_argument("PaintLabelsOnRgb: labels, depth and images do not fit");
  }
  cv::Mat1f nearest(rgb.size(), std::numeric_limits<float>::infinity());
  cv::Mat1b painted(rgb.size(), std::uint8_t{0});
  // The colour camera's pixels are larger or smaller than the depth camera's: splat to cover.
  const int radius = std::max(0, static_cast<int>(std::ceil(rgb_k.fx / depth_k.fx)) - 1);
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      const float z = depth(v, u);
      if (!(z > 0) || labels(v, u) == 0 || labels(v, u) > 3) continue;
      const Eigen::Vector3d p_in_rgb = rgb_from_depth * (depth_k.Ray(u, v) * z);
      if (!(p_in_rgb.z() > 0)) continue;
      const Eigen::Vector2d px = rgb_k.Project(p_in_rgb);
      const int cu = static_cast<int>(std::lround(px.x())),
                cv_ = static_cast<int>(std::lround(px.y()));
      for (int dv = -radius; dv <= radius; ++dv) {
        for (int du = -radius; du <= radius; ++du) {
          const int x = cu + du, y = cv_ + dv;
          if (x < 0 || y < 0 || x >= rgb.cols || y >= rgb.rows) continue;
          const auto depth_here = static_cast<float>(p_in_rgb.z());
          if (depth_here >= nearest(y, x)) continue;
          nearest(y, x) = depth_here;
          painted(y, x) = labels(v, u);
        }
      }
    }
  }
  cv::Mat3b out = rgb.clone();
  for (int y = 0; y < rgb.rows; ++y) {
    for (int x = 0; x < rgb.cols; ++x) {
      if (painted(y, x) == 0) continue;
      const cv::Vec3b color = LabelColor(static_cast<Label>(painted(y, x)));
      for (int i = 0; i < 3; ++i) {
        out(y, x)[i] =
            cv::saturate_cast<std::uint8_t>(alpha * color[i] + (1 - alpha) * rgb(y, x)[i]);
      }
    }
  }
  return out;
}

}  // namespace floorbench
