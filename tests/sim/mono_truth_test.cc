// The RGB camera's exact truth in a rendered dataset (rgb_depth_gt, rgb_labels, world_from_rgb,
// rgb_intrinsics.yaml) against closed-form geometry: ray-plane and ray-box depths, and the
// floor's homography between two frames (core/ground_homography.h) against the depth's parallax.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string>

#include "core/camera.h"
#include "core/ground_homography.h"
#include "core/sequence.h"
#include "sim/dataset.h"
#include "tests/testing/meshes.h"
#include "tests/testing/temp_dir_test.h"

namespace floorbench::sim {
namespace {

constexpr float kFloorY = 0.1f;  // not 0, so that a height measured from y = 0 shows
constexpr float kHalf = 10.f;    // the floor is a square of 20 m: rays past it see nothing
const Eigen::Vector3d kBoxLo(-0.2, kFloorY, 2.0), kBoxHi(0.4, kFloorY + 0.5, 2.4);

// The surface a ray hits first, in closed form.
struct Hit {
  Label label = Label::kInvalid;
  double t = 0;  // along a ray with camera z = 1: the z-depth
};

// Slab test against the box; infinity when the ray misses it.
double BoxDistance(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double near = 0, far = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double t0 = (kBoxLo[a] - o[a]) / d[a], t1 = (kBoxHi[a] - o[a]) / d[a];
    near = std::max(near, std::min(t0, t1));
    far = std::min(far, std::max(t0, t1));
  }
  return near <= far ? near : std::numeric_limits<double>::infinity();
}

Hit TrueHit(const Eigen::Isometry3d& world_from_rgb, const CameraIntrinsics& k, int u, int v) {
  const Eigen::Vector3d o = world_from_rgb.translation();
  const Eigen::Vector3d d = world_from_rgb.linear() * k.Ray(u, v);
  Hit hit;
  if (d.y() < 0) {
    const double t = (kFloorY - o.y()) / d.y();
    const Eigen::Vector3d p = o + t * d;
    if (std::abs(p.x()) < kHalf && std::abs(p.z()) < kHalf) hit = {Label::kGround, t};
  }
  const double box = BoxDistance(o, d);
  if (box < std::numeric_limits<double>::infinity() && (hit.t == 0 || box < hit.t)) {
    hit = {Label::kObstacle, box};
  }
  return hit;
}

class MonoTruthTest : public test::TempDirTest {
 protected:
  // Two frames of a floor with a box on it; the robot moves 0.3 m forward, 0.1 m left and turns
  // 5 degrees; the RGB camera sits off the depth camera, slightly rotated; the rig rolls a little.
  void SetUp() override {
    test::TempDirTest::SetUp();
    scene_.meshes = {test::Quad({-kHalf, kFloorY, -kHalf}, {-kHalf, kFloorY, kHalf},
                                {kHalf, kFloorY, kHalf}, {kHalf, kFloorY, -kHalf}, Label::kGround),
                     test::Box(kBoxLo.cast<float>(), kBoxHi.cast<float>(), Label::kObstacle)};
    scene_.floor_y = kFloorY;
    Shot shot;
    shot.scene = &scene_;
    shot.scene_path = "box_on_floor";
    shot.rig.height_m = 0.6;
    shot.rig.pitch_deg = 22;
    shot.rig.roll_deg = 2;
    shot.rig.yaw_offset_deg = 1;
    shot.rig.rgb.intrinsics = ScaledIntrinsics(KinectV1RgbIntrinsics(), 0.25);  // 160 x 120
    shot.rig.rgb.supersample = 1;
    shot.rig.rgb.offset_in_depth_m = {0.03, -0.01, 0.002};
    shot.rig.rgb.rotation_deg = {0.5, -1.0, 2.0};
    shot.trajectory.robot = {{0, 0, 0}, {0.1, 0.3, 5}};
    RenderJob job;
    job.depth_intrinsics = ScaledIntrinsics(KinectV1DepthIntrinsics(), 0.125);
    ASSERT_EQ(RenderSequence({shot}, job, dir_.string()), 2);
    sequence_ = ReadSequence(Path("sequence.json"));
    k_ = ReadIntrinsics(Path("rgb_intrinsics.yaml"));
    for (int i = 0; i < 2; ++i) {
      const std::string name = "00000" + std::to_string(i);
      depth_[i] = cv::imread(Path("rgb_depth_gt/" + name + ".exr"), cv::IMREAD_UNCHANGED);
      labels_[i] = cv::imread(Path("rgb_labels/" + name + ".png"), cv::IMREAD_UNCHANGED);
      ASSERT_EQ(depth_[i].type(), CV_32FC1);
      ASSERT_EQ(labels_[i].type(), CV_8UC1);
      ASSERT_EQ(depth_[i].cols, k_.width);
      ASSERT_EQ(depth_[i].rows, k_.height);
    }
  }

  Eigen::Isometry3d WorldFromRgb(int frame) const {
    return *sequence_.frames[static_cast<std::size_t>(frame)].world_from_rgb;
  }

  Scene scene_;
  Sequence sequence_;
  CameraIntrinsics k_;
  cv::Mat1f depth_[2];
  cv::Mat1b labels_[2];
};

TEST_F(MonoTruthTest, DepthAndLabelsAreTheRaysFirstHit) {
  ASSERT_TRUE(sequence_.rgb_truth);
  EXPECT_EQ(k_.width, 160);
  EXPECT_EQ(k_.fx, sequence_.shots[0].rgb_camera->intrinsics.fx);
  for (int i = 0; i < 2; ++i) {
    int counts[3] = {0, 0, 0};
    for (int v = 0; v < k_.height; ++v) {
      for (int u = 0; u < k_.width; ++u) {
        const Hit hit = TrueHit(WorldFromRgb(i), k_, u, v);
        ASSERT_EQ(labels_[i](v, u), ToByte(hit.label)) << "frame " << i << " at " << u << ", " << v;
        // float32 in the file, and Embree's single-precision rays
        ASSERT_NEAR(depth_[i](v, u), hit.t, 2e-6 * hit.t)
            << "frame " << i << " at " << u << ", " << v;
        ++counts[std::min(2, static_cast<int>(ToByte(hit.label)))];
      }
    }
    // Every kind of pixel is in view: sky above the horizon, floor, box.
    EXPECT_GT(counts[0], 50) << i;
    EXPECT_GT(counts[1], k_.width * k_.height / 2) << i;
    EXPECT_GT(counts[2], 200) << i;
  }
}

TEST_F(MonoTruthTest, FloorPixelsMoveByTheTrueHomographyAndObstaclePixelsDoNot) {
  const PairTruth truth = TruePair(WorldFromRgb(0), WorldFromRgb(1), kFloorY, k_);
  EXPECT_NEAR(truth.height_m, WorldFromRgb(0).translation().y() - kFloorY, 1e-12);
  // The rig turns with the robot: the level frames turn by the robot's 5 degrees exactly.
  EXPECT_NEAR(truth.planar.yaw_left_deg, 5.0, 1e-9);
  double worst_floor = 0, worst_floor_exr = 0, least_obstacle = 1e9;
  int floor = 0, obstacle = 0;
  for (int v = 0; v < k_.height; ++v) {
    for (int u = 0; u < k_.width; ++u) {
      const int label = labels_[0](v, u);
      if (label == 0) continue;
      const Eigen::Vector2d x(u, v);
      const Eigen::Vector3d h = truth.homography * x.homogeneous();
      const Eigen::Vector2d by_homography = h.hnormalized();
      const Hit hit = TrueHit(WorldFromRgb(0), k_, u, v);
      const std::optional<Eigen::Vector2d> exact =
          ProjectWithDepth(x, hit.t, WorldFromRgb(0), WorldFromRgb(1), k_);
      const std::optional<Eigen::Vector2d> from_file =
          ProjectWithDepth(x, depth_[0](v, u), WorldFromRgb(0), WorldFromRgb(1), k_);
      ASSERT_TRUE(exact && from_file);
      if (label == ToByte(Label::kGround)) {
        ++floor;
        worst_floor = std::max(worst_floor, (*exact - by_homography).norm());
        worst_floor_exr = std::max(worst_floor_exr, (*from_file - by_homography).norm());
        continue;
      }
      // A point well above the floor shows parallax against the floor's motion.
      const Eigen::Vector3d p = WorldFromRgb(0) * (hit.t * k_.Ray(u, v));
      if (p.y() - kFloorY < 0.2) continue;
      ++obstacle;
      least_obstacle = std::min(least_obstacle, (*from_file - by_homography).norm());
    }
  }
  ASSERT_GT(floor, 5000);
  ASSERT_GT(obstacle, 100);
  EXPECT_LT(worst_floor, 1e-6);
  // The file's float32 depth costs a few millionths of a pixel.
  EXPECT_LT(worst_floor_exr, 1e-4);
  EXPECT_GT(least_obstacle, 0.5);
}

}  // namespace
}  // namespace floorbench::sim
