#include "sim/shading.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace floorbench::sim {
namespace {

// 8-bit sRGB to linear, once: texture lookups are the hot path of RGB rendering.
const std::array<float, 256>& SrgbTable() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) t[i] = SrgbToLinear(static_cast<float>(i) / 255.f);
    return t;
  }();
  return table;
}

int Wrap(int i, int n) {
  const int r = i % n;
  return r < 0 ? r + n : r;
}

}  // namespace

float SrgbToLinear(float c) {
  c = std::clamp(c, 0.f, 1.f);
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

float LinearToSrgb(float c) {
  c = std::clamp(c, 0.f, 1.f);
  return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.f / 2.4f) - 0.055f;
}

Eigen::Vector3f SampleTexture(const cv::Mat3b& bgr, const Eigen::Vector2f& uv) {
  const auto& lut = SrgbTable();
  // REPEAT keeps the fraction; taking it first keeps float precision for large coordinates.
  const float fu = std::isfinite(uv.x()) ? uv.x() - std::floor(uv.x()) : 0.f;
  const float fv = std::isfinite(uv.y()) ? uv.y() - std::floor(uv.y()) : 0.f;
  // Texel centres sit at half-integers, as in OpenGL.
  const float x = fu * static_cast<float>(bgr.cols) - 0.5f;
  const float y = fv * static_cast<float>(bgr.rows) - 0.5f;
  const float fx = std::floor(x), fy = std::floor(y);
  const float ax = x - fx, ay = y - fy;
  // Far-off UVs would overflow int; the fractional part is all REPEAT keeps.
  const int x0 = Wrap(static_cast<int>(std::fmod(fx, static_cast<float>(bgr.cols))), bgr.cols);
  const int y0 = Wrap(static_cast<int>(std::fmod(fy, static_cast<float>(bgr.rows))), bgr.rows);
  const int x1 = (x0 + 1) % bgr.cols, y1 = (y0 + 1) % bgr.rows;
  auto texel = [&](int r, int c) {
    const cv::Vec3b& p = bgr(r, c);
    return Eigen::Vector3f(lut[p[2]], lut[p[1]], lut[p[0]]);
  };
  return (1 - ay) * ((1 - ax) * texel(y0, x0) + ax * texel(y0, x1)) +
         ay * ((1 - ax) * texel(y1, x0) + ax * texel(y1, x1));
}

Eigen::Vector3f SurfaceAlbedo(const Scene& scene, const Mesh& mesh, int triangle, float b1,
                              float b2) {
  if (mesh.material < 0) return Eigen::Vector3f::Constant(0.8f);  // no material: light grey
  const Material& material = scene.materials[static_cast<std::size_t>(mesh.material)];
  Eigen::Vector3f albedo = material.base_color.head<3>();
  if (material.texture >= 0 && !mesh.uvs.empty()) {
    const Eigen::Vector3i& t = mesh.triangles[static_cast<std::size_t>(triangle)];
    // Relative to the first corner's whole texture repeat, in double: far-out UVs keep detail.
    const Eigen::Vector2d u0 = mesh.uvs[static_cast<std::size_t>(t[0])].cast<double>();
    const Eigen::Vector2d base(std::floor(u0.x()), std::floor(u0.y()));
    const Eigen::Vector2d uv =
        (1.0 - b1 - b2) * (u0 - base) +
        b1 * (mesh.uvs[static_cast<std::size_t>(t[1])].cast<double>() - base) +
        b2 * (mesh.uvs[static_cast<std::size_t>(t[2])].cast<double>() - base);
    albedo = albedo.cwiseProduct(SampleTexture(
        scene.textures[static_cast<std::size_t>(material.texture)], uv.cast<float>()));
  }
  return albedo.cwiseMax(0.f).cwiseMin(1.f);
}

LightSample SampleLight(const Light& light, const Eigen::Vector3d& p) {
  LightSample s;
  const Eigen::Vector3d color = light.color * light.intensity;
  if (light.type == Light::Type::kDirectional) {
    s.to_light = -light.direction_in_world.normalized();
    s.distance_m = std::numeric_limits<double>::infinity();
    s.irradiance = color;
    return s;
  }
  const Eigen::Vector3d to = light.position_in_world - p;
  s.distance_m = to.norm();
  if (!(s.distance_m > 1e-9)) return s;
  s.to_light = to / s.distance_m;
  double attenuation = 1.0 / (s.distance_m * s.distance_m);
  if (light.range_m > 0) {
    // KHR_lights_punctual's recommended window: smooth to zero at the range.
    const double r = s.distance_m / light.range_m;
    attenuation *= std::clamp(1.0 - r * r * r * r, 0.0, 1.0);
  }
  if (light.type == Light::Type::kSpot) {
    const double cos_outer = std::cos(light.outer_cone_rad);
    const double cos_inner = std::cos(light.inner_cone_rad);
    const double scale = 1.0 / std::max(1e-3, cos_inner - cos_outer);
    const double cd = light.direction_in_world.normalized().dot(-s.to_light);
    const double a = std::clamp((cd - cos_outer) * scale, 0.0, 1.0);
    attenuation *= a * a;
  }
  s.irradiance = color * attenuation;
  return s;
}

std::vector<Light> DefaultLights() {
  Light key;
  key.name = "default key";
  key.direction_in_world = Eigen::Vector3d(0.35, -1.0, 0.25).normalized();
  key.intensity = 300.0;
  Light fill;
  fill.name = "default fill";
  fill.direction_in_world = Eigen::Vector3d(-0.5, -0.6, -0.4).normalized();
  fill.intensity = 80.0;
  return {key, fill};
}

}  // namespace floorbench::sim
