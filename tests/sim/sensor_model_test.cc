// The depth sensor model against its own closed form, Nguyen et al.'s axial model, and the
// Kinect's 1/8-pixel disparity steps.
#include "sim/sensor_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "tests/testing/option_error.h"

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

}  // namespace
}  // namespace floorbench::sim
