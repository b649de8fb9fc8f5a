#include "core/analytic_scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/depth_io.h"
#include "core/plane_detector.h"

namespace floorbench {
namespace {

const CameraIntrinsics kK = KinectV1DepthIntrinsics();
constexpr double kDeg = std::numbers::pi / 180.0;
const double kFb = kK.fx * 0.075;  // Kinect v1 focal length times baseline

AnalyticScene FarFloor() {
  AnalyticScene scene;
  scene.max_range_m = 100;
  return scene;
}

// Floor z-depth of row v at roll 0: h f / ((v - cy) cos p + f sin p); -1 above the horizon.
double FloorZ(double h, double pitch_deg, int v) {
  const double den = (v - kK.cy) * std::cos(pitch_deg * kDeg) + kK.fy * std::sin(pitch_deg * kDeg);
  return den > 0 ? h * kK.fy / den : -1;
}

// Closed form of the world direction of the camera ray through (u, v) at roll 0 and yaw 0:
// x_cam -> -X, y_cam -> (0, -cos p, -sin p), z_cam -> (0, -sin p, cos p).
Eigen::Vector3d WorldRay(double u, double v, double pitch_deg) {
  const double x = (u - kK.cx) / kK.fx, y = (v - kK.cy) / kK.fy;
  const double c = std::cos(pitch_deg * kDeg), s = std::sin(pitch_deg * kDeg);
  return {-x, -y * c - s, -y * s + c};
}

TEST(CameraPose, WorldFromCameraIsARotationWithTheDocumentedAxes) {
  for (double pitch : {0.0, 5.0, 20.0, 45.0, -10.0}) {
    const Eigen::Isometry3d t = CameraPose::FromRig(0.7, pitch).WorldFromCamera();
    const Eigen::Matrix3d r = t.linear();
    EXPECT_TRUE((r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-12));
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
    EXPECT_TRUE(t.translation().isApprox(Eigen::Vector3d(0, 0.7, 0), 1e-12));
    const double c = std::cos(pitch * kDeg), s = std::sin(pitch * kDeg);
    // Columns are the camera axes in the world (glTF: y up, +z forward at yaw 0, +x to the left).
    EXPECT_TRUE(r.col(0).isApprox(Eigen::Vector3d(-1, 0, 0), 1e-12)) << "pitch " << pitch;
    EXPECT_TRUE(r.col(1).isApprox(Eigen::Vector3d(0, -c, -s), 1e-12)) << "pitch " << pitch;
    EXPECT_TRUE(r.col(2).isApprox(Eigen::Vector3d(0, -s, c), 1e-12)) << "pitch " << pitch;
  }
}

TEST(CameraPose, PitchDownIsPositiveAndRollIsAboutTheOpticalAxis) {
  EXPECT_LT(CameraPose::FromRig(0.5, 30).WorldFromCamera().linear().col(2).y(), 0.0);  // looks down
  for (double roll : {-30.0, 10.0, 25.0}) {
    const Eigen::Matrix3d no_roll = CameraPose::FromRig(0.5, 20).WorldFromCamera().linear();
    const Eigen::Matrix3d rolled = CameraPose::FromRig(0.5, 20, roll).WorldFromCamera().linear();
    const Eigen::Matrix3d expected =
        no_roll * Eigen::AngleAxisd(roll * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    EXPECT_TRUE(rolled.isApprox(expected, 1e-12)) << "roll " << roll;
    EXPECT_TRUE(rolled.col(2).isApprox(no_roll.col(2), 1e-12));  // the optical axis stays put
  }
  // Positive roll at pitch 0: the camera's right (x) points downward.
  const Eigen::Matrix3d r = CameraPose::FromRig(0.5, 0, 15).WorldFromCamera().linear();
  EXPECT_NEAR(r.col(0).y(), -std::sin(15 * kDeg), 1e-12);
  // Yaw turns about world up, after pitch; the position is taken as given.
  CameraPose pose = CameraPose::FromRig(0.5, 20);
  pose.yaw_deg = 90;
  pose.x_m = 1.5;
  pose.z_m = -2;
  const Eigen::Isometry3d t = pose.WorldFromCamera();
  const Eigen::Matrix3d expected =
      Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitY()).toRotationMatrix() *
      CameraPose::FromRig(0.5, 20).WorldFromCamera().linear();
  EXPECT_TRUE(t.linear().isApprox(expected, 1e-12));
  EXPECT_TRUE(t.translation().isApprox(Eigen::Vector3d(1.5, 0.5, -2), 1e-12));
}

struct FloorCounts {
  int in_range = 0, too_near = 0, too_far = 0;
};

// Checks every pixel of a floor-only frame against FloorZ and the scene's range limits.
FloorCounts CheckFloor(const AnalyticScene& scene, double h, double pitch) {
  const AnalyticFrame frame = RenderAnalytic(scene, CameraPose::FromRig(h, pitch), kK);
  FloorCounts n;
  for (int v = 0; v < kK.height; ++v) {
    const double z = FloorZ(h, pitch, v);
    const bool near = z < scene.min_range_m - 1e-6;
    const bool far = z > scene.max_range_m + 1e-6;
    const bool inside = z > scene.min_range_m + 1e-6 && z < scene.max_range_m - 1e-6;
    for (int u = 0; u < kK.width; ++u) {
      // No surface above the horizon; below it the floor, labelled even when out of range.
      EXPECT_EQ(frame.labels(v, u), z < 0 ? 0 : ToByte(Label::kGround))
          << "h " << h << " pitch " << pitch << " at " << u << "," << v;
      if (z < 0 || near || far) {
        EXPECT_EQ(frame.depth(v, u), 0.f)
            << "h " << h << " pitch " << pitch << " at " << u << "," << v;
        n.too_near += z > 0 && near;
        n.too_far += far;
      } else if (inside) {
        EXPECT_NEAR(frame.depth(v, u), z, 1e-4)
            << "h " << h << " pitch " << pitch << " at " << u << "," << v;
        ++n.in_range;
      }
      if (::testing::Test::HasFailure()) return n;
    }
  }
  return n;
}

TEST(RenderAnalytic, FloorDepthMatchesClosedForm) {
  for (double h : {0.3, 0.6, 1.2}) {
    for (double pitch : {5.0, 20.0, 45.0}) {
      const FloorCounts n = CheckFloor(FarFloor(), h, pitch);
      EXPECT_GT(n.in_range, kK.width * 100) << "h " << h << " pitch " << pitch;
    }
  }
}

TEST(RenderAnalytic, RangeLimitsDropDepthButKeepLabel) {
  // 0.3 m, 20 deg: the nearest floor is at ~0.41 m and the horizon is inside the image.
  const FloorCounts n = CheckFloor(AnalyticScene{}, 0.3, 20);  // range 0.5 .. 4.5 m
  EXPECT_GT(n.too_near, 1000);
  EXPECT_GT(n.too_far, 1000);
  EXPECT_GT(n.in_range, 10000);
}

TEST(RenderAnalytic, RolledFloorMatchesGroundPlaneInverseDepth) {
  for (double roll : {-20.0, 8.0, 30.0}) {
    const double h = 0.8, pitch = 25;
    const AnalyticFrame frame = RenderAnalytic(FarFloor(), CameraPose::FromRig(h, pitch, roll), kK);
    const GroundPlane plane = GroundPlane::FromPose(h, pitch, roll, kK);
    int checked = 0;
    for (int v = 0; v < kK.height; ++v) {
      for (int u = 0; u < kK.width; ++u) {
        if (!(frame.depth(v, u) > 0.f)) continue;
        ASSERT_EQ(frame.labels(v, u), ToByte(Label::kGround));
        const double expected = plane.InverseDepth(u, v);
        ASSERT_NEAR(1.0 / frame.depth(v, u), expected, 1e-6 * expected)
            << "roll " << roll << " at " << u << "," << v;
        ++checked;
      }
    }
    EXPECT_GT(checked, kK.width * kK.height / 2) << "roll " << roll;
  }
}

TEST(RenderAnalytic, BoxFrontFaceHasExactDepthAndObstacleLabel) {
  const double h = 0.6, kZ = 2.0;
  AnalyticScene scene;
  scene.boxes = {{{-0.5, 0.0, kZ}, {0.5, 1.0, kZ + 0.4}}};
  const AnalyticFrame frame = RenderAnalytic(scene, CameraPose::FromRig(h, 0), kK);
  int on_face = 0;
  for (int v = 0; v < kK.height; ++v) {
    for (int u = 0; u < kK.width; ++u) {
      // Where the ray meets the plane z = kZ (pitch 0: x_world = -x, y_world = h - y).
      const double x = -(u - kK.cx) / kK.fx * kZ, y = h - (v - kK.cy) / kK.fy * kZ;
      if (std::abs(x) < 0.5 - 1e-6 && y > 1e-6 && y < 1.0 - 1e-6) {
        ASSERT_EQ(frame.depth(v, u), static_cast<float>(kZ)) << u << "," << v;
        ASSERT_EQ(frame.labels(v, u), ToByte(Label::kObstacle)) << u << "," << v;
        ++on_face;
      } else if (std::abs(x) > 0.5 + 1e-3) {
        ASSERT_NE(frame.labels(v, u), ToByte(Label::kObstacle)) << u << "," << v;
      }
    }
  }
  EXPECT_GT(on_face, 10000);
}

TEST(RenderAnalytic, PitIsDropOffWithItsBottomDepth) {
  const double h = 0.6, pitch = 20, kDepth = 0.3;
  AnalyticScene scene;
  scene.pits = {{-0.5, 0.5, 1.5, 2.5, kDepth}};
  const AnalyticFrame frame = RenderAnalytic(scene, CameraPose::FromRig(h, pitch), kK);
  int on_bottom = 0, in_pit = 0;
  for (int v = 0; v < kK.height; ++v) {
    for (int u = 0; u < kK.width; ++u) {
      const Eigen::Vector3d d = WorldRay(u, v, pitch);
      if (d.y() >= 0) continue;
      const Eigen::Vector3d floor = Eigen::Vector3d(0, h, 0) + (h / -d.y()) * d;
      const bool inside =
          std::abs(floor.x()) < 0.5 - 1e-6 && floor.z() > 1.5 + 1e-6 && floor.z() < 2.5 - 1e-6;
      const bool outside =
          std::abs(floor.x()) > 0.5 + 1e-3 || floor.z() < 1.5 - 1e-3 || floor.z() > 2.5 + 1e-3;
      if (outside) {
        ASSERT_EQ(frame.labels(v, u), ToByte(Label::kGround)) << u << "," << v;
      }
      if (!inside) continue;
      ++in_pit;
      ASSERT_EQ(frame.labels(v, u), ToByte(Label::kDropOff)) << u << "," << v;
      ASSERT_GT(frame.depth(v, u), h / -d.y());  // beyond the floor
      const double t = (h + kDepth) / -d.y();
      const Eigen::Vector3d bottom = Eigen::Vector3d(0, h, 0) + t * d;
      if (std::abs(bottom.x()) < 0.5 - 1e-6 && bottom.z() < 2.5 - 1e-6) {
        ASSERT_NEAR(frame.depth(v, u), t, 1e-5) << u << "," << v;
        ++on_bottom;
      }
    }
  }
  EXPECT_GT(in_pit, 1000);
  EXPECT_GT(on_bottom, 1000);
}

TEST(RenderAnalytic, InvalidPatchesZeroDepthOnly) {
  AnalyticScene scene;
  const AnalyticFrame clean = RenderAnalytic(scene, CameraPose::FromRig(0.6, 30), kK);
  const cv::Rect patch(100, 300, 50, 40), edge(620, 460, 100, 100);
  // Patches past the image edges are clipped; one wholly outside does nothing.
  scene.invalid_patches = {patch, edge, {-20, -20, 40, 30}, {700, 100, 10, 10}};
  const AnalyticFrame frame = RenderAnalytic(scene, CameraPose::FromRig(0.6, 30), kK);
  cv::Mat1b holes(kK.height, kK.width, std::uint8_t{0});
  for (const cv::Rect& r : {patch, cv::Rect(620, 460, 20, 20), cv::Rect(0, 0, 20, 10)}) {
    holes(r).setTo(255);
  }
  EXPECT_EQ(cv::countNonZero((clean.depth > 0.f) & holes), cv::countNonZero(holes));
  EXPECT_EQ(cv::countNonZero((frame.depth > 0.f) & holes), 0);
  EXPECT_EQ(cv::norm(frame.depth, clean.depth, cv::NORM_INF, ~holes), 0.0);  // elsewhere as is
  EXPECT_EQ(cv::norm(frame.labels, clean.labels, cv::NORM_INF), 0.0);        // labels untouched
}

TEST(AddKinectNoise, QuantizesDisparityToEighthPixel) {
  DepthImage depth = RenderAnalytic(AnalyticScene{}, CameraPose::FromRig(0.6, 20), kK).depth;
  const DepthImage original = depth.clone();
  KinectNoiseOptions options;
  options.sigma_disparity_px = 0;
  AddKinectNoise(options, kK, &depth);
  int checked = 0, changed = 0;
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      const double z0 = original(v, u), z = depth(v, u);
      if (z0 == 0) {
        ASSERT_EQ(z, 0.0);
        continue;
      }
      const double eighths = kFb / z * 8;
      ASSERT_NEAR(eighths, std::round(eighths), 1e-3) << u << "," << v;
      // Rounding the disparity moves depth by at most half a quantization step.
      ASSERT_LE(std::abs(z - z0), 0.5 * options.sensor.QuantizationStep(z0, kK.fx) * 1.01 + 1e-6);
      changed += z != z0;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100000);
  EXPECT_GT(changed, checked / 2);
}

double DepthStd(const DepthImage& depth) {
  cv::Scalar mean, stddev;
  cv::meanStdDev(depth, mean, stddev);
  return stddev[0];
}

TEST(AddKinectNoise, DepthStdMatchesDisparityNoise) {
  for (double z : {1.0, 2.3, 3.5}) {
    DepthImage depth(kK.height, kK.width, static_cast<float>(z));
    const KinectNoiseOptions options;  // sigma 0.07 px, quantized
    AddKinectNoise(options, kK, &depth);
    ASSERT_EQ(CountValid(depth), kK.width * kK.height);
    const double expected = z * z / kFb * std::sqrt(0.07 * 0.07 + (1.0 / 8) * (1.0 / 8) / 12);
    EXPECT_NEAR(DepthStd(depth), expected, 0.1 * expected) << "z " << z;
    // Without quantization only the Gaussian disparity noise remains.
    DepthImage raw(kK.height, kK.width, static_cast<float>(z));
    AddKinectNoise({.quantize = false, .seed = 7, .sensor = {}}, kK, &raw);
    EXPECT_NEAR(DepthStd(raw), z * z / kFb * 0.07, 0.1 * z * z / kFb * 0.07) << "z " << z;
  }
}

TEST(AddKinectNoise, SeedDeterminesTheNoise) {
  const DepthImage clean = RenderAnalytic(AnalyticScene{}, CameraPose::FromRig(0.6, 20), kK).depth;
  KinectNoiseOptions options;
  DepthImage a = clean.clone(), b = clean.clone(), c = clean.clone();
  AddKinectNoise(options, kK, &a);
  AddKinectNoise(options, kK, &b);
  options.seed = 8;
  AddKinectNoise(options, kK, &c);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::countNonZero(a != c), CountValid(clean) / 4);
  EXPECT_GT(cv::countNonZero(a != clean), CountValid(clean) / 2);
}

}  // namespace
}  // namespace floorbench
