#include "tools/floorbench/mono_overlay.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/mono_features.h"

namespace floorbench::cli {
namespace {

const cv::Scalar kGreen(0, 200, 0), kRed(0, 0, 255), kOrange(0, 140, 255), kBlue(255, 120, 0),
    kGrey(170, 170, 170), kYellow(0, 220, 255);

cv::Mat3b ToBgr(const cv::Mat& image) {
  const cv::Mat1b grey = ToGrey(image);
  cv::Mat3b bgr;
  if (image.channels() == 3 && image.depth() == CV_8U) {
    bgr = image.clone();
  } else {
    cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  }
  return bgr;
}

// Ground green, not ground red, blended in; unknown pixels keep image 1.
void TintMask(const GroundMask& mask, cv::Mat3b* image) {
  if (mask.state.empty() || mask.state.size() != image->size()) return;
  constexpr float kAlpha = 0.35f;
  const cv::Vec3f green(0, 200, 0), red(0, 0, 255);
  for (int r = 0; r < image->rows; ++r) {
    for (int c = 0; c < image->cols; ++c) {
      const auto state = static_cast<MaskState>(mask.state(r, c));
      if (state == MaskState::kUnknown) continue;
      const cv::Vec3f tint = state == MaskState::kGround ? green : red;
      cv::Vec3b& px = (*image)(r, c);
      for (int ch = 0; ch < 3; ++ch) {
        px[ch] = cv::saturate_cast<uchar>((1 - kAlpha) * px[ch] + kAlpha * tint[ch]);
      }
    }
  }
}

void DrawTrack(const FeatureTrack& t, const cv::Scalar& colour, cv::Mat3b* image) {
  cv::line(*image, t.first, t.second, colour, 1, cv::LINE_AA);
  cv::drawMarker(
      *image,
      cv::Point(static_cast<int>(std::lround(t.first.x)), static_cast<int>(std::lround(t.first.y))),
      colour, cv::MARKER_CROSS, 7, 1);
}

// The floor's vanishing line: pixels x whose ray K⁻¹ x is level, g · K⁻¹ x = 0 with g the level
// frame's down axis in the camera.
void DrawHorizon(const CameraIntrinsics& k, const LevelRotation& r1, cv::Mat3b* image) {
  const Eigen::Vector3d g = r1.camera_from_level.col(1);
  Eigen::Matrix3d k_inverse;
  k_inverse << 1 / k.fx, 0, -k.cx / k.fx, 0, 1 / k.fy, -k.cy / k.fy, 0, 0, 1;
  const Eigen::Vector3d l = k_inverse.transpose() * g;  // l.x u + l.y v + l.z = 0
  const double w = image->cols, h = image->rows;
  cv::Point p1, p2;
  bool visible = false;
  const auto fits = [](double x) { return std::isfinite(x) && std::abs(x) < 1e6; };
  if (std::abs(l.y()) >= std::abs(l.x())) {
    const double v1 = -(l.z() - l.x() * w) / l.y(), v2 = -(l.z() + l.x() * 2 * w) / l.y();
    if (fits(v1) && fits(v2)) {
      p1 = cv::Point(static_cast<int>(-w), static_cast<int>(std::lround(v1)));
      p2 = cv::Point(static_cast<int>(2 * w), static_cast<int>(std::lround(v2)));
      visible = cv::clipLine(cv::Rect(0, 0, image->cols, image->rows), p1, p2);
    }
  } else {
    const double u1 = -(l.z() - l.y() * h) / l.x(), u2 = -(l.z() + l.y() * 2 * h) / l.x();
    if (fits(u1) && fits(u2)) {
      p1 = cv::Point(static_cast<int>(std::lround(u1)), static_cast<int>(-h));
      p2 = cv::Point(static_cast<int>(std::lround(u2)), static_cast<int>(2 * h));
      visible = cv::clipLine(cv::Rect(0, 0, image->cols, image->rows), p1, p2);
    }
  }
  if (visible) {
    cv::line(*image, p1, p2, kYellow, 2, cv::LINE_AA);
    const cv::Point right = p1.x > p2.x ? p1 : p2;
    cv::putText(*image, "horizon", right + cv::Point(-70, 16), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                kYellow, 1, cv::LINE_AA);
    return;
  }
  // Where the top centre pixel's ray points tells which side of the image the horizon is on.
  const bool above = g.dot(k_inverse * Eigen::Vector3d(w / 2, 0, 1)) > 0;
  cv::putText(*image, above ? "horizon above the image" : "horizon below the image",
              cv::Point(8, above ? 40 : image->rows - 10), cv::FONT_HERSHEY_SIMPLEX, 0.45, kYellow,
              1, cv::LINE_AA);
}

void DrawCaption(const MonoGroundResult& r, cv::Mat3b* image) {
  char caption[200];
  if (r.mono_status == MonoStatus::kOk) {
    std::snprintf(caption, sizeof caption, "%s ok  yaw %+.2f deg  forward %.3f h  %d/%zu ground",
                  std::string(HomographyMethodName(r.search.method)).c_str(), r.planar.yaw_left_deg,
                  r.planar.forward_over_height, r.search.inliers, r.tracks.size());
  } else {
    std::snprintf(caption, sizeof caption, "%s %s  %zu tracks",
                  std::string(HomographyMethodName(r.search.method)).c_str(),
                  std::string(MonoStatusName(r.mono_status)).c_str(), r.tracks.size());
  }
  const double scale = std::clamp(image->cols / 1100.0, 0.35, 1.0);
  const cv::Point at(6, static_cast<int>(18 * scale / 0.58));
  cv::putText(*image, caption, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 3,
              cv::LINE_AA);
  cv::putText(*image, caption, at, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(255, 255, 255), 1,
              cv::LINE_AA);
}

cv::Mat3b Draw(const cv::Mat& image1, const MonoGroundResult& r, const CameraIntrinsics* k,
               const LevelRotation* r1, const std::vector<FeatureOutcome>* outcomes) {
  cv::Mat3b out = ToBgr(image1);
  TintMask(r.mask, &out);
  if (k != nullptr) DrawHorizon(*k, *r1, &out);
  const bool ok = r.mono_status == MonoStatus::kOk;
  for (std::size_t i = 0; i < r.tracks.size(); ++i) {
    cv::Scalar colour = !ok ? kGrey : (r.ground[i] ? kGreen : kRed);
    if (outcomes != nullptr && i < outcomes->size()) {
      switch ((*outcomes)[i]) {
        case FeatureOutcome::kTruePositive:
          colour = kGreen;
          break;
        case FeatureOutcome::kFalsePositive:
          colour = kRed;
          break;
        case FeatureOutcome::kFalseNegative:
          colour = kOrange;
          break;
        case FeatureOutcome::kTrueNegative:
          colour = kBlue;
          break;
        case FeatureOutcome::kUndecidable:
        case FeatureOutcome::kMistracked:
          colour = kGrey;
          break;
      }
    }
    DrawTrack(r.tracks[i], colour, &out);
  }
  DrawCaption(r, &out);
  return out;
}

}  // namespace

cv::Mat3b MonoOverlay(const cv::Mat& image1, const MonoGroundResult& r) {
  return Draw(image1, r, nullptr, nullptr, nullptr);
}

cv::Mat3b MonoOverlay(const cv::Mat& image1, const MonoGroundResult& r, const CameraIntrinsics& k,
                      const LevelRotation& r1) {
  return Draw(image1, r, &k, &r1, nullptr);
}

cv::Mat3b MonoTruthOverlay(const cv::Mat& image1, const MonoGroundResult& r,
                           const CameraIntrinsics& k, const LevelRotation& r1,
                           const std::vector<FeatureOutcome>& outcomes) {
  return Draw(image1, r, &k, &r1, &outcomes);
}

}  // namespace floorbench::cli
