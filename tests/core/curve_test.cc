#include "core/curve.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/analytic_scene.h"
#include "core/curve_detectors.h"
#include "core/depth_io.h"
#include "tests/testing/temp_dir_test.h"

namespace floorbench {
namespace {

namespace fs = std::filesystem;

const CameraIntrinsics kK = KinectV1DepthIntrinsics();
const DoubleExponential kTruth{0.5, -0.004, 3.0, -0.012};

struct Data {
  std::vector<double> rows, depths;
};

Data Sample(const DoubleExponential& curve, int first, int last) {
  Data data;
  for (int r = first; r <= last; ++r) {
    data.rows.push_back(r);
    data.depths.push_back(curve(r));
  }
  return data;
}

double Rms(const DoubleExponential& curve, const Data& data) {
  double sum = 0;
  for (size_t i = 0; i < data.rows.size(); ++i) {
    const double e = curve(data.rows[i]) - data.depths[i];
    sum += e * e;
  }
  return std::sqrt(sum / data.rows.size());
}

// The two terms may come back in either order.
void ExpectCoefficientsNear(const DoubleExponential& got, const DoubleExponential& want) {
  const bool swapped = std::abs(got.b - want.d) < std::abs(got.b - want.b);
  const DoubleExponential g = swapped ? DoubleExponential{got.c, got.d, got.a, got.b} : got;
  EXPECT_NEAR(g.a, want.a, 1e-3 * std::abs(want.a));
  EXPECT_NEAR(g.b, want.b, 1e-3 * std::abs(want.b));
  EXPECT_NEAR(g.c, want.c, 1e-3 * std::abs(want.c));
  EXPECT_NEAR(g.d, want.d, 1e-3 * std::abs(want.d));
}

TEST(DoubleExponential, EvaluatesTheFormula) {
  EXPECT_DOUBLE_EQ(kTruth(0), 3.5);
  EXPECT_DOUBLE_EQ(kTruth(100), 0.5 * std::exp(-0.4) + 3 * std::exp(-1.2));
  EXPECT_TRUE(kTruth.IsFinite());
  EXPECT_FALSE((DoubleExponential{1, NAN, 0, 0}.IsFinite()));
}

TEST(FitDoubleExponential, RecoversExactData) {
  const Data data = Sample(kTruth, 100, 479);
  const CurveFitSummary fit = FitDoubleExponential(data.rows, data.depths, {});
  ASSERT_TRUE(fit.ok()) << fit.message;
  EXPECT_EQ(fit.num_points, 380);
  EXPECT_LT(fit.rms_m, 1e-6);
  EXPECT_LT(Rms(fit.curve, data), 1e-6);
  ExpectCoefficientsNear(fit.curve, kTruth);
}

TEST(FitDoubleExponential, WeightsAndRobustLossKeepExactData) {
  const Data data = Sample(kTruth, 100, 479);
  std::vector<double> weights(data.rows.size());
  for (size_t i = 0; i < weights.size(); ++i) weights[i] = 1 + i % 7;
  CurveFitOptions options;
  options.loss_scale_m = 0.05;
  const CurveFitSummary fit = FitDoubleExponential(data.rows, data.depths, weights, options);
  ASSERT_TRUE(fit.ok()) << fit.message;
  EXPECT_LT(Rms(fit.curve, data), 1e-6);
  EXPECT_DOUBLE_EQ(fit.inlier_fraction, 1.0);
}

TEST(FitDoubleExponential, RobustLossIgnoresOutlierRows) {
  const Data clean = Sample(kTruth, 100, 479);
  Data dirty = clean;
  for (int i : {30, 100, 180, 250, 330}) dirty.depths[i] += 0.5;
  auto max_clean_error = [&](const DoubleExponential& curve) {
    double worst = 0;
    for (size_t i = 0; i < clean.rows.size(); ++i) {
      if (dirty.depths[i] != clean.depths[i]) continue;
      worst = std::max(worst, std::abs(curve(clean.rows[i]) - clean.depths[i]));
    }
    return worst;
  };
  CurveFitOptions robust;
  robust.loss_scale_m = 0.05;
  const CurveFitSummary r = FitDoubleExponential(dirty.rows, dirty.depths, {}, robust);
  const CurveFitSummary plain = FitDoubleExponential(dirty.rows, dirty.depths, {});
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_TRUE(plain.ok()) << plain.message;
  EXPECT_LT(max_clean_error(r.curve), 0.005);
  EXPECT_GT(max_clean_error(plain.curve), 0.005);
  EXPECT_GT(max_clean_error(plain.curve), 5 * max_clean_error(r.curve));
  EXPECT_NEAR(r.inlier_fraction, 375.0 / 380.0, 1e-9);
  EXPECT_LT(r.inlier_rms_m, 0.005);
}

TEST(FitDoubleExponential, TooFewPointsIsAStatusNotAThrow) {
  const Data data = Sample(kTruth, 200, 204);  // 5 points < min_points 8
  CurveFitSummary fit;
  EXPECT_NO_THROW(fit = FitDoubleExponential(data.rows, data.depths, {}));
  EXPECT_EQ(fit.status, Status::kTooFewPoints);
  EXPECT_FALSE(fit.ok());
  EXPECT_EQ(fit.num_points, 5);
  EXPECT_FALSE(fit.message.empty());
  // Invalid depths do not count towards min_points.
  Data holes = Sample(kTruth, 200, 219);
  for (size_t i = 0; i < holes.depths.size(); i += 2) holes.depths[i] = 0;
  for (size_t i = 1; i < holes.depths.size(); i += 4) holes.depths[i] = NAN;
  EXPECT_NO_THROW(fit = FitDoubleExponential(holes.rows, holes.depths, {}));
  EXPECT_EQ(fit.status, Status::kTooFewPoints);
  EXPECT_EQ(fit.num_points, 5);
  EXPECT_NO_THROW(fit = FitDoubleExponential({}, {}, {}));
  EXPECT_EQ(fit.status, Status::kTooFewPoints);
}

TEST(FitDoubleExponential, MismatchedSizesThrow) {
  const Data data = Sample(kTruth, 100, 199);
  std::vector<double> short_depths(data.depths.begin(), data.depths.end() - 1);
  EXPECT_THROW(FitDoubleExponential(data.rows, short_depths, {}), std::invalid_argument);
  EXPECT_THROW(FitDoubleExponential(data.rows, data.depths, {1.0, 2.0}), std::invalid_argument);
}

TEST(FitDoubleExponential, RowsOutsideTheImageStillFit) {
  const DoubleExponential truth{0.8, -0.002, 1.5, -0.006};
  const Data data = Sample(truth, -200, 300);
  const CurveFitSummary fit = FitDoubleExponential(data.rows, data.depths, {});
  ASSERT_TRUE(fit.ok()) << fit.message;
  EXPECT_LT(Rms(fit.curve, data), 1e-6);
  EXPECT_NEAR(fit.curve(-200), truth(-200), 1e-5);
  EXPECT_NEAR(fit.curve(300), truth(300), 1e-5);
}

class ReferenceCurveFile : public test::TempDirTest {
 protected:
  std::string Write(const std::string& name, const std::string& text) const {
    return WriteText(name, text);
  }
  void ExpectInputError(const std::string& path) const {
    try {
      ReadReferenceCurve(path);
      ADD_FAILURE() << "no InputError for " << path;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
};

TEST_F(ReferenceCurveFile, RoundTripsJsonAndYaml) {
  ReferenceCurve ref;
  ref.curve = {0.512345678901234, -0.00412345678901, 3.14159265358979, -0.0123456789};
  ref.rms_m = 0.0123;
  ref.width = 640;
  ref.height = 480;
  ref.source = "floor_0001.png";
  for (const std::string name : {"ref.json", "ref.yaml"}) {
    WriteReferenceCurve(ref, Path(name));
    const ReferenceCurve got = ReadReferenceCurve(Path(name));
    EXPECT_DOUBLE_EQ(got.curve.a, ref.curve.a) << name;
    EXPECT_DOUBLE_EQ(got.curve.b, ref.curve.b) << name;
    EXPECT_DOUBLE_EQ(got.curve.c, ref.curve.c) << name;
    EXPECT_DOUBLE_EQ(got.curve.d, ref.curve.d) << name;
    EXPECT_DOUBLE_EQ(got.rms_m, ref.rms_m) << name;
    EXPECT_EQ(got.width, 640);
    EXPECT_EQ(got.height, 480);
    EXPECT_EQ(got.source, ref.source);
  }
  // Only the two files: no temporary left behind.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 2);
}

TEST_F(ReferenceCurveFile, BadFilesThrowInputErrorNamingThePath) {
  ExpectInputError(Path("missing.json"));
  ExpectInputError(Write("no_d.json", R"({"a": 0.5, "b": -0.004, "c": 3.0})"));
  ExpectInputError(Write("text_d.json", R"({"a": 0.5, "b": -0.004, "c": 3.0, "d": "x"})"));
  ExpectInputError(Write("garbage.json", "\x01\x02 this is {{{ not json ]]"));
  ExpectInputError(Write("garbage.yaml", "a: [1, 2\n  - : : }\n"));
  const std::string nowhere = Path("no_such_folder/ref.json");
  try {
    WriteReferenceCurve(ReferenceCurve{}, nowhere);
    ADD_FAILURE() << "no InputError writing " << nowhere;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(nowhere), std::string::npos) << e.what();
  }
}

AnalyticFrame Floor(double h, double pitch, double max_range_m = 4.5) {
  CameraPose pose;
  pose.height_m = h;
  pose.pitch_deg = pitch;
  AnalyticScene scene;
  scene.max_range_m = max_range_m;
  return RenderAnalytic(scene, pose, kK);
}

// Largest error of `curve` against the closed-form floor depth over rows nearer than 2.5 m.
double NearRowError(const DoubleExponential& curve, const DepthImage& depth, double h, double pitch,
                    int* rows) {
  const double c = std::cos(pitch * std::numbers::pi / 180),
               s = std::sin(pitch * std::numbers::pi / 180);
  double worst = 0;
  *rows = 0;
  for (int v = 0; v < kK.height; ++v) {
    if (cv::countNonZero(depth.row(v)) == 0) continue;
    const double z = h * kK.fy / ((v - kK.cy) * c + kK.fy * s);
    if (z >= 2.5) continue;
    worst = std::max(worst, std::abs(curve(v) - z));
    ++*rows;
  }
  return worst;
}

TEST(CalibrateReferenceCurve, FitsAnAnalyticFloor) {
  // Eq. 1 cannot represent a flat floor's 1/(p + q row) exactly: over 0.5-4.5 m of range the best
  // least-squares fit is off by ~2 cm at the nearest rows for low, shallow cameras (0.6 m, 20 deg),
  // so the 1.5 cm check runs where the view spans a shorter depth range.
  struct Case {
    double h, pitch, max_range_m;
  };
  for (const Case& rig : {Case{1.2, 45, 4.5}, Case{0.6, 20, 2.5}, Case{0.8, 30, 2.5}}) {
    const AnalyticFrame frame = Floor(rig.h, rig.pitch, rig.max_range_m);
    const CurveFitSummary fit = CalibrateReferenceCurve(frame.depth);
    ASSERT_TRUE(fit.ok()) << fit.message;
    EXPECT_LT(fit.rms_m, 0.03) << "h " << rig.h << " pitch " << rig.pitch;
    EXPECT_EQ(fit.num_points, CountValid(frame.depth));
    int rows = 0;
    EXPECT_LT(NearRowError(fit.curve, frame.depth, rig.h, rig.pitch, &rows), 0.015)
        << "h " << rig.h << " pitch " << rig.pitch << " range " << rig.max_range_m;
    EXPECT_GT(rows, 100);
  }
}

TEST(CalibrateReferenceCurve, RobustDefaultKeepsNearRowsCloserThanLeastSquares) {
  for (const auto& [h, pitch] : {std::pair{0.3, 20.0}, std::pair{0.5, 20.0}}) {
    const AnalyticFrame frame = Floor(h, pitch);
    const CurveFitSummary robust = CalibrateReferenceCurve(frame.depth);
    const CurveFitSummary plain = CalibrateReferenceCurve(frame.depth, CurveFitOptions{});
    ASSERT_TRUE(robust.ok() && plain.ok());
    EXPECT_LT(robust.rms_m, 0.03);
    int rows = 0;
    const double robust_error = NearRowError(robust.curve, frame.depth, h, pitch, &rows);
    const double plain_error = NearRowError(plain.curve, frame.depth, h, pitch, &rows);
    EXPECT_LT(robust_error, plain_error) << "h " << h << " pitch " << pitch;
    EXPECT_LT(plain.rms_m, robust.rms_m);  // least squares minimises exactly the RMS
  }
}

}  // namespace
}  // namespace floorbench
