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

// i in [-1, n]: the texel REPEAT puts there.
int Wrap(int i, int n) { return i < 0 ? n - 1 : (i >= n ? 0 : i); }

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
  // fu, fv in [0, 1) put fx, fy in [-1, size - 1]: REPEAT wraps by comparison, not division.
  const int x0 = Wrap(static_cast<int>(fx), bgr.cols);
  const int y0 = Wrap(static_cast<int>(fy), bgr.rows);
  const int x1 = x0 + 1 == bgr.cols ? 0 : x0 + 1, y1 = y0 + 1 == bgr.rows ? 0 : y0 + 1;
  auto texel = [&](int r, int c) {
    const cv::Vec3b& p = bgr(r, c);
    return Eigen::Vector3f(lut[p[2]], lut[p[1]], lut[p[0]]);
  };
  return (1 - ay) * ((1 - ax) * texel(y0, x0) + ax * texel(y0, x1)) +
         ay * ((1 - ax) * texel(y1, x0) + ax * texel(y1, x1));
}

MipTexture BuildMipTexture(const cv::Mat3b& bgr) {
  MipTexture mip;
  mip.levels.push_back(bgr);
  const auto& lut = SrgbTable();
  while (mip.levels.back().cols > 1 || mip.levels.back().rows > 1) {
    const cv::Mat3b& fine = mip.levels.back();
    const int cols = std::max(1, fine.cols / 2), rows = std::max(1, fine.rows / 2);
    // Odd sides: the last texel row or column folds into the one before.
    cv::Mat3b coarse(rows, cols);
    for (int y = 0; y < rows; ++y) {
      for (int x = 0; x < cols; ++x) {
        float sum[3] = {0, 0, 0};
        int n = 0;
        for (int fy = 2 * y; fy < std::min(fine.rows, y + 1 == rows ? fine.rows : 2 * y + 2);
             ++fy) {
          for (int fx = 2 * x; fx < std::min(fine.cols, x + 1 == cols ? fine.cols : 2 * x + 2);
               ++fx) {
            const cv::Vec3b& p = fine(fy, fx);
            for (int c = 0; c < 3; ++c) sum[c] += lut[p[c]];
            ++n;
          }
        }
        for (int c = 0; c < 3; ++c) {
          coarse(y, x)[c] = static_cast<std::uint8_t>(
              std::lround(255.f * LinearToSrgb(sum[c] / static_cast<float>(n))));
        }
      }
    }
    mip.levels.push_back(coarse);
  }
  return mip;
}

Eigen::Vector3f SampleTextureLod(const MipTexture& texture, const Eigen::Vector2f& uv, float lod) {
  const int last = static_cast<int>(texture.levels.size()) - 1;
  if (!(lod > 0.f) || last == 0) return SampleTexture(texture.levels[0], uv);
  if (lod >= static_cast<float>(last)) return SampleTexture(texture.levels[last], uv);
  const int level = static_cast<int>(lod);
  const float f = lod - static_cast<float>(level);
  const Eigen::Vector3f fine = SampleTexture(texture.levels[level], uv);
  if (f == 0.f) return fine;
  return (1.f - f) * fine + f * SampleTexture(texture.levels[level + 1], uv);
}

float TexelDensity(const Scene& scene, const Mesh& mesh, int triangle) {
  if (mesh.material < 0 || mesh.uvs.empty()) return 0.f;
  const int texture = scene.materials[static_cast<std::size_t>(mesh.material)].texture;
  if (texture < 0) return 0.f;
  // The square root of the triangle's area in texels over its area in square metres.
  const Eigen::Vector3i& t = mesh.triangles[static_cast<std::size_t>(triangle)];
  const Eigen::Vector3f e1 = mesh.vertices[t[1]] - mesh.vertices[t[0]];
  const Eigen::Vector3f e2 = mesh.vertices[t[2]] - mesh.vertices[t[0]];
  const Eigen::Vector2f d1 = mesh.uvs[t[1]] - mesh.uvs[t[0]];
  const Eigen::Vector2f d2 = mesh.uvs[t[2]] - mesh.uvs[t[0]];
  const float area = e1.cross(e2).norm();
  const cv::Mat3b& base_level = scene.textures[static_cast<std::size_t>(texture)];
  const float uv_area = std::abs(d1.x() * d2.y() - d1.y() * d2.x()) *
                        static_cast<float>(base_level.cols) * static_cast<float>(base_level.rows);
  return area > 0.f ? std::sqrt(uv_area / area) : 0.f;
}

Eigen::Vector3f SurfaceAlbedo(const Scene& scene, const Mesh& mesh, int triangle, float b1,
                              float b2, const std::vector<MipTexture>* mips, float footprint_m,
                              float* footprint_texels, float texel_density) {
  if (footprint_texels != nullptr) *footprint_texels = 0.f;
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
    const auto texture = static_cast<std::size_t>(material.texture);
    if (mips == nullptr || !(footprint_m > 0.f)) {
      albedo = albedo.cwiseProduct(SampleTexture(scene.textures[texture], uv.cast<float>()));
    } else {
      const float density =
          texel_density >= 0.f ? texel_density : TexelDensity(scene, mesh, triangle);
      const float texels = footprint_m * density;
      if (footprint_texels != nullptr) *footprint_texels = texels;
      const float lod = texels > 1.f ? std::log2(texels) : 0.f;
      albedo = albedo.cwiseProduct(SampleTextureLod((*mips)[texture], uv.cast<float>(), lod));
    }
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
