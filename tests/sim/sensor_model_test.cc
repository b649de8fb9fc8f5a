// The depth sensor model against its own closed form, Nguyen et al.'s axial model, the Kinect's
// 1/8-pixel disparity steps and Herrera et al.'s systematic distortion.
#include "sim/sensor_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <tuple>

#include "core/kinect_raw.h"
#include "tests/testing/option_error.h"
#include "tests/testing/temp_dir_test.h"

namespace floorbench::sim {
namespace {

const CameraIntrinsics kK = KinectV1DepthIntrinsics();

// A fronto-parallel wall at depth z: every pixel the same exact reading.
CastResult Wall(double z) {
  CastResult r;
  r.depth = DepthImage(kK.height, kK.width, static_cast<float>(z));
  r.labels = LabelImage(kK.height, kK.width, ToByte(Label::kObstacle));
  r.cos_incidence = cv::Mat1f(kK.height, kK.width, 1.f);
  r.shadow = cv::Mat1b(kK.height, kK.width, std::uint8_t{0});
  r.no_return = cv::Mat1b(kK.height, kK.width, std::uint8_t{0});
  return r;
}

double StdDev(const DepthImage& depth, double* mean) {
  cv::Scalar m, s;
  cv::meanStdDev(depth, m, s, depth > 0.f);
  *mean = m[0];
  return s[0];
}

TEST(SensorModel, NoiseMatchesTheModelAndNguyenWithinTenPercent) {
  const DepthSensorModel model = DepthSensorModel::Kinect();
  const double fb = kK.fx * model.baseline_m;
  for (double z : {1.5, 2.5, 3.5, 4.4}) {
    double mean = 0;
    const double measured = StdDev(ApplySensorModel(Wall(z), model, kK, 11), &mean);
    // Disparity noise plus uniform rounding error, mapped to depth by dz = z^2 / (f b) dd.
    const double step = 1.0 / model.disparity_subpixel;
    const double expected =
        z * z / fb * std::sqrt(std::pow(model.sigma_disparity_px, 2) + step * step / 12);
    EXPECT_NEAR(measured, expected, 0.1 * expected) << z;
    const double nguyen = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
    EXPECT_NEAR(measured, nguyen, 0.1 * nguyen) << z;
    EXPECT_NEAR(mean, z, 0.2 * expected) << z;  // unbiased to a fraction of sigma
  }
}

TEST(SensorModel, DepthsFallOnEighthPixelDisparitySteps) {
  const DepthSensorModel model = DepthSensorModel::Kinect();
  const double fb = kK.fx * model.baseline_m;
  const DepthImage depth = ApplySensorModel(Wall(2.7), model, kK, 3);
  int checked = 0;
  for (int v = 0; v < depth.rows; v += 7) {
    for (int u = 0; u < depth.cols; u += 7) {
      const double d8 = 8 * fb / depth(v, u);
      ASSERT_NEAR(d8, std::round(d8), 2e-3) << u << "," << v;
      ++checked;
    }
  }
  EXPECT_GT(checked, 5000);
}

TEST(SensorModel, RangeGrazingDropoutAndDeterminism) {
  DepthSensorModel model = DepthSensorModel::Kinect();
  EXPECT_EQ(cv::countNonZero(ApplySensorModel(Wall(5.0), model, kK, 1)), 0);   // beyond 4.5 m
  EXPECT_EQ(cv::countNonZero(ApplySensorModel(Wall(0.45), model, kK, 1)), 0);  // nearer than 0.5
  EXPECT_EQ(cv::countNonZero(ApplySensorModel(Wall(0.45), DepthSensorModel::KinectNear(), kK, 1)),
            kK.width * kK.height);
  CastResult grazing = Wall(2.0);
  grazing.cos_incidence.setTo(std::cos(88 * M_PI / 180));
  EXPECT_EQ(cv::countNonZero(ApplySensorModel(grazing, model, kK, 1)), 0);
  model.speckle_dropout = 0.25;
  model.validity_window_px = 0;  // the window would thin the survivors further
  const DepthImage a = ApplySensorModel(Wall(2.0), model, kK, 9);
  const DepthImage b = ApplySensorModel(Wall(2.0), model, kK, 9);
  const DepthImage c = ApplySensorModel(Wall(2.0), model, kK, 10);
  EXPECT_EQ(cv::countNonZero(a != b), 0);
  EXPECT_GT(cv::countNonZero(a != c), 1000);
  EXPECT_NEAR(cv::countNonZero(a) / double(kK.width * kK.height), 0.75, 0.01);
}

// The 9 x 9 window keeps a pixel when more than 54 of its 81 neighbours read: with whole columns
// missing, when at least 7 of its 9 columns read. A hole grows by 2 px a side; a stripe keeps
// the columns with 7 reading columns around them.
TEST(SensorModel, ValidityWindowGrowsHolesAndErasesThinStructures) {
  DepthSensorModel model = DepthSensorModel::None();
  model.validity_window_px = 9;
  CastResult hole = Wall(2.0);
  hole.depth.colRange(300, 310).setTo(0.f);
  const DepthImage grown = ApplySensorModel(hole, model, kK, 1);
  for (int u = 290; u < 320; ++u) {
    EXPECT_EQ(grown(240, u) == 0.f, u >= 298 && u <= 311) << u;
    EXPECT_EQ(grown(0, u) == 0.f, u >= 298 && u <= 311) << u;  // border rows alike
  }
  for (const auto& [width, first_kept, last_kept] :
       {std::tuple{5, 1, 0}, std::tuple{7, 2, 4}, std::tuple{11, 2, 8}}) {
    CastResult stripe = Wall(2.0);
    stripe.depth.setTo(0.f);
    stripe.depth.colRange(100, 100 + width).setTo(2.f);
    const DepthImage kept = ApplySensorModel(stripe, model, kK, 1);
    for (int j = 0; j < width; ++j) {
      EXPECT_EQ(kept(240, 100 + j) > 0.f, j >= first_kept && j <= last_kept)
          << width << " px stripe, column " << j;
    }
  }
  model.validity_window_px = 8;
  EXPECT_THROW(model.Check(), OptionError);
}

TEST(SensorModel, NoneIsExact) {
  const CastResult wall = Wall(7.25);
  const DepthImage depth = ApplySensorModel(wall, DepthSensorModel::None(), kK, 1);
  EXPECT_EQ(cv::countNonZero(depth != wall.depth), 0);
}

TEST(SensorModel, FilesAndBadValues) {
  EXPECT_EQ(ReadSensorModel("kinect").max_range_m, 4.5);
  EXPECT_THROW(ReadSensorModel("/no/such/model.json"), InputError);
  DepthSensorModel bad;
  bad.speckle_dropout = 2;
  EXPECT_EQ(test::OptionErrorKey([&] { bad.Check(); }), "speckle_dropout");
}

// A frame of many depths: a slanted surface with ripples over 0.45-4.7 m, some pixels empty or
// grazing, so every branch of the model runs.
CastResult Varied() {
  CastResult r = Wall(1.0);
  for (int v = 0; v < kK.height; ++v) {
    for (int u = 0; u < kK.width; ++u) {
      r.depth(v, u) = static_cast<float>(0.45 + 4.25 * v / kK.height + 0.2 * std::sin(u / 37.0));
      if ((u * 7 + v * 13) % 101 == 0) r.depth(v, u) = 0.f;
      if ((u + v) % 89 == 0) r.cos_incidence(v, u) = 0.05f;
    }
  }
  return r;
}

int Differing(const DepthImage& a, const DepthImage& b) { return cv::countNonZero(a != b); }

// The measured disparity's shift y (Kinect units) for pattern value D at depth z, solved here by
// plain fixed-point iteration of Herrera's relation d = d_k + D exp(alpha0 - alpha1 d_k).
double ExpectedShift(double d_pattern, double z) {
  const double d = (1 / z - kKinectRawOffset) / kKinectRawSlope;
  double d_k = d;
  for (int i = 0; i < 200; ++i) {
    const double next = d - d_pattern * std::exp(kHerreraAlpha0 - kHerreraAlpha1 * d_k);
    if (next == d_k) break;
    d_k = next;
  }
  return d - d_k;
}

// Kinect units are 1/8 px of the native 640-px image: z_k = f b / (f b / z + y / 8).
double DistortedDepth(double d_pattern, double z) {
  const double fb = kK.fx * 0.075;
  return fb / (fb / z + ExpectedShift(d_pattern, z) / 8);
}

DepthSensorModel Noiseless(DepthSensorModel model) {
  model.sigma_disparity_px = 0;
  model.disparity_subpixel = 0;
  model.validity_window_px = 0;
  return model;
}

// Distortion off is today's model: "herrera" at scale 0 runs the whole distortion path with a
// zero pattern and must read bit for bit what "none" reads, noise, jitter and dropout included.
TEST(SensorModelDistortion, OffAndScaleZeroAreBitForBitTheUndistortedModel) {
  const CastResult scene = Varied();
  for (DepthSensorModel base : {DepthSensorModel::Kinect(), DepthSensorModel::KinectNear()}) {
    base.lateral_jitter_px = 0.5;
    base.speckle_dropout = 0.1;
    for (const std::uint32_t seed : {1u, 77u}) {
      const DepthImage plain = ApplySensorModel(scene, base, kK, seed);
      DepthSensorModel zero = base;
      zero.distortion = "herrera";
      zero.distortion_scale = 0;
      EXPECT_EQ(Differing(ApplySensorModel(scene, zero, kK, seed), plain), 0) << base.name;
      DepthSensorModel on = zero;
      on.distortion_scale = 1;
      const DepthImage distorted = ApplySensorModel(scene, on, kK, seed);
      EXPECT_GT(Differing(distorted, plain), cv::countNonZero(plain) / 2) << base.name;
      EXPECT_EQ(cv::countNonZero(distorted > 0.f), cv::countNonZero(plain > 0.f));
    }
  }
  // The presets: kinect is undistorted, kinect_distorted is kinect with the pattern on.
  const DepthImage kinect = ApplySensorModel(scene, ReadSensorModel("kinect"), kK, 5);
  EXPECT_EQ(Differing(ApplySensorModel(scene, DepthSensorModel::Kinect(), kK, 5), kinect), 0);
  DepthSensorModel herrera = DepthSensorModel::Kinect();
  herrera.distortion = "herrera";
  EXPECT_EQ(Differing(ApplySensorModel(scene, ReadSensorModel("kinect_distorted"), kK, 5),
                      ApplySensorModel(scene, herrera, kK, 5)),
            0);
  EXPECT_FALSE(ReadSensorModel("kinect").Distorted());
  EXPECT_FALSE(ReadSensorModel("kinect_near").Distorted());
  EXPECT_TRUE(IsSensorPreset("kinect_distorted"));
}

// With noise and rounding off, each pixel reads exactly Herrera's distorted disparity.
TEST(SensorModelDistortion, WallResidualIsThePatternsShiftInDepth) {
  const DepthSensorModel model = Noiseless(DepthSensorModel::KinectDistorted());
  const cv::Mat1f pattern = HerreraPattern(kK.width, kK.height);
  // The rms residual is what Herrera's sample calibration implies for its own Kinect:
  // 3.4, 8.3, 15.7 and 25.6 mm at 1, 2, 3 and 4 m (docs/sensor.md); 0.8 m checks the solve only.
  for (const auto& [z, published, tolerance] :
       {std::tuple{0.8, 0.0, 1.0}, std::tuple{1.0, 0.0034, 0.0004}, std::tuple{2.0, 0.0083, 0.0006},
        std::tuple{3.0, 0.0157, 0.0010}, std::tuple{4.0, 0.0256, 0.0015}}) {
    const DepthImage depth = ApplySensorModel(Wall(z), model, kK, 3);
    double worst = 0, sum2 = 0;
    for (int v = 0; v < depth.rows; ++v) {
      for (int u = 0; u < depth.cols; ++u) {
        const double expected = DistortedDepth(pattern(v, u), z);
        worst = std::max(worst, std::abs(depth(v, u) - expected) / z);
        sum2 += (depth(v, u) - z) * (depth(v, u) - z);
      }
    }
    EXPECT_LT(worst, 2e-7) << z;  // float precision
    EXPECT_NEAR(std::sqrt(sum2 / depth.total()), published, tolerance) << z;
  }
  // The raised centre reads nearer, the sunken corners farther.
  const DepthImage at2 = ApplySensorModel(Wall(2.0), model, kK, 3);
  EXPECT_LT(at2(240, 320), 2.0 - 0.01);
  EXPECT_GT(at2(5, 5), 2.0 + 0.01);
}

// With rounding on, a reading is the distorted disparity to within half a 1/8-px step; with
// noise too, the mean over many frames converges on it.
TEST(SensorModelDistortion, QuantizedAndNoisyReadingsCentreOnTheDistortedDepth) {
  const cv::Mat1f pattern = HerreraPattern(kK.width, kK.height);
  const double fb = kK.fx * 0.075;
  DepthSensorModel rounded = Noiseless(DepthSensorModel::KinectDistorted());
  rounded.disparity_subpixel = 8;
  const DepthImage q = ApplySensorModel(Wall(2.5), rounded, kK, 1);
  for (int v = 0; v < q.rows; v += 3) {
    for (int u = 0; u < q.cols; u += 3) {
      const double expected = DistortedDepth(pattern(v, u), 2.5);
      ASSERT_LE(std::abs(8 * fb / q(v, u) - 8 * fb / expected), 0.5 + 1e-4) << u << "," << v;
    }
  }
  DepthSensorModel noisy = DepthSensorModel::KinectDistorted();
  noisy.validity_window_px = 0;
  constexpr int kFrames = 48;
  cv::Mat1d sum(kK.height, kK.width, 0.0);
  for (int s = 0; s < kFrames; ++s) {
    cv::Mat1d frame;
    ApplySensorModel(Wall(2.0), noisy, kK, 1000 + s).convertTo(frame, CV_64F);
    sum += frame;
  }
  double off2 = 0, signal2 = 0;
  for (int v = 0; v < sum.rows; ++v) {
    for (int u = 0; u < sum.cols; ++u) {
      const double mean = sum(v, u) / kFrames;
      const double expected = DistortedDepth(pattern(v, u), 2.0);
      off2 += (mean - expected) * (mean - expected);
      signal2 += (expected - 2.0) * (expected - 2.0);
    }
  }
  // 6.4 mm of noise over 48 frames leaves 0.9 mm; the distortion itself is 8.3 mm rms.
  EXPECT_LT(std::sqrt(off2 / sum.total()), 0.0013);
  EXPECT_GT(std::sqrt(signal2 / sum.total()), 0.0075);
}

TEST(SensorModelDistortion, HerreraPatternHasTheSampleCalibrationsShapeAndMagnitude) {
  const cv::Mat1f p = HerreraPattern(640, 480);
  EXPECT_EQ(cv::countNonZero(p != HerreraPattern(640, 480)), 0);  // deterministic
  cv::Scalar mean, sd;
  cv::meanStdDev(p, mean, sd);
  EXPECT_NEAR(std::sqrt(mean[0] * mean[0] + sd[0] * sd[0]), 1.7686, 1e-3);
  EXPECT_GT(p(240, 320), 3.0);                                   // raised centre
  EXPECT_LT(cv::mean(p(cv::Rect(130, 180, 40, 120)))[0], -1.0);  // the sunken side lobes
  EXPECT_LT(cv::mean(p(cv::Rect(470, 180, 40, 120)))[0], -1.0);
  EXPECT_LT(p(2, 2), -4.0);  // sunken corners
  EXPECT_LT(p(477, 637), -4.0);
  // Any frame size samples the same pattern.
  cv::Mat1f small;
  cv::resize(p, small, cv::Size(160, 120), 0, 0, cv::INTER_AREA);
  cv::Mat1f diff = small - HerreraPattern(160, 120);
  EXPECT_LT(cv::norm(diff) / std::sqrt(diff.total()), 0.1);
}

TEST(SensorModelDistortion, ShiftSolvesHerrerasRelation) {
  EXPECT_EQ(DistortionShiftUnits(0.0, 2.0, kHerreraAlpha0, kHerreraAlpha1), 0.0);
  for (const double d : {-12.0, -3.0, 0.5, 4.0, 40.0}) {
    for (const double z : {0.5, 1.5, 4.5}) {
      const double y = DistortionShiftUnits(d, z, kHerreraAlpha0, kHerreraAlpha1);
      const double dk = KinectDisparityUnits(z) - y;
      EXPECT_NEAR(KinectDisparityUnits(z), dk + d * std::exp(kHerreraAlpha0 - kHerreraAlpha1 * dk),
                  1e-9)
          << d << " " << z;
    }
  }
  // Past the fold (alpha1 D exp(...) above 1/e) there is no reading to give.
  EXPECT_TRUE(std::isnan(DistortionShiftUnits(3000.0, 0.5, kHerreraAlpha0, 0.01)));
  EXPECT_TRUE(std::isnan(DistortionShiftUnits(1.0, 0.0, kHerreraAlpha0, kHerreraAlpha1)));
}

class SensorModelFiles : public test::TempDirTest {};

TEST_F(SensorModelFiles, PatternImagesReadAsTheBuiltInPattern) {
  const cv::Mat1f pattern = HerreraPattern(640, 480);
  WriteDistortionPattern(pattern, Path("p.exr"));
  WriteDistortionPattern(pattern, Path("p.png"));
  cv::Mat1f big = HerreraPattern(1280, 960);
  WriteDistortionPattern(big, Path("big.exr"));
  for (const char* name : {"p.exr", "p.png", "big.exr"}) {
    WriteText(std::string(name) + ".json", std::string("{\"distortion\": \"") + name + "\"}");
  }
  const CastResult scene = Varied();
  const DepthImage builtin = ApplySensorModel(scene, DepthSensorModel::KinectDistorted(), kK, 4);
  // Float EXR: the same pattern, so the same frame bit for bit.
  const DepthSensorModel exr = ReadSensorModel(Path("p.exr.json"));
  EXPECT_EQ(exr.distortion, Path("p.exr"));
  EXPECT_EQ(Differing(ApplySensorModel(scene, exr, kK, 4), builtin), 0);
  // PNG holds 1/100 units; a larger image is resized to the frame.
  const DepthSensorModel quiet = Noiseless(DepthSensorModel::KinectDistorted());
  const DepthImage exact = ApplySensorModel(scene, quiet, kK, 4);
  for (const char* name : {"p.png.json", "big.exr.json"}) {
    DepthSensorModel model = Noiseless(ReadSensorModel(Path(name)));
    cv::Mat1f a, b;
    ApplySensorModel(scene, model, kK, 4).convertTo(a, CV_32F);
    exact.convertTo(b, CV_32F);
    const cv::Mat1f diff = a - b;
    EXPECT_LT(cv::norm(diff, cv::NORM_INF), 0.004) << name;
    EXPECT_GT(cv::norm(diff, cv::NORM_INF), 0.0) << name;
  }
  // At a quarter scale the pattern is the same over the frame.
  const CameraIntrinsics quarter = ScaledIntrinsics(kK, 0.25);
  EXPECT_EQ(DistortionPattern(exr, quarter.width, quarter.height).cols, 160);
}

TEST_F(SensorModelFiles, BadPatternsAreOneLineNamingTheFile) {
  auto message = [](const auto& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no InputError");
  };
  auto expect = [&](const std::string& sensor_json, const std::string& file,
                    const std::string& problem) {
    const std::string path = WriteText("s.json", sensor_json);
    const std::string what = message([&] {
      const DepthSensorModel m = ReadSensorModel(path);
      CheckDistortionFits(m, kK);
    });
    EXPECT_NE(what.find(file), std::string::npos) << what;
    EXPECT_NE(what.find(problem), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  };
  expect("{\"distortion\": \"missing.exr\"}", Path("missing.exr"), "no such");
  cv::imwrite(Path("eight.png"), cv::Mat1b(480, 640, std::uint8_t{128}));
  expect("{\"distortion\": \"eight.png\"}", Path("eight.png"), "16-bit");
  WriteText("corrupt.png", "\x89PNG\r\n\x1a\n not really");
  expect("{\"distortion\": \"corrupt.png\"}", Path("corrupt.png"), "corrupt PNG header");
  WriteDistortionPattern(cv::Mat1f(640, 640, 1.f), Path("square.exr"));
  expect("{\"distortion\": \"square.exr\"}", Path("square.exr"), "aspect ratio");
  cv::imwrite(Path("colour.exr"), cv::Mat3f(480, 640, cv::Vec3f(1, 1, 1)));
  expect("{\"distortion\": \"colour.exr\"}", Path("colour.exr"), "one float channel");
  expect("{\"distortion\": \"p.tiff\"}", Path("p.tiff"), ".exr");
  expect("{\"distortion\": 3}", Path("s.json"), "'distortion'");
  expect("{\"distortion\": \"herrera\", \"distortion_alpha1\": -1}", Path("s.json"),
         "distortion_alpha1");
  DepthSensorModel bad = DepthSensorModel::KinectDistorted();
  bad.distortion_scale = 11;
  EXPECT_EQ(test::OptionErrorKey([&] { bad.Check(); }), "distortion_scale");
}

}  // namespace
}  // namespace floorbench::sim
