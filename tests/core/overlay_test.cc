// Labels painted into a second camera land where the closed-form projection puts them.
#include "core/overlay.h"

#include <gtest/gtest.h>

namespace floorbench {
namespace {

TEST(Overlay, LabelsLandWhereTheColourCameraSeesThem) {
  const CameraIntrinsics depth_k = KinectV1DepthIntrinsics();
  CameraIntrinsics rgb_k = depth_k;
  rgb_k.fx = rgb_k.fy = 525;
  // A wall 2 m ahead; an obstacle patch on it, the rest ground, the right quarter without depth.
  DepthImage depth(480, 640, 2.f);
  depth.colRange(480, 640).setTo(0.f);
  LabelImage labels(480, 640, ToByte(Label::kGround));
  labels(cv::Rect(300, 200, 40, 40)).setTo(ToByte(Label::kObstacle));
  // The colour camera 2.5 cm along +x: points move 2.5 cm left in its frame.
  Eigen::Isometry3d rgb_from_depth = Eigen::Isometry3d::Identity();
  rgb_from_depth.translation() = Eigen::Vector3d(-0.025, 0, 0);
  const cv::Mat3b grey(480, 640, cv::Vec3b(100, 100, 100));
  const cv::Mat3b out = PaintLabelsOnRgb(grey, rgb_k, labels, depth, depth_k, rgb_from_depth, 1.0);
  // The patch's centre (319.5, 219.5) in depth pixels is X = 0 m, Y = -0.069 m at z = 2.
  const auto to_rgb = [&](double u, double v) {
    const Eigen::Vector3d p = rgb_from_depth * (depth_k.Ray(u, v) * 2.0);
    return rgb_k.Project(p);
  };
  const Eigen::Vector2d centre = to_rgb(319.5, 219.5);
  EXPECT_NEAR(centre.x(), 319.5 - 525 * 0.025 / 2, 1e-9);
  EXPECT_EQ(out(static_cast<int>(centre.y()), static_cast<int>(centre.x())),
            LabelColor(Label::kObstacle));
  const Eigen::Vector2d ground = to_rgb(100, 400);
  EXPECT_EQ(out(static_cast<int>(ground.y()), static_cast<int>(ground.x())),
            LabelColor(Label::kGround));
  const Eigen::Vector2d empty = to_rgb(600, 240);  // no depth there: the colour image shows
  EXPECT_EQ(out(static_cast<int>(empty.y()), static_cast<int>(empty.x())),
            cv::Vec3b(100, 100, 100));
  // The patch's edges move with the projection, to within a pixel.
  const Eigen::Vector2d left = to_rgb(299.5, 219.5), right = to_rgb(339.5, 219.5);
  const int row = static_cast<int>(centre.y());
  EXPECT_EQ(out(row, static_cast<int>(left.x()) + 1), LabelColor(Label::kObstacle));
  EXPECT_EQ(out(row, static_cast<int>(left.x()) - 2), LabelColor(Label::kGround));
  EXPECT_EQ(out(row, static_cast<int>(right.x()) - 2), LabelColor(Label::kObstacle));
  EXPECT_EQ(out(row, static_cast<int>(right.x()) + 2), LabelColor(Label::kGround));
}

}  // namespace
}  // namespace floorbench
