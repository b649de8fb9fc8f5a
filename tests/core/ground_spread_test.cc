#include "core/ground_spread.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/analytic_scene.h"
#include "core/curve_detectors.h"
#include "core/plane_detector.h"
#include "core/roll_compensated.h"
#include "core/vdisparity.h"
#include "tests/core/scenes.h"

namespace floorbench {
namespace {

ThresholdOptions AutoBand() {
  ThresholdOptions t;
  t.mode = ThresholdMode::kSelfCalibrated;
  return t;
}

// What AddKinectNoise's disparity noise and 1/8-px rounding give in depth at z: the noise and
// the rounding's uniform error, both scaled by dz/dd = z^2 / (f b).
double ModelSigma(double z, const CameraIntrinsics& k, const KinectNoiseOptions& noise) {
  const double step = 1.0 / noise.sensor.disparity_subpixel;
  const double sigma_d =
      std::sqrt(noise.sigma_disparity_px * noise.sigma_disparity_px + step * step / 12.0);
  return z * z / (k.fx * noise.sensor.baseline_m) * sigma_d;
}

// Walls at 1-4 m, each measured against its exact depth, all in one fit.
TEST(GroundSpread, FitOnWallsMatchesTheSensorNoiseWithin15Percent) {
  const CameraIntrinsics k = KinectV1DepthIntrinsics();
  std::vector<GroundResidual> samples;
  KinectNoiseOptions noise;
  for (double z : {1.0, 2.0, 3.0, 4.0}) {
    DepthImage wall(k.height, k.width, static_cast<float>(z));
    noise.seed = static_cast<std::uint32_t>(10 * z);
    AddKinectNoise(noise, k, &wall);
    for (int v = 0; v < wall.rows; v += 4) {
      for (int u = 0; u < wall.cols; u += 4) {
        samples.push_back({static_cast<float>(z), wall(v, u) - static_cast<float>(z)});
      }
    }
  }
  const GroundSpread spread = FitGroundSpread(samples, AutoBand(), k.fy);
  ASSERT_TRUE(spread.fitted);
  EXPECT_EQ(spread.bins.size(), 4u);
  for (double z : {1.0, 2.0, 3.0, 4.0}) {
    EXPECT_NEAR(spread.Sigma(z) / ModelSigma(z, k, noise), 1.0, 0.15) << "z = " << z;
  }
}

// A floor seen from 0.6 m at 20 degrees pitch, against its exact depth.
TEST(GroundSpread, FitOnAFloorMatchesTheSensorNoiseWithin15Percent) {
  const CameraIntrinsics k = KinectV1DepthIntrinsics();
  const AnalyticFrame exact = RenderAnalytic(test::FloorOnly(), {0.6, 20, 0}, k);
  DepthImage noisy = exact.depth.clone();
  KinectNoiseOptions noise;
  AddKinectNoise(noise, k, &noisy);
  const GroundSpread spread = EstimateGroundSpread(
      noisy, [&](int u, int v) { return exact.depth(v, u); }, AutoBand(), k.fy);
  ASSERT_TRUE(spread.fitted);
  ASSERT_GE(spread.bins.size(), 8u);  // 1.3-4.5 m in 0.25 m bins
  for (const SpreadBin& bin : spread.bins) {
    if (bin.z_m < 1.5 || bin.z_m > 4.0) continue;
    EXPECT_NEAR(spread.Sigma(bin.z_m) / ModelSigma(bin.z_m, k, noise), 1.0, 0.15)
        << "z = " << bin.z_m;
  }
}

// A third of the samples are obstacles 5 sigma to 50 cm in front, inside the wide first gate: the
// robust scale ignores them.
TEST(GroundSpread, ObstaclesInsideTheGateDoNotInflateTheSpread) {
  const CameraIntrinsics k = KinectV1DepthIntrinsics();
  std::mt19937 rng(3);
  std::vector<GroundResidual> samples;
  const double s2 = 0.002;  // sigma = 2 mm z^2, 3.2 cm at 4 m
  for (int i = 0; i < 60000; ++i) {
    const double z = 1.0 + 3.0 * (i % 997) / 997.0;
    std::normal_distribution<double> noise(0.0, s2 * z * z);
    const double near = std::max(0.05, 5 * s2 * z * z);
    const double r =
        i % 3 == 0 ? -std::uniform_real_distribution<double>(near, 0.5)(rng) : noise(rng);
    samples.push_back({static_cast<float>(z), static_cast<float>(r)});
  }
  const GroundSpread spread = FitGroundSpread(samples, AutoBand(), k.fy);
  ASSERT_TRUE(spread.fitted);
  for (double z : {1.25, 2.0, 3.0, 3.9}) {
    EXPECT_NEAR(spread.Sigma(z) / (s2 * z * z), 1.0, 0.15) << "z = " << z;
  }
}

// An uneven floor adds spread linear in z: the fit finds each term.
TEST(GroundSpread, RecoversEachTermOfTheForm) {
  const CameraIntrinsics k = KinectV1DepthIntrinsics();
  std::mt19937 rng(5);
  std::vector<GroundResidual> samples;
  const double s0 = 0.003, s1 = 0.012, s2 = 0.003;
  auto sigma = [&](double z) {
    return std::sqrt(s0 * s0 + s1 * s1 * z * z + s2 * s2 * z * z * z * z);
  };
  for (int i = 0; i < 100000; ++i) {
    const double z = 0.8 + 3.4 * (i % 1009) / 1009.0;
    samples.push_back({static_cast<float>(z),
                       static_cast<float>(std::normal_distribution<double>(0, sigma(z))(rng))});
  }
  const GroundSpread spread = FitGroundSpread(samples, AutoBand(), k.fy);
  ASSERT_TRUE(spread.fitted);
  for (double z : {1.0, 2.0, 3.0, 4.0}) {
    EXPECT_NEAR(spread.Sigma(z) / sigma(z), 1.0, 0.05) << "z = " << z;
  }
  EXPECT_NEAR(spread.s1, s1, 0.2 * s1);
  EXPECT_NEAR(spread.s2_per_m, s2, 0.3 * s2);
}

// Exact depth: no spread to measure, and the band is the sensor-aware one, its floor.
TEST(GroundSpread, ExactDepthGivesTheQuantizationFloor) {
  const CameraIntrinsics k = KinectV1DepthIntrinsics();
  std::vector<GroundResidual> samples;
  for (int i = 0; i < 5000; ++i) samples.push_back({static_cast<float>(1.0 + i * 5e-4f), 0.f});
  const ThresholdOptions t = AutoBand();
  const GroundSpread spread = FitGroundSpread(samples, t, k.fy);
  ASSERT_TRUE(spread.fitted);
  for (double z : {1.2, 2.0, 3.0}) {
    const double step = t.sensor.QuantizationStep(z, k.fy);
    EXPECT_NEAR(spread.Sigma(z), step / std::sqrt(12.0), 1e-9);
    EXPECT_NEAR(t.DepthBand(z, k.fy, &spread),
                std::max(t.sigmas * step / std::sqrt(12.0), t.floor_m + t.steps * step), 1e-9);
  }
}

// A plane's far end near the horizon gives ground depths of kilometres. Bins there are kept when
// they have enough samples, after the near ones and in depth order whatever the sample order, each
// with its own samples' mean depth; depths 16384 m (2^16 bins) and beyond are left out.
TEST(GroundSpread, FarBinsAreKeptInDepthOrderAndBeyondTheLastBinDropped) {
  const CameraIntrinsics k = KinectV1DepthIntrinsics();
  std::vector<GroundResidual> samples;
  const auto add = [&](double z, int n) {
    for (int i = 0; i < n; ++i) {
      samples.push_back({static_cast<float>(z + 0.001 * (i % 5)), 0.01f * ((i % 7) - 3)});
    }
  };
  add(3000.0, 40);  // a far bin before a nearer one in sample order
  add(1.5, 50);
  add(1500.0, 35);
  add(20000.0, 60);  // beyond the last bin
  add(5000.0, 10);   // too few samples
  add(2.5, 45);
  const GroundSpread spread = FitGroundSpread(samples, AutoBand(), k.fy);
  ASSERT_TRUE(spread.fitted);
  ASSERT_EQ(spread.bins.size(), 4u);
  const double z[] = {1.502, 2.502, 1500.002, 3000.002};
  const int count[] = {50, 45, 35, 40};
  for (int b = 0; b < 4; ++b) {
    EXPECT_NEAR(spread.bins[b].z_m, z[b], 1e-3) << "bin " << b;
    EXPECT_EQ(spread.bins[b].count, count[b]) << "bin " << b;
  }
  EXPECT_EQ(spread.samples, 50 + 45 + 35 + 40 + 10);  // what the bins hold, small ones included
}

// The row-wise sampler against the general one on a noisy rolled frame (each row's depths vary
// across it), with a ground model on part of the rows: the same fit, bit for bit.
TEST(GroundSpread, ByRowSamplingIsTheGeneralSamplingOfARowModel) {
  const CameraIntrinsics k = KinectV1DepthIntrinsics();
  DepthImage noisy = RenderAnalytic(test::FloorOnly(), {0.6, 25, 8}, k).depth;
  AddKinectNoise({}, k, &noisy);
  const AnalyticFrame level = RenderAnalytic(test::FloorOnly(), {0.6, 25, 0}, k);
  std::vector<float> ground_by_row(k.height);
  for (int v = 0; v < k.height; ++v) ground_by_row[v] = level.depth(v, k.width / 2);
  for (const std::pair<int, int>& rows : {std::pair{0, k.height - 1}, std::pair{200, 401}}) {
    const int first = rows.first, last = rows.second;  // Clang 14 lambdas capture no bindings
    for (int stride : {4, 3}) {
      ThresholdOptions band = AutoBand();
      band.sample_stride_px = stride;
      const GroundSpread by_row =
          EstimateGroundSpreadByRow(noisy, ground_by_row, first, last, band, k.fy);
      const GroundSpread general = EstimateGroundSpread(
          noisy, [&](int, int v) { return v >= first && v <= last ? ground_by_row[v] : 0.f; }, band,
          k.fy);
      ASSERT_TRUE(general.fitted);
      ASSERT_GT(general.samples, 1000);
      EXPECT_EQ(by_row.samples, general.samples);
      EXPECT_EQ(by_row.s0_m, general.s0_m);
      EXPECT_EQ(by_row.s1, general.s1);
      EXPECT_EQ(by_row.s2_per_m, general.s2_per_m);
      ASSERT_EQ(by_row.bins.size(), general.bins.size());
      for (std::size_t b = 0; b < general.bins.size(); ++b) {
        EXPECT_EQ(by_row.bins[b].z_m, general.bins[b].z_m);
        EXPECT_EQ(by_row.bins[b].sigma_m, general.bins[b].sigma_m);
        EXPECT_EQ(by_row.bins[b].count, general.bins[b].count);
      }
    }
  }
}

TEST(GroundSpread, WithoutSamplesTheBandIsTheSensorAwareOne) {
  const CameraIntrinsics k = KinectV1DepthIntrinsics();
  ThresholdOptions t = AutoBand();
  const GroundSpread spread = FitGroundSpread({}, t, k.fy);
  EXPECT_FALSE(spread.fitted);
  ThresholdOptions sensor = t;
  sensor.mode = ThresholdMode::kSensorAware;
  EXPECT_DOUBLE_EQ(t.DepthBand(2.5, k.fy, &spread), sensor.DepthBand(2.5, k.fy));
  EXPECT_DOUBLE_EQ(t.DepthBand(2.5, k.fy, nullptr), sensor.DepthBand(2.5, k.fy));
}

// The band as coefficients (what the per-pixel loops evaluate) against its parts written out:
// sigmas x the fitted form, the quantization noise, the sensor-aware band; and relative to the
// ground depth at inverse depth s = 1/z, in float as the loops take it.
TEST(GroundSpread, BandFormIsTheBandItsPartsDefine) {
  const CameraIntrinsics k = KinectV1DepthIntrinsics();
  ThresholdOptions t = AutoBand();
  GroundSpread spread;
  spread.fitted = true;
  spread.s0_m = 0.002;
  spread.s1 = 0.004;
  spread.s2_per_m = 0.0015;
  spread.quantization_per_m = t.sensor.QuantizationStep(1.0, k.fy);
  const BandForm form = t.Form(k.fy, &spread);
  for (double z = 0.3; z < 25; z *= 1.07) {
    const double parts = std::max(t.sigmas * spread.Sigma(z),
                                  t.floor_m + t.steps * t.sensor.QuantizationStep(z, k.fy));
    EXPECT_NEAR(form.At(z), parts, 1e-12 * parts) << "z = " << z;
    const float relative = form.RelativeAt(static_cast<float>(1 / z));
    EXPECT_NEAR(relative, parts / z, 2e-6 * parts / z) << "z = " << z;
  }
  // At zero depth the spread's constant term binds (4 x 2 mm over the 5 mm floor); far, its z^4.
  EXPECT_DOUBLE_EQ(form.At(0.0), t.sigmas * spread.s0_m);
  EXPECT_GT(form.At(8.0), t.floor_m + t.steps * t.sensor.QuantizationStep(8.0, k.fy));
  t.mode = ThresholdMode::kConstant;
  EXPECT_EQ(t.Form(k.fy, &spread).At(3.0), t.constant);
  EXPECT_EQ(t.Form(k.fy, &spread).RelativeAt(0.5), t.constant * 0.5);
}

// Every depth detector in mode auto on a noisy cluttered room: the band covers the floor, and the
// plane models (plane, V-disparity) measure the sensor's own spread; the curve methods' spread
// also holds eq. 1's misfit of a flat floor, which the band must cover too.
TEST(GroundSpread, EveryDetectorFitsTheSensorsSpreadInAutoMode) {
  const CameraIntrinsics k = KinectV1DepthIntrinsics();
  const CameraPose pose{0.6, 20, 0};
  const AnalyticFrame frame = RenderAnalytic(test::ClutteredRoom(), pose, k);
  DepthImage noisy = frame.depth.clone();
  KinectNoiseOptions noise;
  AddKinectNoise(noise, k, &noisy);
  const AnalyticFrame ground = RenderAnalytic(test::FloorOnly(), pose, k);
  const DoubleExponential reference = CalibrateReferenceCurve(ground.depth).curve;

  FixedPitchOptions a1;
  a1.threshold = AutoBand();
  PitchCompensatedOptions a2;
  a2.threshold = AutoBand();
  RollCompensatedOptions a3;
  a3.pitch.threshold = AutoBand();
  VDisparityOptions vd;
  vd.threshold = AutoBand();
  PlaneOptions plane;
  plane.threshold = AutoBand();
  const std::vector<std::pair<std::string, SegmentationResult>> runs = {
      {"a1", DetectFixedPitch(noisy, k, reference, a1)},
      {"a2", DetectPitchCompensated(noisy, k, a2)},
      {"a3", DetectRollCompensated(noisy, k, a3)},
      {"vdisp", DetectVDisparity(noisy, k, vd)},
      {"plane", DetectPlane(noisy, k, plane)}};
  for (const auto& [name, r] : runs) {
    ASSERT_TRUE(r.ok()) << name << ": " << r.message;
    ASSERT_TRUE(r.spread.fitted) << name;
    for (double z : {1.5, 2.5, 3.5}) {
      const double ratio = r.spread.Sigma(z) / ModelSigma(z, k, noise);
      EXPECT_GT(ratio, 0.85) << name << " at z = " << z;
      if (name == "plane" || name == "vdisp") {
        EXPECT_LT(ratio, 1.2) << name << " at z = " << z;
      }
    }
    const LabelScore score = ScoreLabels(r.labels, frame.labels);
    EXPECT_GE(score.Recall(), 0.99) << name;
    EXPECT_GE(score.Accuracy(), 0.97) << name;
  }
}

}  // namespace
}  // namespace floorbench
