#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/curve_detectors.h"
#include "core/depth_io.h"
#include "core/plane_detector.h"
#include "core/roll_compensated.h"
#include "core/segmentation.h"
#include "core/vdisparity.h"
#include "tests/core/scenes.h"

namespace floorbench {
namespace {

using test::Accuracy;
using test::ClutteredRoom;
using test::FloorOnly;

const CameraIntrinsics kK = KinectV1DepthIntrinsics();

struct Rig {
  double height, pitch;
};
// Heights 0.3-1.2 m, pitches up to 45 degrees: the floor must fill enough of the view to be seen.
const Rig kRigs[] = {{0.3, 20}, {0.5, 20}, {0.8, 30}, {1.2, 45}};

CameraPose Pose(const Rig& rig, double roll = 0) {
  return CameraPose::FromRig(rig.height, rig.pitch, roll);
}

DoubleExponential Calibrate(const CameraPose& pose) {
  const CurveFitSummary fit = CalibrateReferenceCurve(RenderAnalytic(FloorOnly(), pose, kK).depth);
  EXPECT_TRUE(fit.ok()) << fit.message;
  return fit.curve;
}

// Knots at u_j = min(16 j, cols - 1): a linear function given there comes back at every pixel,
// the last included, and nothing past the row is written, for every remainder of cols by 16.
TEST(Segmentation, RowKnotsInterpolateALinearFunction) {
  for (int cols : {1, 2, 15, 16, 17, 31, 33, 640, 641}) {
    std::vector<float> knots(RowKnots(cols));
    for (int j = 0; j < RowKnots(cols); ++j) knots[j] = 3.f - 0.375f * RowKnotColumn(j, cols);
    EXPECT_EQ(RowKnotColumn(RowKnots(cols) - 1, cols), cols - 1) << cols;
    std::vector<float> row(cols + 1, -1e9f);
    InterpolateRowKnots(knots.data(), cols, row.data());
    for (int u = 0; u < cols; ++u) ASSERT_NEAR(row[u], 3.f - 0.375f * u, 1e-4f) << cols << " " << u;
    EXPECT_EQ(row[cols], -1e9f) << cols;
  }
}

TEST(FixedPitch, SegmentsClutterAtFixedPitch) {
  for (const Rig& rig : kRigs) {
    const CameraPose pose = Pose(rig);
    const AnalyticFrame frame = RenderAnalytic(ClutteredRoom(), pose, kK);
    // The paper's constant 3 cm band: on exact depth the self-calibrated band would be set by
    // eq. 1's own misfit, which is structured, not noise (docs/methods.md).
    FixedPitchOptions options;
    options.threshold = MakeThreshold(ThresholdMode::kConstant, 0.03);
    const CurveDetectionResult result = DetectFixedPitch(frame.depth, kK, Calibrate(pose), options);
    ASSERT_TRUE(result.ok());
    // At 0.3 m the floor is seen so obliquely that eq. 1 misfits the rational ground curve by
    // 3-4 cm near the far wall (docs/methods.md): the paper's model, not the fit, costs 1%.
    const double bound = rig.height < 0.4 ? 0.985 : 0.99;
    EXPECT_GE(Accuracy(result.labels, frame.labels), bound) << rig.height << " m, " << rig.pitch;
  }
}

TEST(PitchCompensated, SegmentsClutterAtFixedPitch) {
  for (const Rig& rig : kRigs) {
    const AnalyticFrame frame = RenderAnalytic(ClutteredRoom(), Pose(rig), kK);
    const CurveDetectionResult result = DetectPitchCompensated(frame.depth, kK);
    ASSERT_TRUE(result.ok()) << result.message;
    EXPECT_GE(Accuracy(result.labels, frame.labels), 0.99) << rig.height << " m, " << rig.pitch;
    EXPECT_TRUE(result.reliable);
  }
}

TEST(PitchCompensated, KeepsAccuracyWhenPitchChangesWhileFixedPitchDegrades) {
  const Rig rig{0.6, 20};
  const DoubleExponential reference = Calibrate(Pose(rig));
  for (double delta : {-6.0, -3.0, 3.0, 6.0}) {
    const AnalyticFrame frame =
        RenderAnalytic(ClutteredRoom(), Pose({rig.height, rig.pitch + delta}), kK);
    const double a1 = Accuracy(DetectFixedPitch(frame.depth, kK, reference).labels, frame.labels);
    const CurveDetectionResult a2 = DetectPitchCompensated(frame.depth, kK);
    ASSERT_TRUE(a2.ok());
    const double a2_accuracy = Accuracy(a2.labels, frame.labels);
    EXPECT_GE(a2_accuracy, 0.99) << delta;
    EXPECT_LT(a1, a2_accuracy - 0.05) << "pitch change " << delta;
  }
}

TEST(RollCompensated, FindsRollWithinStepAndBeatsPitchCompensated) {
  const RollCompensatedOptions options;
  for (double roll : {-25.0, -12.0, -5.0, 7.0, 16.0, 25.0}) {
    const AnalyticFrame frame = RenderAnalytic(ClutteredRoom(), Pose({0.6, 25}, roll), kK);
    const CurveDetectionResult a3 = DetectRollCompensated(frame.depth, kK, options);
    ASSERT_TRUE(a3.ok()) << a3.message;
    EXPECT_NEAR(a3.roll_deg, roll, options.angle_step_deg) << roll;
    const double a3_accuracy = Accuracy(a3.labels, frame.labels);
    const double a2_accuracy =
        Accuracy(DetectPitchCompensated(frame.depth, kK).labels, frame.labels);
    EXPECT_GT(a3_accuracy, a2_accuracy) << roll;
    EXPECT_GE(a3_accuracy, 0.97) << roll;
  }
}

TEST(RollCompensated, NoRollStaysNearZero) {
  const AnalyticFrame frame = RenderAnalytic(ClutteredRoom(), Pose({0.5, 20}), kK);
  const CurveDetectionResult a3 = DetectRollCompensated(frame.depth, kK);
  ASSERT_TRUE(a3.ok());
  EXPECT_NEAR(a3.roll_deg, 0.0, 1.0);
  EXPECT_GE(Accuracy(a3.labels, frame.labels), 0.99);
}

TEST(VDisparity, FindsGroundLineAndSegmentsFixedPitchFrames) {
  for (const Rig& rig : kRigs) {
    const CameraPose pose = Pose(rig);
    const AnalyticFrame frame = RenderAnalytic(ClutteredRoom(), pose, kK);
    const VDisparityResult result = DetectVDisparity(frame.depth, kK);
    ASSERT_TRUE(result.ok()) << result.message;
    // Closed form ground disparity: d(v) = (b / h) ((v - cy) cos(pitch) + f sin(pitch)).
    const double phi = rig.pitch * M_PI / 180, b = 0.075;
    const double slope = b / rig.height * std::cos(phi);
    const double intercept = b / rig.height * (kK.fy * std::sin(phi) - kK.cy * std::cos(phi));
    for (double v : {300.0, 400.0, 470.0}) {
      EXPECT_NEAR(result.slope_px * v + result.intercept_px, slope * v + intercept, 0.15)
          << rig.height << " m, row " << v;
    }
    EXPECT_GE(Accuracy(result.labels, frame.labels), 0.95) << rig.height << " m, " << rig.pitch;
  }
}

TEST(PitchCompensated, GroundRefitRemovesTheEnvelopeNoiseBias) {
  // The row maximum of noisy depth sits above the floor; far floor then reads as obstacle.
  AnalyticScene scene = DemoScene();
  KinectNoiseOptions noise;
  for (const Rig& rig : {Rig{0.6, 25}, Rig{0.8, 30}}) {
    AnalyticFrame frame = RenderAnalytic(scene, Pose(rig), kK);
    AddKinectNoise(noise, kK, &frame.depth);
    ++noise.seed;
    // The paper's constant 3 cm band for both: a self-calibrated one widens to cover the bias.
    PitchCompensatedOptions ours;
    ours.threshold = MakeThreshold(ThresholdMode::kConstant, 0.03);
    PitchCompensatedOptions paper = ours;
    paper.refit_on_ground = false;
    const double without =
        Accuracy(DetectPitchCompensated(frame.depth, kK, paper).labels, frame.labels);
    const double with =
        Accuracy(DetectPitchCompensated(frame.depth, kK, ours).labels, frame.labels);
    EXPECT_GT(with, without + 0.02) << rig.height;
    EXPECT_GE(with, 0.97) << rig.height;
  }
}

TEST(RollCompensated, FindsRollOnNoisyFrames) {
  KinectNoiseOptions noise;
  for (double roll : {-18.0, -7.0, 11.0, 22.0}) {
    AnalyticFrame frame = RenderAnalytic(DemoScene(), Pose({0.6, 25}, roll), kK);
    AddKinectNoise(noise, kK, &frame.depth);
    ++noise.seed;
    const CurveDetectionResult a3 = DetectRollCompensated(frame.depth, kK);
    ASSERT_TRUE(a3.ok()) << a3.message;
    EXPECT_NEAR(a3.roll_deg, roll, 0.5) << roll;
    EXPECT_GE(Accuracy(a3.labels, frame.labels), 0.96) << roll;
  }
}

// The V-disparity image counts, per row, every valid pixel in its disparity bin: empty rows,
// NaN, and pixels nearer than the axis reaches (counted nowhere) included.
TEST(VDisparity, TheImageCountsEveryValidPixelInItsBin) {
  AnalyticFrame frame = RenderAnalytic(DemoScene(), Pose({0.6, 25}, 12), kK);
  AddKinectNoise({}, kK, &frame.depth);
  frame.depth.rowRange(100, 110).setTo(0.f);
  frame.depth(cv::Rect(50, 300, 40, 20)).setTo(std::numeric_limits<float>::quiet_NaN());
  frame.depth(cv::Rect(400, 420, 30, 30)).setTo(0.05f);  // beyond the axis's last bin
  const VDisparityResult result = DetectVDisparity(frame.depth, kK);
  ASSERT_TRUE(result.ok()) << result.message;
  const int bins = frame.depth.rows;
  ASSERT_EQ(result.vdisparity.size(), cv::Size(bins, frame.depth.rows));
  const float to_bin = static_cast<float>(kK.fx * 0.075 / result.bin_width_px);
  cv::Mat1f expected(frame.depth.rows, bins, 0.f);
  for (int v = 0; v < frame.depth.rows; ++v) {
    for (int u = 0; u < frame.depth.cols; ++u) {
      const float z = frame.depth(v, u);
      if (!(z > 0.f)) continue;
      const int x = static_cast<int>(std::min(to_bin / z + 0.5f, static_cast<float>(bins)));
      if (x < bins) ++expected(v, x);
    }
  }
  EXPECT_EQ(cv::norm(result.vdisparity, expected, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::sum(expected)[0], 0.9 * frame.depth.total() - 400 * 640 / 10);
}

TEST(VDisparity, SegmentsNoisyFixedPitchFrames) {
  KinectNoiseOptions noise;
  for (const Rig& rig : kRigs) {
    AnalyticFrame frame = RenderAnalytic(ClutteredRoom(), Pose(rig), kK);
    AddKinectNoise(noise, kK, &frame.depth);
    const VDisparityResult result = DetectVDisparity(frame.depth, kK);
    ASSERT_TRUE(result.ok()) << result.message;
    EXPECT_GE(Accuracy(result.labels, frame.labels), 0.95) << rig.height << " m, " << rig.pitch;
  }
}

TEST(AllMethods, ObstaclesAndDropOffsAreLabelledAndInvalidStaysInvalid) {
  AnalyticScene scene = ClutteredRoom();
  scene.invalid_patches = {{100, 380, 50, 40}, {420, 300, 40, 30}};
  const CameraPose pose = Pose({0.6, 25});
  const AnalyticFrame frame = RenderAnalytic(scene, pose, kK);
  const LabelImage a1 = DetectFixedPitch(frame.depth, kK, Calibrate(pose)).labels;
  const LabelImage a2 = DetectPitchCompensated(frame.depth, kK).labels;
  const LabelImage a3 = DetectRollCompensated(frame.depth, kK).labels;
  const LabelImage vd = DetectVDisparity(frame.depth, kK).labels;
  const LabelImage pl = DetectPlane(frame.depth, kK).labels;
  for (const LabelImage* labels : {&a1, &a2, &a3, &vd, &pl}) {
    const LabelScore score = ScoreLabels(*labels, frame.labels);
    // Of the true obstacle and drop-off pixels, nearly all get their own label, not the other.
    const double obstacle = static_cast<double>(score.confusion[2][2]) /
                            (score.confusion[2][1] + score.confusion[2][2] + score.confusion[2][3]);
    const double drop = static_cast<double>(score.confusion[3][3]) /
                        (score.confusion[3][1] + score.confusion[3][2] + score.confusion[3][3]);
    EXPECT_GE(obstacle, 0.95);
    EXPECT_GE(drop, 0.90);
    EXPECT_EQ(score.confusion[2][3], 0);
    EXPECT_LE(score.confusion[3][2], score.confusion[3][3] / 50);
    for (int v = 0; v < frame.depth.rows; ++v) {
      for (int u = 0; u < frame.depth.cols; ++u) {
        if (frame.depth(v, u) == 0.f) {
          ASSERT_EQ((*labels)(v, u), 0) << u << "," << v;
        }
      }
    }
  }
}

// Columns of no depth change nothing: A2 on a rolled frame 636 px wide (the per-row scans take
// pixels 16 at a time and then a tail of 12), and on the same frame with 4 invalid columns added,
// gives the same curve and labels. Rolled, each row's farthest pixel is at its right end.
TEST(PitchCompensated, InvalidColumnsChangeNothingWhateverTheWidth) {
  const AnalyticFrame frame = RenderAnalytic(FloorOnly(), Pose(kRigs[1], -10), kK);
  const DepthImage narrow = frame.depth.colRange(0, 636).clone();
  DepthImage padded(narrow.rows, 640, 0.f);
  narrow.copyTo(padded.colRange(0, 636));
  for (int v = 200; v < narrow.rows; v += 40) {
    ASSERT_GT(narrow(v, 635), narrow(v, 600)) << "row " << v << ": the farthest pixel is not right";
  }
  const CurveDetectionResult a = DetectPitchCompensated(narrow, kK);
  const CurveDetectionResult b = DetectPitchCompensated(padded, kK);
  ASSERT_TRUE(a.ok()) << a.message;
  ASSERT_TRUE(b.ok()) << b.message;
  EXPECT_EQ(a.curve.a, b.curve.a);
  EXPECT_EQ(a.curve.b, b.curve.b);
  EXPECT_EQ(a.curve.c, b.curve.c);
  EXPECT_EQ(a.curve.d, b.curve.d);
  EXPECT_EQ(cv::countNonZero(a.labels != b.labels.colRange(0, 636)), 0);
}

TEST(AllMethods, AllInvalidFrameGivesStatusNotGround) {
  const DepthImage empty(kK.height, kK.width, 0.f);
  const DoubleExponential reference{1, -0.001, 1, -0.002};
  const SegmentationResult results[] = {
      DetectFixedPitch(empty, kK, reference), DetectPitchCompensated(empty, kK),
      DetectRollCompensated(empty, kK), DetectVDisparity(empty, kK), DetectPlane(empty, kK)};
  for (const SegmentationResult& r : results) {
    EXPECT_EQ(r.status, Status::kNoValidDepth);
    EXPECT_FALSE(r.message.empty());
    EXPECT_EQ(cv::countNonZero(r.labels), 0);
  }
}

TEST(AllMethods, DegenerateFramesGiveStatus) {
  // A single valid row: no curve, no line, no plane can be fitted from it.
  DepthImage one_row(kK.height, kK.width, 0.f);
  one_row.row(300).setTo(2.0f);
  EXPECT_FALSE(DetectPitchCompensated(one_row, kK).ok());
  EXPECT_FALSE(DetectRollCompensated(one_row, kK).ok());
  EXPECT_FALSE(DetectPlane(one_row, kK).ok());
  // A wall filling the view is no ground for the plane method.
  const DepthImage wall(kK.height, kK.width, 1.5f);
  const PlaneDetectionResult plane = DetectPlane(wall, kK);
  EXPECT_EQ(plane.status, Status::kNoGroundFound);
  EXPECT_EQ(cv::countNonZero(plane.labels == 1), 0);
}

TEST(RollCompensated, OffCentrePrincipalPointAndExtremeDepths) {
  // A cropped frame keeps its principal point: rotated rows then reach far past the centre.
  CameraIntrinsics k = kK;
  k.cx = 60;
  k.cy = 40;
  const AnalyticFrame frame = RenderAnalytic(ClutteredRoom(), Pose({0.6, 30}, 9), k);
  CurveDetectionResult a3 = DetectRollCompensated(frame.depth, k);
  ASSERT_TRUE(a3.ok()) << a3.message;
  EXPECT_NEAR(a3.roll_deg, 9, 1.0);
  // One infinite and one absurd reading must not break the histograms.
  DepthImage odd = frame.depth.clone();
  odd(300, 300) = std::numeric_limits<float>::infinity();
  odd(310, 310) = 1e12f;
  a3 = DetectRollCompensated(odd, k);
  EXPECT_TRUE(a3.ok()) << a3.message;
}

TEST(RollCompensated, RollStaysInsideTheAngleRange) {
  CameraIntrinsics tiny{580.0 / 80, 580.0 / 80, 3.5, 2.5, 8, 6};
  const AnalyticFrame frame = RenderAnalytic(FloorOnly(), Pose({0.6, 30}), tiny);
  RollCompensatedOptions options;
  options.min_angle_deg = -10;
  options.max_angle_deg = 10;
  const RollSearch search = SearchRoll(frame.depth, tiny, options);
  EXPECT_GE(search.best_deg, -10.0);
  EXPECT_LE(search.best_deg, 10.0);
}

TEST(VDisparity, WallsSingleRowsAndInfiniteDepthAreNoGround) {
  const VDisparityResult wall = DetectVDisparity(DepthImage(kK.height, kK.width, 2.0f), kK);
  EXPECT_EQ(wall.status, Status::kNoGroundFound) << wall.message;
  EXPECT_EQ(cv::countNonZero(wall.labels), 0);
  DepthImage one_row(kK.height, kK.width, 0.f);
  one_row.row(400).setTo(1.2f);
  EXPECT_FALSE(DetectVDisparity(one_row, kK).ok());
  const DepthImage infinite(kK.height, kK.width, std::numeric_limits<float>::infinity());
  EXPECT_FALSE(DetectVDisparity(infinite, kK).ok());
}

}  // namespace
}  // namespace floorbench
