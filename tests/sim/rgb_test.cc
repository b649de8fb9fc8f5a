// The RGB camera against closed-form light transport and camera geometry: Lambert under a point
// light, hard shadows of a floating occluder, texture colours, the camera's offset on the rig,
// exposure and sensor noise.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>

#include "core/camera.h"
#include "sim/rgb_camera.h"
#include "sim/shading.h"
#include "tests/testing/meshes.h"

namespace floorbench::sim {
namespace {

using test::Box;
using test::Quad;

const CameraIntrinsics kK = KinectV1RgbIntrinsics();
constexpr double kPi = std::numbers::pi;

Mesh Floor(float half = 30.f) {
  Mesh floor = test::Floor(half);
  floor.uvs = {{-half, -half}, {half, -half}, {half, half}, {-half, half}};  // 1 m per repeat
  floor.material = 0;
  return floor;
}

Scene GreyFloorScene(float albedo) {
  Scene scene;
  Material grey;
  grey.base_color = {albedo, albedo, albedo, 1.f};
  scene.materials = {grey};
  scene.meshes = {Floor()};
  return scene;
}

// A white floor with `texture` (1 m a repeat), and a light straight down under which radiance is
// the albedo.
Scene TexturedFloorScene(const cv::Mat3b& texture) {
  Scene scene = GreyFloorScene(1.f);
  scene.textures = {texture};
  scene.materials[0].texture = 0;
  return scene;
}
Light OverheadSun() {
  Light sun;
  sun.direction_in_world = {0, -1, 0};
  sun.intensity = kPi;
  return sun;
}

// Where the camera ray through pixel (u, v) meets the floor y = 0, if it does within 20 m.
std::optional<Eigen::Vector3d> FloorPoint(const Eigen::Isometry3d& world_from_camera, int u,
                                          int v) {
  const Eigen::Vector3d o = world_from_camera.translation();
  const Eigen::Vector3d d = world_from_camera.linear() * kK.Ray(u, v);
  if (d.y() >= -1e-6) return std::nullopt;
  const Eigen::Vector3d p = o - o.y() / d.y() * d;
  if ((p - o).norm() > 20) return std::nullopt;
  return p;
}

TEST(RgbCamera, LambertFloorUnderAPointLightMatchesTheClosedForm) {
  const Scene scene = GreyFloorScene(0.5f);
  const RayCaster caster(scene);
  Light bulb;
  bulb.type = Light::Type::kPoint;
  bulb.position_in_world = {0.4, 2.5, 2.0};
  bulb.intensity = 100;
  const Eigen::Isometry3d pose = CameraPose::FromRig(0.6, 25).WorldFromCamera();
  const cv::Mat3f radiance = caster.Shade(kK, pose, {bulb}, {});
  int checked = 0;
  for (int v = 0; v < kK.height; v += 3) {
    for (int u = 0; u < kK.width; u += 3) {
      const auto p = FloorPoint(pose, u, v);
      if (!p) continue;
      const Eigen::Vector3d to = bulb.position_in_world - *p;
      const double cosine = to.y() / to.norm();
      const double expected = 0.5 / kPi * bulb.intensity * cosine / to.squaredNorm();
      for (int c = 0; c < 3; ++c) {
        ASSERT_NEAR(radiance(v, u)[c], expected, 1e-4 * expected + 1e-7) << u << "," << v;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 15000);
}

// A 0.6 x 0.6 m board floating at y = 0.5 above the floor, under a light travelling along
// (a, -1, 0): a floor point is in shadow iff |x - 0.5 a| < 0.3 and 1.5 < z < 2.1.
TEST(RgbCamera, HardShadowOfAFloatingBoardFallsWhereTheLightSays) {
  Scene scene = GreyFloorScene(0.6f);
  scene.meshes.push_back(Quad({-0.3f, 0.5f, 1.5f}, {0.3f, 0.5f, 1.5f}, {0.3f, 0.5f, 2.1f},
                              {-0.3f, 0.5f, 2.1f}, Label::kObstacle));
  const RayCaster caster(scene);
  const Eigen::Isometry3d pose = CameraPose::FromRig(1.2, 40).WorldFromCamera();
  for (double a : {0.0, 0.5}) {
    Light sun;
    sun.direction_in_world = Eigen::Vector3d(a, -1, 0).normalized();
    sun.intensity = 100;
    ShadeOptions options;
    options.ambient_lux = 10;
    const cv::Mat3f radiance = caster.Shade(kK, pose, {sun}, options);
    const double cosine = 1 / std::sqrt(1 + a * a);
    const double lit = 0.6 / kPi * (10 + 100 * cosine), dark = 0.6 / kPi * 10;
    int in_shadow = 0, in_light = 0;
    for (int v = 0; v < kK.height; v += 2) {
      for (int u = 0; u < kK.width; u += 2) {
        const auto p = FloorPoint(pose, u, v);
        if (!p) continue;
        // Skip rays that meet the board first, and points within 1 cm of the shadow's edge.
        const Eigen::Vector3d o = pose.translation(), d = pose.linear() * kK.Ray(u, v);
        const Eigen::Vector3d q = o + (0.5 - o.y()) / d.y() * d;
        if (std::abs(q.x()) <= 0.3 && q.z() >= 1.5 && q.z() <= 2.1) continue;
        const double dx = 0.3 - std::abs(p->x() - 0.5 * a);
        const double dz = std::min(p->z() - 1.5, 2.1 - p->z());
        if (std::abs(dx) < 0.01 || std::abs(dz) < 0.01) continue;
        const bool shadowed = dx > 0 && dz > 0;
        ASSERT_NEAR(radiance(v, u)[1], shadowed ? dark : lit, 1e-4) << a << ": " << u << "," << v;
        (shadowed ? in_shadow : in_light)++;
      }
    }
    EXPECT_GT(in_shadow, 1000) << a;
    EXPECT_GT(in_light, 10000) << a;
  }
}

TEST(RgbCamera, TexturedFloorShowsTheTextureColoursAtTheirWorldPositions) {
  // 64 x 64 texels, four 16-texel squares a side: 25 cm squares with 1 m per repeat.
  const cv::Vec3b a(40, 40, 200), b(220, 120, 20);  // BGR
  cv::Mat3b checker(64, 64);
  for (int r = 0; r < 64; ++r) {
    for (int c = 0; c < 64; ++c) checker(r, c) = ((r / 16 + c / 16) % 2 == 0) ? a : b;
  }
  const Scene scene = TexturedFloorScene(checker);
  const RayCaster caster(scene);
  const Light sun = OverheadSun();
  const Eigen::Isometry3d pose = CameraPose::FromRig(0.8, 30).WorldFromCamera();
  const cv::Mat3f radiance = caster.Shade(kK, pose, {sun}, {});
  int checked = 0;
  for (int v = 0; v < kK.height; v += 3) {
    for (int u = 0; u < kK.width; u += 3) {
      const auto p = FloorPoint(pose, u, v);
      if (!p || (p->head<2>() - pose.translation().head<2>()).norm() > 4) continue;
      // uv = (x, z) metres; stay 2 texels clear of square edges (bilinear reach is 1).
      const double s = 4 * (p->x() - std::floor(p->x())), t = 4 * (p->z() - std::floor(p->z()));
      const double fs = s - std::floor(s), ft = t - std::floor(t);
      if (fs < 0.13 || fs > 0.87 || ft < 0.13 || ft > 0.87) continue;
      const bool is_a = (static_cast<int>(s) + static_cast<int>(t)) % 2 == 0;
      const cv::Vec3b& bgr = is_a ? a : b;
      for (int c = 0; c < 3; ++c) {
        ASSERT_NEAR(radiance(v, u)[c], SrgbToLinear(bgr[2 - c] / 255.f), 1e-4) << u << "," << v;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 3000);
}

TEST(RgbCamera, SitsAtItsOffsetFromTheDepthCamera) {
  // A thin upright bar 2 m ahead and no floor: only the bar has radiance.
  Scene scene;
  scene.meshes = {Box({0.10f, -1.f, 1.9f}, {0.14f, 2.f, 2.0f}, Label::kObstacle)};
  const RayCaster caster(scene);
  const Eigen::Isometry3d world_from_depth = CameraPose::FromRig(0.6, 0).WorldFromCamera();
  RgbCamera camera;
  camera.supersample = 1;
  for (const double offset : {0.0, 0.025, 0.1}) {
    camera.offset_in_depth_m = {offset, 0, 0};
    const Eigen::Isometry3d world_from_rgb = world_from_depth * camera.DepthFromRgb();
    const cv::Mat3f radiance = RenderRadiance(caster, camera, world_from_rgb, {});
    // The bar's silhouette spans its corners' projections in the RGB camera.
    double lo = 1e9, hi = -1e9;
    for (const double x : {0.10, 0.14}) {
      for (const double z : {1.9, 2.0}) {
        const double u = kK.Project(world_from_rgb.inverse() * Eigen::Vector3d(x, 0.6, z)).x();
        lo = std::min(lo, u);
        hi = std::max(hi, u);
      }
    }
    const int row = kK.height / 2;
    for (int u = 0; u < kK.width; ++u) {
      const bool lit = radiance(row, u)[0] > 0;
      if (u < lo - 1 || u > hi + 1) {
        EXPECT_FALSE(lit) << offset << ": " << u;
      } else if (u > lo + 1 && u < hi - 1) {
        EXPECT_TRUE(lit) << offset << ": " << u;
      }
    }
  }
}

TEST(RgbCamera, SupersamplingAveragesTheFinerGrid) {
  // A vertical edge through the middle of a pixel column: that column comes out half lit.
  Scene scene = GreyFloorScene(1.f);
  const RayCaster caster(scene);
  RgbCamera camera;
  camera.ambient_lux = kPi;  // radiance 1 everywhere on the floor
  camera.supersample = 4;
  const Eigen::Isometry3d pose = CameraPose::FromRig(0.6, 20).WorldFromCamera();
  Light off;
  off.intensity = 0;  // ambient light only
  const cv::Mat3f radiance = RenderRadiance(caster, camera, pose, {off});
  ASSERT_EQ(radiance.cols, kK.width);
  ASSERT_EQ(radiance.rows, kK.height);
  // The floor's far edge (world z = 30) crosses the middle column at row cy + f t, from
  // z(t) = h (cos - sin t) / (sin + cos t); the pixel there is covered below the edge only.
  const double h = 0.6, c = std::cos(kPi / 9), s = std::sin(kPi / 9);
  const double edge = kK.cy + kK.fy * (h * c - 30 * s) / (h * s + 30 * c);
  const int row = static_cast<int>(std::floor(edge + 0.5));
  ASSERT_GT(row, 10);
  EXPECT_NEAR(radiance(row + 3, 320)[0], 1.0, 1e-4);
  EXPECT_EQ(radiance(row - 3, 320)[0], 0.f);
  EXPECT_NEAR(radiance(row, 320)[0], row + 0.5 - edge, 0.13);
}

// The adaptive-supersampling tests' view: a sun, and one camera rendered three ways.
Light TestSun() {
  Light sun;
  sun.direction_in_world = Eigen::Vector3d(0.5, -1, 0.2).normalized();
  sun.intensity = 100;
  return sun;
}

struct ThreeRenders {
  cv::Mat3f adaptive, full, single;  // adaptive n x n, n x n on every pixel, one ray a pixel
};

ThreeRenders RenderThreeWays(const RayCaster& caster, RgbCamera camera) {
  const Eigen::Isometry3d pose = CameraPose::FromRig(1.2, 35).WorldFromCamera();
  ThreeRenders r;
  camera.adaptive = true;
  r.adaptive = RenderRadiance(caster, camera, pose, {TestSun()});
  camera.adaptive = false;
  r.full = RenderRadiance(caster, camera, pose, {TestSun()});
  camera.supersample = 1;
  r.single = RenderRadiance(caster, camera, pose, {TestSun()});
  return r;
}

TEST(RgbCamera, AdaptiveSupersamplingMatchesTheFullGridAtEdgesAndShadows) {
  // Untextured, lit by the sun: inside a surface or a shadow radiance is constant, so the one
  // centre sample equals the 2 x 2 mean; across edges the 2 x 2 samples are the full grid's.
  Scene scene = GreyFloorScene(0.6f);
  scene.meshes.push_back(Quad({-0.3f, 0.5f, 1.5f}, {0.3f, 0.5f, 1.5f}, {0.3f, 0.5f, 2.1f},
                              {-0.3f, 0.5f, 2.1f}, Label::kObstacle));
  scene.meshes.push_back(Box({0.4f, 0.f, 2.4f}, {0.8f, 0.3f, 2.8f}, Label::kObstacle));
  const RayCaster caster(scene);
  RgbCamera camera;
  camera.ambient_lux = 10;
  ASSERT_TRUE(camera.adaptive);  // the default
  const auto [adaptive, full, single] = RenderThreeWays(caster, camera);
  const float dark = 0.6f / static_cast<float>(kPi) * 10;
  int differ = 0, partial = 0;
  for (int v = 0; v < kK.height; ++v) {
    for (int u = 0; u < kK.width; ++u) {
      const float a = adaptive(v, u)[1], f = full(v, u)[1];
      differ += std::abs(a - f) > 1e-4f * dark;
      // Where supersampling changes the pixel: an edge or a shadow boundary crosses it.
      partial += std::abs(f - single(v, u)[1]) > 0.01f * dark;
    }
  }
  EXPECT_GT(partial, 500);          // edges and shadow boundaries were supersampled ...
  EXPECT_LE(differ, 5) << partial;  // ... exactly as the full grid (rays grazing an edge aside)
}

TEST(RgbCamera, AdaptiveSupersamplingFindsEdgesAtImageBordersOfAnySize) {
  // Small crops of a 640 x 480 view, centred on the corner of a box (its edges and its shadow's
  // cross the crop): their first and last columns and rows have fewer neighbours, and must still
  // be supersampled where an edge passes between pixel centres, as the full grid is.
  Scene scene = GreyFloorScene(0.6f);
  // The optical axis meets the floor 1.2 / tan 35 = 1.714 m ahead; the box's near left corner
  // is there.
  scene.meshes.push_back(Box({0.f, 0.f, 1.714f}, {0.5f, 0.4f, 2.3f}, Label::kObstacle));
  const RayCaster caster(scene);
  const Eigen::Isometry3d pose = CameraPose::FromRig(1.2, 35).WorldFromCamera();
  int supersampled = 0;
  // One row or column has no neighbours across an edge along it: those sizes only render.
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {1, 5}, {5, 1}}) {
    RgbCamera camera;
    camera.intrinsics.width = w;
    camera.intrinsics.height = h;
    const cv::Mat3f radiance = RenderRadiance(caster, camera, pose, {TestSun()});
    EXPECT_TRUE(cv::checkRange(radiance)) << w << "x" << h;
  }
  for (const auto& [w, h] :
       std::vector<std::pair<int, int>>{{2, 2}, {2, 3}, {3, 2}, {7, 5}, {16, 12}}) {
    RgbCamera camera;
    camera.ambient_lux = 10;
    camera.intrinsics.width = w;
    camera.intrinsics.height = h;
    camera.intrinsics.cx = (w - 1) / 2.0 + 0.3;  // edges off the pixel centres
    camera.intrinsics.cy = (h - 1) / 2.0 + 0.2;
    const auto [adaptive, full, single] = RenderThreeWays(caster, camera);
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const float a = adaptive(v, u)[1], f = full(v, u)[1];
        supersampled += std::abs(f - single(v, u)[1]) > 1e-3f;
        EXPECT_NEAR(a, f, 1e-4f) << w << "x" << h << " at " << u << "," << v;
      }
    }
  }
  EXPECT_GT(supersampled, 10);  // edges did cross these pixels
}

TEST(RgbCamera, MipMappedTexturesAliasLessThanPointSamples) {
  // Texel-sized checks, 64 a metre: beyond a metre or two a pixel covers many, and their mean is
  // linear 0.5. Reference: 8 x 8 point samples a pixel; compared at a quarter of the resolution.
  cv::Mat3b checker(64, 64);
  for (int r = 0; r < 64; ++r) {
    for (int c = 0; c < 64; ++c)
      checker(r, c) = (r + c) % 2 ? cv::Vec3b(255, 255, 255) : cv::Vec3b();
  }
  const Scene scene = TexturedFloorScene(checker);
  const RayCaster caster(scene);
  const Light sun = OverheadSun();
  const Eigen::Isometry3d pose = CameraPose::FromRig(0.8, 15).WorldFromCamera();
  RgbCamera camera;
  camera.intrinsics = ScaledIntrinsics(kK, 0.25);
  camera.ambient_lux = 0;
  camera.shadows = false;
  camera.adaptive = false;
  camera.supersample = 8;
  const cv::Mat3f reference = RenderRadiance(caster, camera, pose, {sun});
  camera.supersample = 2;
  const cv::Mat3f point = RenderRadiance(caster, camera, pose, {sun});
  camera.adaptive = true;
  const cv::Mat3f filtered = RenderRadiance(caster, camera, pose, {sun});
  // Far: the upper two thirds of the floor, where a pixel covers two texels or more. Near, one
  // filtered sample keeps more of a texel's contrast than 2 x 2 samples would (still, overall,
  // nearer the reference).
  double point_error[2] = {0, 0}, filtered_error[2] = {0, 0};
  int pixels[2] = {0, 0};
  for (int v = 0; v < reference.rows; ++v) {
    for (int u = 0; u < reference.cols; ++u) {
      if (!(reference(v, u)[0] > 0)) continue;  // sky
      const int near = v >= 80;
      point_error[near] += std::abs(point(v, u)[0] - reference(v, u)[0]);
      filtered_error[near] += std::abs(filtered(v, u)[0] - reference(v, u)[0]);
      ++pixels[near];
    }
  }
  ASSERT_GT(pixels[0], 3000);
  ASSERT_GT(pixels[1], 3000);
  EXPECT_LT(filtered_error[0], 0.35 * point_error[0])
      << "far, mean error: mip-mapped " << filtered_error[0] / pixels[0] << ", point-sampled "
      << point_error[0] / pixels[0];
  EXPECT_LT(filtered_error[0] + filtered_error[1], point_error[0] + point_error[1]);
}

TEST(RgbCamera, ExposureEncodesSrgbAndNoiseHasItsSigma) {
  cv::Mat3f radiance(200, 500);
  for (int v = 0; v < radiance.rows; ++v) {
    for (int u = 0; u < radiance.cols; ++u) radiance(v, u) = cv::Vec3f(0.05f, 0.2f, 0.8f);
  }
  const cv::Mat3b clean = ExposeRgb(radiance, 1.0, 0.0, 1);
  EXPECT_EQ(clean(0, 0)[2], std::lround(255 * LinearToSrgb(0.05f)));  // red, in BGR order
  EXPECT_EQ(clean(0, 0)[1], std::lround(255 * LinearToSrgb(0.2f)));
  EXPECT_EQ(clean(0, 0)[0], std::lround(255 * LinearToSrgb(0.8f)));
  EXPECT_EQ(ExposeRgb(radiance, 2.0, 0.0, 1)(0, 0)[0], 255);  // saturates
  const cv::Mat3f broken(1, 1, cv::Vec3f(std::nanf(""), 0.5f, 0.5f));
  EXPECT_EQ(ExposeRgb(broken, 1.0, 0.0, 1)(0, 0)[2], 0);  // NaN reads black
  const cv::Mat3b noisy = ExposeRgb(radiance, 1.0, 3.0, 7);
  const double level = 255 * LinearToSrgb(0.2f);  // before rounding
  double sum = 0, sum2 = 0;
  for (int v = 0; v < noisy.rows; ++v) {
    for (int u = 0; u < noisy.cols; ++u) {
      const double e = static_cast<double>(noisy(v, u)[1]) - level;
      sum += e;
      sum2 += e * e;
    }
  }
  const double n = static_cast<double>(noisy.total());
  const double sigma = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  EXPECT_NEAR(sigma, std::sqrt(9.0 + 1.0 / 12), 0.1);  // Gaussian plus 8-bit rounding
  EXPECT_NEAR(sum / n, 0.0, 0.05);
  const cv::Mat3b again = ExposeRgb(radiance, 1.0, 3.0, 7);
  EXPECT_EQ(cv::norm(noisy, again, cv::NORM_L1), 0.0);
  EXPECT_GT(cv::norm(noisy, ExposeRgb(radiance, 1.0, 3.0, 8), cv::NORM_L1), 0.0);
}

TEST(RgbCamera, AutoExposurePutsTheBrightEndAtNinetyPercent) {
  cv::Mat3f radiance(100, 100, cv::Vec3f(0, 0, 0));  // no surface: ignored
  for (int i = 0; i < 5000; ++i) {
    const float y = 0.01f * static_cast<float>(i % 100 + 1);  // luminance 0.01 .. 1.00
    radiance(i / 100, i % 100) = cv::Vec3f(y, y, y);
  }
  EXPECT_NEAR(AutoExposure(radiance), 0.9 / 0.98, 0.9 / 0.98 * 0.011);
  EXPECT_EQ(AutoExposure(cv::Mat3f(10, 10, cv::Vec3f(0, 0, 0))), 0.0);  // nothing lit
  cv::Mat3f blinding(10, 10, cv::Vec3f(0, 0, 0));
  blinding(0, 0) = cv::Vec3f(std::numeric_limits<float>::infinity(), 0, 0);
  EXPECT_EQ(AutoExposure(blinding), 0.0);  // an infinite light is no bright end
}

// A shot's exposure: the camera's own, else the first lit frame's, kept; dark frames get 1.
TEST(RgbCamera, FrameExposureIsFixedByTheFirstLitFrame) {
  const cv::Mat3f dark(8, 8, cv::Vec3f(0, 0, 0)), lit(8, 8, cv::Vec3f(0.5f, 0.5f, 0.5f));
  const cv::Mat3f brighter(8, 8, cv::Vec3f(2, 2, 2));
  const RgbCamera automatic;
  double fixed = 0;
  EXPECT_EQ(FrameExposure(automatic, dark, &fixed), 1.0);
  EXPECT_EQ(fixed, 0.0);  // nothing lit fixes nothing
  EXPECT_DOUBLE_EQ(FrameExposure(automatic, lit, &fixed), AutoExposure(lit));
  EXPECT_DOUBLE_EQ(FrameExposure(automatic, brighter, &fixed), AutoExposure(lit));  // kept
  EXPECT_DOUBLE_EQ(fixed, AutoExposure(lit));
  EXPECT_DOUBLE_EQ(FrameExposure(automatic, brighter), AutoExposure(brighter));  // a frame alone
  EXPECT_EQ(FrameExposure(automatic, dark), 1.0);
  RgbCamera manual;
  manual.exposure = 0.25;
  fixed = 0;
  EXPECT_EQ(FrameExposure(manual, dark, &fixed), 0.25);
  EXPECT_EQ(fixed, 0.25);
  EXPECT_EQ(FrameExposure(manual, lit), 0.25);
}

TEST(RgbCamera, ReadsItsJsonAndRejectsBadFields) {
  const RgbCamera c =
      ReadRgbCamera(nlohmann::json::parse(R"({"fx": 500, "width": 320, "height": 240, "cx": 159.5,
                                "offset_m": [0.02, 0, 0.001], "supersample": 1,
                                "shadows": false, "adaptive": true, "noise_sigma": 0})"),
                    "rig.json");
  EXPECT_EQ(c.intrinsics.fx, 500);
  EXPECT_EQ(c.intrinsics.fy, 525);  // default kept
  EXPECT_EQ(c.intrinsics.width, 320);
  EXPECT_TRUE(c.offset_in_depth_m.isApprox(Eigen::Vector3d(0.02, 0, 0.001)));
  EXPECT_FALSE(c.shadows);
  EXPECT_TRUE(c.adaptive);
  EXPECT_EQ(ReadRgbCamera(RgbCameraJson(c), "again").intrinsics.cx, 159.5);
  EXPECT_TRUE(ReadRgbCamera(RgbCameraJson(c), "again").adaptive);
  for (const char* bad :
       {R"({"fx": -1})", R"({"width": 10.5})", R"({"offset_m": [1, 2]})", R"({"supersample": 0})",
        R"({"shadows": 1})", R"({"adaptive": "yes"})", R"({"noise_sigma": "2"})", R"([1, 2])"}) {
    EXPECT_THROW(ReadRgbCamera(nlohmann::json::parse(bad), "rig.json"), InputError) << bad;
  }
}

}  // namespace
}  // namespace floorbench::sim
