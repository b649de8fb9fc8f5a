// Shading's pieces against their closed forms: sRGB, texture lookup, light falloff.
#include "sim/shading.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

namespace floorbench::sim {
namespace {

TEST(Shading, SrgbTransferMatchesTheStandard) {
  EXPECT_FLOAT_EQ(SrgbToLinear(0.f), 0.f);
  EXPECT_FLOAT_EQ(SrgbToLinear(1.f), 1.f);
  EXPECT_NEAR(SrgbToLinear(0.5f), 0.21404f, 1e-5);         // IEC 61966-2-1
  EXPECT_NEAR(SrgbToLinear(0.04f), 0.04f / 12.92f, 1e-7);  // the linear toe
  for (float x = 0.f; x <= 1.f; x += 0.01f) EXPECT_NEAR(LinearToSrgb(SrgbToLinear(x)), x, 1e-5);
}

cv::Mat3b TwoByTwo() {
  cv::Mat3b t(2, 2);
  t(0, 0) = {0, 0, 255};  // red (BGR)
  t(0, 1) = {0, 255, 0};  // green
  t(1, 0) = {255, 0, 0};  // blue
  t(1, 1) = {128, 128, 128};
  return t;
}

// A scene whose one material is TwoByTwo() times base_color.
Scene TexturedScene(const Eigen::Vector4f& base_color) {
  Scene scene;
  scene.textures = {TwoByTwo()};
  Material material;
  material.base_color = base_color;
  material.texture = 0;
  scene.materials = {material};
  return scene;
}

// A triangle on the floor with that material and these UVs at its corners.
Mesh TexturedTriangle(std::vector<Eigen::Vector2f> uvs) {
  Mesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}};
  mesh.uvs = std::move(uvs);
  mesh.triangles = {{0, 1, 2}};
  mesh.material = 0;
  return mesh;
}

TEST(Shading, TextureTexelCentresGiveTheirLinearColour) {
  const cv::Mat3b t = TwoByTwo();
  const Eigen::Vector3f grey = Eigen::Vector3f::Constant(SrgbToLinear(128.f / 255.f));
  EXPECT_TRUE(SampleTexture(t, {0.25f, 0.25f}).isApprox(Eigen::Vector3f(1, 0, 0)));
  EXPECT_TRUE(SampleTexture(t, {0.75f, 0.25f}).isApprox(Eigen::Vector3f(0, 1, 0)));
  EXPECT_TRUE(SampleTexture(t, {0.25f, 0.75f}).isApprox(Eigen::Vector3f(0, 0, 1)));
  EXPECT_TRUE(SampleTexture(t, {0.75f, 0.75f}).isApprox(grey));
}

TEST(Shading, TextureRepeatsAndInterpolatesInLinearLight) {
  const cv::Mat3b t = TwoByTwo();
  for (const Eigen::Vector2f& shift :
       {Eigen::Vector2f(1, 0), Eigen::Vector2f(-3, 2), Eigen::Vector2f(1000, -1000)}) {
    EXPECT_TRUE(SampleTexture(t, Eigen::Vector2f(0.25f, 0.75f) + shift)
                    .isApprox(Eigen::Vector3f(0, 0, 1), 1e-4f))
        << shift.transpose();
  }
  // Halfway between red and green, and across the wrap from green back to red.
  EXPECT_TRUE(SampleTexture(t, {0.5f, 0.25f}).isApprox(Eigen::Vector3f(0.5f, 0.5f, 0)));
  EXPECT_TRUE(SampleTexture(t, {1.0f, 0.25f}).isApprox(Eigen::Vector3f(0.5f, 0.5f, 0)));
}

TEST(Shading, FarOutTextureCoordinatesKeepTheirDetail) {
  const cv::Mat3b t = TwoByTwo();
  for (const float u : {0.1f, 0.37f, 0.62f, 0.9f}) {
    const Eigen::Vector3f near = SampleTexture(t, {u, 0.3f});
    // 4096 repeats out a float still holds the fraction to 5e-4: the lookup must keep it.
    EXPECT_TRUE(SampleTexture(t, {u + 4096.f, 0.3f - 8192.f}).isApprox(near, 1e-2f)) << u;
  }
  EXPECT_TRUE(SampleTexture(t, {1e36f, 0.25f}).allFinite());
  // Through a triangle: UVs thousands of repeats out give the albedo of the same UVs near 0.
  const Scene scene = TexturedScene({1.f, 1.f, 1.f, 1.f});
  const Mesh mesh = TexturedTriangle({{0.1f, 0.1f}, {0.9f, 0.1f}, {0.1f, 0.9f}});
  Mesh far = mesh;
  for (Eigen::Vector2f& uv : far.uvs) uv += Eigen::Vector2f(4096.f, -8192.f);
  for (const auto& [b1, b2] : {std::pair{0.3f, 0.2f}, std::pair{0.05f, 0.7f}}) {
    EXPECT_TRUE(SurfaceAlbedo(scene, far, 0, b1, b2)
                    .isApprox(SurfaceAlbedo(scene, mesh, 0, b1, b2), 1e-3f));
  }
}

TEST(Shading, AlbedoIsTheBaseColourTimesTheTextureAtTheBarycentre) {
  const Scene scene = TexturedScene({0.5f, 1.f, 1.f, 1.f});
  Mesh mesh = TexturedTriangle({{0.25f, 0.25f}, {0.75f, 0.25f}, {0.25f, 0.75f}});
  EXPECT_TRUE(SurfaceAlbedo(scene, mesh, 0, 0, 0).isApprox(Eigen::Vector3f(0.5f, 0, 0)));
  EXPECT_TRUE(SurfaceAlbedo(scene, mesh, 0, 1, 0).isApprox(Eigen::Vector3f(0, 1, 0)));
  EXPECT_TRUE(SurfaceAlbedo(scene, mesh, 0, 0, 1).isApprox(Eigen::Vector3f(0, 0, 1)));
  mesh.material = -1;  // glTF's default material
  EXPECT_TRUE(SurfaceAlbedo(scene, mesh, 0, 0.2f, 0.2f).isApprox(Eigen::Vector3f::Constant(0.8f)));
}

TEST(Shading, PointLightFallsOffWithTheSquareOfDistance) {
  Light light;
  light.type = Light::Type::kPoint;
  light.position_in_world = {1, 3, -2};
  light.intensity = 50;
  light.color = {1, 0.5, 0.25};
  const Eigen::Vector3d p(1, 0, 2);
  const LightSample s = SampleLight(light, p);
  EXPECT_NEAR(s.distance_m, 5.0, 1e-12);
  EXPECT_TRUE(s.to_light.isApprox(Eigen::Vector3d(0, 0.6, -0.8)));
  EXPECT_TRUE(s.irradiance.isApprox(Eigen::Vector3d(2, 1, 0.5)));  // 50 / 25 per unit colour
  light.range_m = 5.0;  // KHR_lights_punctual's window reaches 0 at the range
  EXPECT_NEAR(SampleLight(light, p).irradiance.norm(), 0.0, 1e-12);
  light.range_m = 10.0;
  EXPECT_NEAR(SampleLight(light, p).irradiance.x(), 2.0 * (1 - std::pow(0.5, 4)), 1e-12);
}

TEST(Shading, SpotConeIsFullInsideAndDarkOutside) {
  Light spot;
  spot.type = Light::Type::kSpot;
  spot.position_in_world = {0, 2, 0};
  spot.direction_in_world = {0, -1, 0};
  spot.intensity = 4;
  spot.inner_cone_rad = 0.2;
  spot.outer_cone_rad = 0.4;
  EXPECT_NEAR(SampleLight(spot, {0, 0, 0}).irradiance.x(), 1.0, 1e-12);  // on axis: 4 / 2^2
  const double inside = 2 * std::tan(0.15), outside = 2 * std::tan(0.45);
  EXPECT_NEAR(SampleLight(spot, {inside, 0, 0}).irradiance.x(), 4 / (4 + inside * inside), 1e-12);
  EXPECT_EQ(SampleLight(spot, {outside, 0, 0}).irradiance.x(), 0.0);
  // In the penumbra: KHR_lights_punctual's ((cos - cos_outer) / (cos_inner - cos_outer))^2.
  const double x = 2 * std::tan(0.3), d2 = 4 + x * x;
  const double blend = (std::cos(0.3) - std::cos(0.4)) / (std::cos(0.2) - std::cos(0.4));
  EXPECT_NEAR(SampleLight(spot, {x, 0, 0}).irradiance.x(), blend * blend * 4 / d2, 1e-12);
  spot.inner_cone_rad = spot.outer_cone_rad;  // a hard-edged spot (Blender writes these)
  EXPECT_NEAR(SampleLight(spot, {inside, 0, 0}).irradiance.x(), 4 / (4 + inside * inside), 1e-12);
  EXPECT_EQ(SampleLight(spot, {outside, 0, 0}).irradiance.x(), 0.0);
}

TEST(Shading, DirectionalLightIsTheSameEverywhere) {
  Light sun;
  sun.direction_in_world = Eigen::Vector3d(1, -1, 0).normalized();
  sun.intensity = 100;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(50, -3, 7)}) {
    const LightSample s = SampleLight(sun, p);
    EXPECT_TRUE(std::isinf(s.distance_m));
    EXPECT_TRUE(s.to_light.isApprox(Eigen::Vector3d(-1, 1, 0).normalized()));
    EXPECT_TRUE(s.irradiance.isApprox(Eigen::Vector3d::Constant(100)));
  }
  for (const Light& light : DefaultLights()) {
    EXPECT_EQ(light.type, Light::Type::kDirectional);
    EXPECT_LT(light.direction_in_world.y(), 0.0) << light.name;  // from above
  }
}

// A black and white checkerboard of single texels: every 2 x 2 block averages to linear 0.5.
cv::Mat3b FineChecker(int rows, int cols) {
  cv::Mat3b t(rows, cols);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) t(r, c) = (r + c) % 2 ? cv::Vec3b(255, 255, 255) : cv::Vec3b();
  }
  return t;
}

TEST(Shading, MipLevelsHalveDownToOneTexelAveragingInLinearLight) {
  const MipTexture mip = BuildMipTexture(FineChecker(16, 64));
  ASSERT_EQ(mip.levels.size(), 7u);  // 64 wide: 64, 32, 16, 8, 4, 2, 1
  EXPECT_EQ(mip.levels[1].size(), cv::Size(32, 8));
  EXPECT_EQ(mip.levels[4].size(), cv::Size(4, 1));
  EXPECT_EQ(mip.levels[6].size(), cv::Size(1, 1));
  // Linear 0.5 in 8-bit sRGB: 188, at every level above the texture itself.
  const auto half = static_cast<std::uint8_t>(std::lround(255 * LinearToSrgb(0.5f)));
  ASSERT_EQ(half, 188);
  for (std::size_t l = 1; l < mip.levels.size(); ++l) {
    for (auto it = mip.levels[l].begin(); it != mip.levels[l].end(); ++it) {
      ASSERT_EQ(*it, cv::Vec3b(half, half, half)) << "level " << l;
    }
  }
  // Odd sides fold their last texel row or column into the one before it.
  const MipTexture odd = BuildMipTexture(cv::Mat3b(3, 5, cv::Vec3b(10, 20, 30)));
  EXPECT_EQ(odd.levels[1].size(), cv::Size(2, 1));
  EXPECT_EQ(odd.levels[1](0, 1), cv::Vec3b(10, 20, 30));
}

TEST(Shading, LevelOfDetailPicksAndBlendsMipLevels) {
  const cv::Mat3b t = FineChecker(8, 8);
  const MipTexture mip = BuildMipTexture(t);
  const float grey = SrgbToLinear(188.f / 255.f);
  for (const Eigen::Vector2f& uv :
       {Eigen::Vector2f(0.0625f, 0.0625f), Eigen::Vector2f(0.3f, 0.7f)}) {
    // At lod <= 0, exactly the texture's own bilinear lookup.
    EXPECT_EQ(SampleTextureLod(mip, uv, 0.f), SampleTexture(t, uv));
    EXPECT_EQ(SampleTextureLod(mip, uv, -2.f), SampleTexture(t, uv));
    EXPECT_TRUE(SampleTextureLod(mip, uv, 1.f).isApprox(Eigen::Vector3f::Constant(grey), 1e-6f));
    EXPECT_TRUE(SampleTextureLod(mip, uv, 9.f).isApprox(Eigen::Vector3f::Constant(grey), 1e-6f));
    // Halfway between levels 0 and 1: the mean of the two lookups.
    const Eigen::Vector3f mid = 0.5f * (SampleTexture(t, uv) + Eigen::Vector3f::Constant(grey));
    EXPECT_TRUE(SampleTextureLod(mip, uv, 0.5f).isApprox(mid, 1e-6f));
  }
}

TEST(Shading, AlbedoFilteredOverAFootprintOfTexelsUsesTheirLevel) {
  // The triangle spans 1 m and the whole 8 x 8 texture: 8 texels a metre.
  Scene scene;
  Material m;
  m.texture = 0;
  scene.materials = {m};
  scene.textures = {FineChecker(8, 8)};
  const Mesh mesh = TexturedTriangle({{0, 0}, {1, 0}, {0, 1}});
  const std::vector<MipTexture> mips = {BuildMipTexture(scene.textures[0])};
  const float grey = SrgbToLinear(188.f / 255.f);
  // No footprint, or under a texel: the point sample.
  const Eigen::Vector3f point = SurfaceAlbedo(scene, mesh, 0, 0.3f, 0.2f);
  EXPECT_EQ(SurfaceAlbedo(scene, mesh, 0, 0.3f, 0.2f, &mips, 0.f), point);
  EXPECT_EQ(SurfaceAlbedo(scene, mesh, 0, 0.3f, 0.2f, &mips, 0.1f), point);
  // 25 cm: 2 texels, level 1, where the checkerboard is grey.
  EXPECT_TRUE(SurfaceAlbedo(scene, mesh, 0, 0.3f, 0.2f, &mips, 0.25f)
                  .isApprox(Eigen::Vector3f::Constant(grey), 1e-6f));
  // The density a caster keeps per triangle: 8 texels a metre, and the same albedo given it.
  EXPECT_FLOAT_EQ(TexelDensity(scene, mesh, 0), 8.f);
  float texels = 0, given = 0;
  EXPECT_EQ(SurfaceAlbedo(scene, mesh, 0, 0.3f, 0.2f, &mips, 0.25f, &texels, 8.f),
            SurfaceAlbedo(scene, mesh, 0, 0.3f, 0.2f, &mips, 0.25f, &given));
  EXPECT_FLOAT_EQ(texels, 2.f);
  EXPECT_EQ(texels, given);
  // Untextured: no density.
  Scene plain = scene;
  plain.materials[0].texture = -1;
  EXPECT_EQ(TexelDensity(plain, mesh, 0), 0.f);
}

}  // namespace
}  // namespace floorbench::sim
