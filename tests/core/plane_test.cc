#include <gtest/gtest.h>

#include <cmath>

#include "core/plane_detector.h"
#include "tests/core/scenes.h"

namespace floorbench {
namespace {

using test::Accuracy;
using test::ClutteredRoom;

const CameraIntrinsics kK = KinectV1DepthIntrinsics();

// Labels of the band of half-width `band_m` (metres of height) around the true plane.
LabelImage TruePlaneBand(const DepthImage& depth, const CameraPose& pose, double band_m) {
  const GroundPlane plane = GroundPlane::FromPose(pose.height_m, pose.pitch_deg, pose.roll_deg, kK);
  LabelImage labels(depth.size(), 0);
  for (int v = 0; v < depth.rows; ++v) {
    for (int u = 0; u < depth.cols; ++u) {
      const double z = depth(v, u);
      if (z <= 0) continue;
      const double height = pose.height_m * (1 - z * plane.InverseDepth(u, v));
      labels(v, u) = std::abs(height) <= band_m ? 1 : (height > 0 ? 2 : 3);
    }
  }
  return labels;
}

TEST(GroundPlane, FromPoseMatchesRenderedFloorAndRoundTrips) {
  const CameraPose pose = CameraPose::FromRig(0.7, 30, -12);
  const GroundPlane plane = GroundPlane::FromPose(0.7, 30, -12, kK);
  EXPECT_NEAR(plane.height_m, 0.7, 1e-12);
  EXPECT_NEAR(plane.pitch_deg, 30, 1e-9);
  EXPECT_NEAR(plane.roll_deg, -12, 1e-9);
  // The up vector is the world's +y seen from the camera.
  const Eigen::Vector3d up = pose.WorldFromCamera().linear().transpose() * Eigen::Vector3d::UnitY();
  EXPECT_LT((plane.up_in_camera - up).norm(), 1e-12);
  AnalyticScene floor;
  floor.max_range_m = 100;
  const AnalyticFrame frame = RenderAnalytic(floor, pose, kK);
  int checked = 0;
  for (int v = 0; v < kK.height; v += 7) {
    for (int u = 0; u < kK.width; u += 7) {
      if (frame.depth(v, u) <= 0) continue;
      EXPECT_NEAR(1.0 / frame.depth(v, u), plane.InverseDepth(u, v), 1e-5 / frame.depth(v, u));
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(PlaneDetector, RecoversHeightPitchRollOnNoiseFreeFrames) {
  // A camera 1.2 m up needs some pitch to see more floor than box tops.
  const std::pair<double, double> rigs[] = {{0.3, 0},  {0.3, 15}, {0.6, 0}, {0.6, 20},
                                            {0.6, 45}, {1.2, 25}, {1.2, 45}};
  for (const auto& [height, pitch] : rigs) {
    {
      for (double roll : {-25.0, 0.0, 18.0}) {
        const CameraPose pose = CameraPose::FromRig(height, pitch, roll);
        const AnalyticFrame frame = RenderAnalytic(ClutteredRoom(), pose, kK);
        const PlaneDetectionResult result = DetectPlane(frame.depth, kK);
        ASSERT_TRUE(result.ok()) << result.message << " at " << height << ", " << pitch << ", "
                                 << roll;
        EXPECT_NEAR(result.plane.height_m, height, 0.01);
        EXPECT_NEAR(result.plane.pitch_deg, pitch, 0.5);
        EXPECT_NEAR(result.plane.roll_deg, roll, 0.5);
        EXPECT_TRUE(result.reliable);
        // The sensor band is sized for noise; on exact depth it still labels box bases within
        // a few millimetres of the floor as ground, which costs about 1%.
        EXPECT_GE(Accuracy(result.labels, frame.labels), 0.98)
            << height << " m, " << pitch << ", " << roll;
      }
    }
  }
}

TEST(PlaneDetector, StaysAccurateWithKinectNoiseAndBeatsConstantBandCeiling) {
  KinectNoiseOptions noise;
  for (const CameraPose& pose : {CameraPose::FromRig(0.5, 20, 0), CameraPose::FromRig(0.8, 30, 10),
                                 CameraPose::FromRig(1.0, 40, -20)}) {
    AnalyticFrame frame = RenderAnalytic(ClutteredRoom(), pose, kK);
    AddKinectNoise(noise, kK, &frame.depth);
    ++noise.seed;
    const PlaneDetectionResult result = DetectPlane(frame.depth, kK);
    ASSERT_TRUE(result.ok()) << result.message;
    const double accuracy = Accuracy(result.labels, frame.labels);
    EXPECT_GE(accuracy, 0.98);
    EXPECT_NEAR(result.plane.height_m, pose.height_m, 0.02);
    EXPECT_NEAR(result.plane.pitch_deg, pose.pitch_deg, 1.0);
    EXPECT_NEAR(result.plane.roll_deg, pose.roll_deg, 1.0);
    // A constant 2.5 cm band around the *true* plane is the ceiling the sensor band must beat.
    const double ceiling = Accuracy(TruePlaneBand(frame.depth, pose, 0.025), frame.labels);
    EXPECT_GT(accuracy, ceiling) << "pose " << pose.height_m << ", " << pose.pitch_deg;
  }
}

TEST(PlaneDetector, ConstantBandIsMetresOfHeight) {
  const CameraPose pose = CameraPose::FromRig(0.6, 25, 5);
  const AnalyticFrame frame = RenderAnalytic(ClutteredRoom(), pose, kK);
  PlaneOptions options;
  options.threshold.mode = ThresholdMode::kConstant;
  options.threshold.constant = 0.05;
  const PlaneDetectionResult result = DetectPlane(frame.depth, kK, options);
  ASSERT_TRUE(result.ok());
  // On exact depth the detector's labels equal the true-plane band up to the fitted plane's error.
  const LabelImage expected = TruePlaneBand(frame.depth, pose, 0.05);
  const double agreement = static_cast<double>(cv::countNonZero(result.labels == expected)) /
                           static_cast<double>(expected.total());
  EXPECT_GT(agreement, 0.999);
}

TEST(PlaneDetector, IsDeterministicForASeed) {
  AnalyticFrame frame = RenderAnalytic(ClutteredRoom(), CameraPose::FromRig(0.6, 25, 5), kK);
  AddKinectNoise({}, kK, &frame.depth);
  const PlaneDetectionResult a = DetectPlane(frame.depth, kK), b = DetectPlane(frame.depth, kK);
  EXPECT_EQ(a.plane.alpha, b.plane.alpha);
  EXPECT_EQ(a.plane.gamma, b.plane.gamma);
  EXPECT_EQ(cv::countNonZero(a.labels != b.labels), 0);
}

TEST(PlaneDetector, PoorFirstHypothesisDoesNotCutTheSearchShort) {
  // Random inverse depth: any plane explains a sliver, so RANSAC must use its whole budget.
  DepthImage random(kK.height, kK.width);
  cv::RNG rng(3);
  rng.fill(random, cv::RNG::UNIFORM, 0.5, 6.0);
  const PlaneDetectionResult searched = DetectPlane(random, kK);
  EXPECT_GE(searched.iterations, 100) << StatusName(searched.status);
}

}  // namespace
}  // namespace floorbench
