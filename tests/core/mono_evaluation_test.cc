#include "core/mono_evaluation.h"

#include <gtest/gtest.h>

namespace floorbench {
namespace {

Eigen::Isometry3d Pose(double x, double z, double yaw_deg) {
  CameraPose pose = CameraPose::FromRig(0.6, 25, 0);
  pose.x_m = x;
  pose.z_m = z;
  pose.yaw_deg = yaw_deg;
  return pose.WorldFromCamera();
}

// A floor seen from 0.6 m at pitch 25, with a box face 1.5 m ahead filling rows 100..199 of
// columns 200..399; exact z-depth and labels in closed form.
PairGroundTruth Truth() {
  PairGroundTruth t;
  t.k = CameraIntrinsics{};
  t.world_from_camera1 = Pose(0, 0, 0);
  t.world_from_camera2 = Pose(-0.01, 0.1, 2);
  t.depth = DepthImage(t.k.height, t.k.width, 0.f);
  t.labels = LabelImage(t.k.height, t.k.width, ToByte(Label::kInvalid));
  const Eigen::Matrix3d camera_from_world = t.world_from_camera1.linear().transpose();
  for (int r = 0; r < t.k.height; ++r) {
    for (int c = 0; c < t.k.width; ++c) {
      const Eigen::Vector3d ray = t.world_from_camera1.linear() * t.k.Ray(c, r);
      if (c >= 200 && c < 400 && r >= 100 && r < 200) {
        const Eigen::Vector3d hit = t.world_from_camera1.translation() + 1.5 / ray.z() * ray;
        t.depth(r, c) = static_cast<float>(
            (camera_from_world * (hit - t.world_from_camera1.translation())).z());
        t.labels(r, c) = ToByte(Label::kObstacle);
      } else if (ray.y() < 0) {
        t.depth(r, c) = static_cast<float>(0.6 / -ray.y());  // z-depth: the ray has z = 1
        t.labels(r, c) = ToByte(Label::kGround);
      }
    }
  }
  return t;
}

TEST(ParallaxImage, ZeroOnTheFloorAndLargeOnANearBoxFace) {
  const PairGroundTruth t = Truth();
  const PairTruth pair = TruePair(t.world_from_camera1, t.world_from_camera2, 0, t.k);
  const cv::Mat1f parallax = ParallaxImage(t, pair.homography);
  EXPECT_LT(parallax(400, 320), 1e-3);  // floor, up to the float depth's rounding
  EXPECT_LT(parallax(300, 50), 1e-3);
  EXPECT_GT(parallax(150, 300), 2.0);  // the box face is off the floor's motion
  // The same through ProjectWithDepth, pixel by pixel.
  const Eigen::Vector2d seen = *ProjectWithDepth({300, 150}, t.depth(150, 300),
                                                 t.world_from_camera1, t.world_from_camera2, t.k);
  const Eigen::Vector2d floor = (pair.homography * Eigen::Vector3d(300, 150, 1)).hnormalized();
  EXPECT_NEAR(parallax(150, 300), (seen - floor).norm(), 1e-3);
}

MonoGroundResult Result(const PairGroundTruth& t, bool box_is_ground) {
  MonoGroundResult r;
  r.mono_status = MonoStatus::kOk;
  const PairTruth pair = TruePair(t.world_from_camera1, t.world_from_camera2, 0, t.k);
  r.planar = pair.planar;
  // Tracked exactly: each to where its point truly goes.
  auto track = [&](float u, float v) {
    const Eigen::Vector2d seen = *ProjectWithDepth({u, v}, t.depth(int(v), int(u)),
                                                   t.world_from_camera1, t.world_from_camera2, t.k);
    return FeatureTrack{cv::Point2f(u, v), cv::Point2f(seen.x(), seen.y())};
  };
  for (int i = 0; i < 10; ++i) {  // floor features, called ground
    r.tracks.push_back(track(100 + 40 * i, 400));
    r.ground.push_back(1);
  }
  for (int i = 0; i < 5; ++i) {  // box features
    r.tracks.push_back(track(220 + 30 * i, 150));
    r.ground.push_back(box_is_ground);
  }
  return r;
}

TEST(ScorePair, CountsDecidableFeaturesAndFlagsAVirtualPlane) {
  const PairGroundTruth t = Truth();
  const PairScore good = ScorePair(Result(t, false), t, {});
  EXPECT_EQ(good.true_positive, 10);
  EXPECT_EQ(good.true_negative, 5);
  EXPECT_EQ(good.false_positive + good.false_negative + good.undecidable, 0);
  EXPECT_FALSE(good.virtual_plane);
  EXPECT_NEAR(good.yaw_error_deg, 0, 1e-12);

  const PairScore mixed = ScorePair(Result(t, true), t, {});
  EXPECT_EQ(mixed.false_positive, 5);
  EXPECT_NEAR(mixed.inlier_precision, 10.0 / 15, 1e-12);
  EXPECT_FALSE(mixed.virtual_plane);  // mostly floor, right motion
  EXPECT_TRUE(mixed.mixed_plane);     // but a third of its inliers are the box's
  EXPECT_FALSE(good.mixed_plane);

  MonoGroundResult slow = Result(t, false);
  const double step = std::hypot(good.truth.forward_over_height, good.truth.right_over_height);
  slow.planar.forward_over_height -= 0.3 * step;  // beyond max_translation_error = 25 % of it
  EXPECT_TRUE(ScorePair(slow, t, {}).virtual_plane);

  MonoGroundResult off = Result(t, false);
  off.planar.yaw_left_deg += 1.5;  // beyond max_yaw_error_deg = 1
  EXPECT_TRUE(ScorePair(off, t, {}).virtual_plane);

  MonoGroundResult lost = Result(t, false);
  lost.tracks[0].second.x += 5;  // beyond max_track_error_px = 3
  const PairScore with_lost = ScorePair(lost, t, {});
  EXPECT_EQ(with_lost.mistracked, 1);
  EXPECT_EQ(with_lost.true_positive, 9);

  MonoScoringOptions strict;
  strict.min_parallax_px = 1e5;  // nothing off the floor is decidable now
  EXPECT_EQ(ScorePair(Result(t, true), t, strict).undecidable, 5);
}

TEST(ScorePair, FailedPairsAreNotScored) {
  const PairGroundTruth t = Truth();
  MonoGroundResult r = Result(t, false);
  r.mono_status = MonoStatus::kPureRotation;
  const PairScore s = ScorePair(r, t, {});
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.true_positive + s.false_negative, 0);
  EXPECT_EQ(s.status, MonoStatus::kPureRotation);
}

}  // namespace
}  // namespace floorbench
