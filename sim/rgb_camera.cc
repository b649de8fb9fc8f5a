#include "sim/rgb_camera.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "core/types.h"
#include "core/vectorise.h"
#include "sim/json_fields.h"
#include "sim/noise.h"
#include "sim/parallel.h"
#include "sim/shading.h"

namespace floorbench::sim {
namespace {

using Json = nlohmann::json;

Eigen::Vector3d Vector(const Json& j, const char* key, const Eigen::Vector3d& fallback,
                       const std::string& source) {
  if (!j.contains(key)) return fallback;
  const Json& v = j[key];
  if (!v.is_array() || v.size() != 3 || !std::all_of(v.begin(), v.end(), [](const Json& x) {
        return x.is_number() && std::isfinite(x.get<double>());
      })) {
    throw InputError(source + ": '" + key + "' must be 3 finite numbers");
  }
  return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

}  // namespace

CameraIntrinsics KinectV1RgbIntrinsics() {
  CameraIntrinsics k;
  k.fx = k.fy = 525.0;
  return k;
}

void RgbCamera::Check() const {
  intrinsics.Check();
  if (!offset_in_depth_m.allFinite() || offset_in_depth_m.norm() > 1.0) {
    throw OptionError("offset_m", "must be finite and within 1 m of the depth camera");
  }
  if (!rotation_deg.allFinite() || rotation_deg.cwiseAbs().maxCoeff() > 45.0) {
    throw OptionError("rotation_deg", "must be within 45 degrees");
  }
  if (!(ambient_lux >= 0) || !std::isfinite(ambient_lux)) {
    throw OptionError("ambient_lux", "must be >= 0");
  }
  if (supersample < 1 || supersample > 8) throw OptionError("supersample", "must be in 1..8");
  if (static_cast<long long>(intrinsics.width) * supersample > 16384 ||
      static_cast<long long>(intrinsics.height) * supersample > 16384 ||
      static_cast<long long>(intrinsics.width) * intrinsics.height * supersample * supersample >
          (1LL << 26)) {
    throw OptionError("supersample",
                      "supersample x image size too large (at most 16384 a side and 64 Mpx "
                      "rendered)");
  }
  if (!(exposure >= 0) || !std::isfinite(exposure)) {
    throw OptionError("exposure", "must be >= 0 (0 = automatic)");
  }
  if (!(noise_sigma >= 0) || noise_sigma > 64)
    throw OptionError("noise_sigma", "must be in [0, 64]");
}

Eigen::Isometry3d RgbCamera::DepthFromRgb() const {
  Eigen::Isometry3d depth_from_rgb = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d r = rotation_deg * kRadPerDeg;
  depth_from_rgb.linear() = (Eigen::AngleAxisd(r.z(), Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(r.y(), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(r.x(), Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  depth_from_rgb.translation() = offset_in_depth_m;
  return depth_from_rgb;
}

RgbCamera ReadRgbCamera(const Json& j, const std::string& source) {
  if (!j.is_object()) throw InputError(source + ": rgb_camera must be a JSON object");
  JsonOnlyKeys(j,
               {"fx", "fy", "cx", "cy", "width", "height", "offset_m", "rotation_deg",
                "ambient_lux", "shadows", "supersample", "adaptive", "exposure", "noise_sigma"},
               source);
  RgbCamera c;
  CameraIntrinsics& k = c.intrinsics;
  k.fx = JsonNumber(j, "fx", k.fx, source);
  k.fy = JsonNumber(j, "fy", k.fy, source);
  k.cx = JsonNumber(j, "cx", k.cx, source);
  k.cy = JsonNumber(j, "cy", k.cy, source);
  const double width = JsonNumber(j, "width", k.width, source);
  const double height = JsonNumber(j, "height", k.height, source);
  if (width != std::floor(width) || height != std::floor(height) || width < 1 || height < 1 ||
      width > 16384 || height > 16384) {
    throw InputError(source + ": width and height must be whole numbers in 1..16384");
  }
  k.width = static_cast<int>(width);
  k.height = static_cast<int>(height);
  // A principal point not given sits at the centre of the image size given.
  if (!j.contains("cx")) k.cx = (k.width - 1) / 2.0;
  if (!j.contains("cy")) k.cy = (k.height - 1) / 2.0;
  c.offset_in_depth_m = Vector(j, "offset_m", c.offset_in_depth_m, source);
  c.rotation_deg = Vector(j, "rotation_deg", c.rotation_deg, source);
  c.ambient_lux = JsonNumber(j, "ambient_lux", c.ambient_lux, source);
  if (j.contains("shadows")) {
    if (!j["shadows"].is_boolean()) throw InputError(source + ": 'shadows' must be true or false");
    c.shadows = j["shadows"].get<bool>();
  }
  if (j.contains("adaptive")) {
    if (!j["adaptive"].is_boolean()) {
      throw InputError(source + ": 'adaptive' must be true or false");
    }
    c.adaptive = j["adaptive"].get<bool>();
  }
  const double supersample = JsonNumber(j, "supersample", c.supersample, source);
  if (supersample != std::floor(supersample) || supersample < 1 || supersample > 8) {
    throw InputError(source + ": 'supersample' must be a whole number in 1..8");
  }
  c.supersample = static_cast<int>(supersample);
  c.exposure = JsonNumber(j, "exposure", c.exposure, source);
  c.noise_sigma = JsonNumber(j, "noise_sigma", c.noise_sigma, source);
  CheckAt(c, source);
  return c;
}

Json RgbCameraJson(const RgbCamera& c) {
  const Eigen::Vector3d& t = c.offset_in_depth_m;
  const Eigen::Vector3d& r = c.rotation_deg;
  Json j = IntrinsicsJson(c.intrinsics);
  j.update({{"offset_m", {t.x(), t.y(), t.z()}},
            {"rotation_deg", {r.x(), r.y(), r.z()}},
            {"ambient_lux", c.ambient_lux},
            {"shadows", c.shadows},
            {"supersample", c.supersample},
            {"adaptive", c.adaptive},
            {"exposure", c.exposure},
            {"noise_sigma", c.noise_sigma}});
  return j;
}

namespace {

// The sample fields neighbours are compared on, as plain pointers for the vectoriser.
struct Columns {
  explicit Columns(const ShadedSamples& s)
      : r{s.radiance[0], s.radiance[1], s.radiance[2]},
        n{s.normal[0], s.normal[1], s.normal[2]},
        surface(s.surface),
        lit(s.lit),
        plane(s.plane_m),
        depth(s.depth_m),
        texels(s.texels) {}
  const float* r[3];
  const float* n[3];
  const std::uint32_t* surface;
  const std::uint32_t* lit;
  const float *plane, *depth, *texels;
};

// Samples a and b of one surface patch: the same mesh, plane, lights and, where a pixel covers
// about a texel, colour. Where neighbours are not, an edge, a crease, a shadow boundary or a
// texture's edge crosses their pixels. Every test is evaluated and combined with &, so loops over
// a row of pixels are vector operations.
inline bool SamePatch(const Columns& s, std::size_t a, std::size_t b) {
  // std::max of values, not of references: a select the vectoriser takes.
  const auto max = [](float x, float y) { return x < y ? y : x; };
  const float tolerance = 1e-3f + 0.01f * max(s.depth[a], s.depth[b]);
  const float cosine = s.n[0][a] * s.n[0][b] + s.n[1][a] * s.n[1][b] + s.n[2][a] * s.n[2][b];
  const bool same_plane = !(std::abs(s.plane[a] - s.plane[b]) > tolerance) & (cosine > 0.9995f);
  // A texture's edge: a pixel covering half a texel to 16 (finer, bilinear is smooth at pixel
  // scale; much coarser, the isotropic mip level blurs as much as four rays would) next to one
  // of half or less its brightness in some channel, which one sample would alias. Grain (carpet,
  // wood) is gentler and stays one sample.
  const float texels = max(s.texels[a], s.texels[b]);
  const bool texture_scale = !(texels < 0.5f) & !(texels > 16.f);
  bool contrast = false;
  for (int c = 0; c < 3; ++c) {
    const float hi = max(s.r[c][a], s.r[c][b]);
    contrast |= std::abs(s.r[c][a] - s.r[c][b]) > 0.5f * hi;
  }
  const bool none = s.surface[a] == ShadedSamples::kNoSurface;
  return (s.surface[a] == s.surface[b]) & (s.lit[a] == s.lit[b]) &
         (none | (same_plane & !(texture_scale & contrast)));
}

enum : std::uint8_t { kRight = 1, kDown = 2, kDownRight = 4, kDownLeft = 8 };

// The split bits of pixels [begin, end) of a row: which of the right and three lower neighbours
// (row_b, the next row) are not of one patch with it (below_too: the lower three are tested).
FLOORBENCH_KERNEL void MarkSplits(const Columns s, std::size_t row, std::size_t row_b, int begin,
                                  int end, bool below_too, std::uint8_t* __restrict bits) {
  if (!below_too) {
    for (int u = begin; u < end; ++u) bits[u] = SamePatch(s, row + u, row + u + 1) ? 0 : kRight;
    return;
  }
  for (int u = begin; u < end; ++u) {
    const std::size_t a = row + u, b = row_b + u;
    bits[u] = (SamePatch(s, a, a + 1) ? 0 : kRight) | (SamePatch(s, a, b) ? 0 : kDown) |
              (SamePatch(s, a, b + 1) ? 0 : kDownRight) | (SamePatch(s, a, b - 1) ? 0 : kDownLeft);
  }
}

// Pixels whose 3 x 3 neighbourhood holds more than one patch. Each pixel tests its right and three
// lower neighbours (bits of `split`), then takes the bits that name it: rows run in parallel, each
// writing its own, in vector passes over the row.
std::vector<int> EdgePixels(const ShadedSamples& samples, int cols, int rows) {
  const Columns s(samples);
  std::vector<std::uint8_t> split(static_cast<std::size_t>(cols) * rows, 0);
  ParallelFor(0, rows, [&](int v) {
    const std::size_t row = static_cast<std::size_t>(v) * cols;
    std::uint8_t* bits = split.data() + row;
    const bool below = v + 1 < rows;
    // All four neighbours inside the row; the first and last pixels lack one.
    if (cols >= 3) MarkSplits(s, row, row + cols, 1, cols - 1, below, bits);
    const auto end_pixel = [&](int u) {
      const std::size_t a = row + u, b = a + cols;
      const bool right = u + 1 < cols, left = u > 0;
      bits[u] = (right && !SamePatch(s, a, a + 1) ? kRight : 0) |
                (below && !SamePatch(s, a, b) ? kDown : 0) |
                (below && right && !SamePatch(s, a, b + 1) ? kDownRight : 0) |
                (below && left && !SamePatch(s, a, b - 1) ? kDownLeft : 0);
    };
    end_pixel(0);
    if (cols > 1) end_pixel(cols - 1);
  });
  std::vector<std::vector<int>> in_row(rows);  // each row's edge pixels, gathered in row order
  ParallelFor(0, rows, [&](int v) {
    const int cols_here = cols;  // a local: byte stores could alias the captured width
    const std::size_t row = static_cast<std::size_t>(v) * cols_here;
    const std::uint8_t* bits = split.data() + row;
    std::vector<std::uint8_t> edge(bits, bits + cols_here);
    for (int u = 1; u < cols_here; ++u) edge[u] |= bits[u - 1] & kRight;
    if (v > 0) {
      const std::uint8_t* above = bits - cols_here;
      for (int u = 0; u < cols_here; ++u) edge[u] |= above[u] & kDown;
      for (int u = 1; u < cols_here; ++u) edge[u] |= above[u - 1] & kDownRight;
      for (int u = 0; u + 1 < cols_here; ++u) edge[u] |= above[u + 1] & kDownLeft;
    }
    std::vector<int>& pixels = in_row[v];
    pixels.resize(cols_here);
    int k = 0;
    for (int u = 0; u < cols_here; ++u) {
      pixels[k] = static_cast<int>(row) + u;
      k += edge[u] != 0;
    }
    pixels.resize(k);
  });
  std::vector<int> pixels;
  for (const std::vector<int>& row : in_row) pixels.insert(pixels.end(), row.begin(), row.end());
  return pixels;
}

// One filtered sample per pixel, then n x n box-filtered samples on edge pixels only.
cv::Mat3f RenderAdaptive(const RayCaster& caster, const CameraIntrinsics& k,
                         const Eigen::Isometry3d& world_from_rgb, const std::vector<Light>& lights,
                         const ShadeOptions& options, int n) {
  const ShadedSamples centre = caster.ShadeSamples(k, world_from_rgb, lights, 1.f, options);
  cv::Mat3f out(k.height, k.width);
  ParallelFor(0, k.height, [&](int v) {
    const std::size_t row = static_cast<std::size_t>(v) * k.width;
    for (int u = 0; u < k.width; ++u) {
      out(v, u) = cv::Vec3f(centre.radiance[0][row + u], centre.radiance[1][row + u],
                            centre.radiance[2][row + u]);
    }
  });
  if (n == 1) return out;
  const std::vector<int> edges = EdgePixels(centre, k.width, k.height);
  const int per_pixel = n * n;
  std::vector<Eigen::Vector2f> points(edges.size() * per_pixel);
  constexpr int kChunk = 1024;  // edge pixels per task
  const int chunks = static_cast<int>((edges.size() + kChunk - 1) / kChunk);
  const auto chunk_end = [&](int c) {
    return std::min<std::size_t>(edges.size(), (c + 1) * kChunk);
  };
  ParallelFor(0, chunks, [&](int c) {
    for (std::size_t e = static_cast<std::size_t>(c) * kChunk; e < chunk_end(c); ++e) {
      const float u = static_cast<float>(edges[e] % k.width);
      const float v = static_cast<float>(edges[e] / k.width);
      Eigen::Vector2f* p = &points[e * per_pixel];
      for (int y = 0; y < n; ++y) {
        for (int x = 0; x < n; ++x) {
          *p++ = {u - 0.5f + (x + 0.5f) / n, v - 0.5f + (y + 0.5f) / n};
        }
      }
    }
  });
  const std::vector<cv::Vec3f> fine =
      caster.ShadePoints(k, world_from_rgb, lights, points, 1.f / n, options);
  ParallelFor(0, chunks, [&](int c) {
    for (std::size_t e = static_cast<std::size_t>(c) * kChunk; e < chunk_end(c); ++e) {
      cv::Vec3f sum(0, 0, 0);
      for (std::size_t j = e * per_pixel; j < (e + 1) * per_pixel; ++j) sum += fine[j];
      out(edges[e] / k.width, edges[e] % k.width) = sum / static_cast<float>(per_pixel);
    }
  });
  return out;
}

}  // namespace

cv::Mat3f RenderRadiance(const RayCaster& caster, const RgbCamera& camera,
                         const Eigen::Isometry3d& world_from_rgb,
                         const std::vector<Light>& lights) {
  camera.Check();
  const std::vector<Light> used = lights.empty() ? DefaultLights() : lights;
  ShadeOptions options;
  options.ambient_lux = camera.ambient_lux;
  options.shadows = camera.shadows;
  const int n = camera.supersample;
  if (camera.adaptive) {
    return RenderAdaptive(caster, camera.intrinsics, world_from_rgb, used, options, n);
  }
  const cv::Mat3f fine =
      caster.Shade(ScaledIntrinsics(camera.intrinsics, n), world_from_rgb, used, options);
  if (n == 1) return fine;
  cv::Mat3f out;
  cv::resize(fine, out, cv::Size(camera.intrinsics.width, camera.intrinsics.height), 0, 0,
             cv::INTER_AREA);
  return out;
}

double AutoExposure(const cv::Mat3f& radiance) {
  std::vector<float> luminance;
  luminance.reserve(radiance.total());
  for (auto it = radiance.begin(); it != radiance.end(); ++it) {
    const cv::Vec3f& p = *it;
    const float y = 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2];  // Rec. 709
    if (y > 0 && std::isfinite(y)) luminance.push_back(y);
  }
  if (luminance.empty()) return 0.0;
  const auto k = static_cast<std::ptrdiff_t>(0.98 * static_cast<double>(luminance.size() - 1));
  std::nth_element(luminance.begin(), luminance.begin() + k, luminance.end());
  const double bright = luminance[static_cast<std::size_t>(k)];
  return bright > 0 && std::isfinite(bright) ? 0.9 / bright : 0.0;
}

double FrameExposure(const RgbCamera& camera, const cv::Mat3f& radiance, double* fixed) {
  double alone = 0;
  double& exposure = fixed != nullptr ? *fixed : alone;
  if (exposure == 0) exposure = camera.exposure > 0 ? camera.exposure : AutoExposure(radiance);
  return exposure > 0 ? exposure : 1.0;  // nothing lit yet: no exposure can be read off
}

namespace {

// Linear radiance times `scale`, clamped to [0, steps], to its table entry.
FLOORBENCH_KERNEL void EncodeRow(const float* __restrict in, int n, float scale,
                                 const float* __restrict table, int steps,
                                 float* __restrict level) {
  const auto last = static_cast<float>(steps);
  for (int i = 0; i < n; ++i) {
    float x = in[i] * scale;
    x = x > 0.f ? x : 0.f;  // NaN (0 * inf light) reads black
    x = x < last ? x : last;
    level[i] = table[static_cast<std::int32_t>(x + 0.5f)];
  }
}

// R, G, B levels in, B, G, R bytes out, rounded to nearest even as cv::saturate_cast rounds, and
// clamped as floats, so that the loop vectorises (and levels past int's range saturate too).
FLOORBENCH_KERNEL void ToBgrBytes(const float* __restrict level, int n,
                                  std::uint8_t* __restrict bgr) {
  for (int i = 0; i < n; i += 3) {
    for (int c = 0; c < 3; ++c) {
      float x = std::nearbyint(level[i + 2 - c]);
      x = x < 0.f ? 0.f : (x > 255.f ? 255.f : x);
      bgr[i + c] = static_cast<std::uint8_t>(static_cast<int>(x));
    }
  }
}

}  // namespace

cv::Mat3b ExposeRgb(const cv::Mat3f& radiance, double exposure, double noise_sigma,
                    std::uint32_t seed) {
  if (!(exposure > 0) || !std::isfinite(exposure) || !(noise_sigma >= 0)) {
    throw std::invalid_argument("ExposeRgb: exposure must be positive and noise_sigma >= 0");
  }
  // sRGB encoding by table: 16384 linear steps keep the error under half an 8-bit level.
  constexpr int kSteps = 16384;
  static const std::vector<float> encode = [] {
    std::vector<float> t(kSteps + 1);
    for (int i = 0; i <= kSteps; ++i) t[i] = 255.f * LinearToSrgb(static_cast<float>(i) / kSteps);
    return t;
  }();
  cv::Mat3b out(radiance.rows, radiance.cols);
  const auto scale = static_cast<float>(exposure * kSteps);
  const auto sigma = static_cast<float>(noise_sigma);
  // One generator per row, seeded by the row: the same image whatever the thread count.
  ParallelFor(0, radiance.rows, [&](int v) {
    RowNoise noise(seed, v);
    const int n = 3 * radiance.cols;
    const float* __restrict in = radiance.ptr<float>(v);
    std::uint8_t* __restrict row = out.ptr<std::uint8_t>(v);
    std::vector<float> level(n), deviate(sigma > 0 ? n : 0);
    EncodeRow(in, n, scale, encode.data(), kSteps, level.data());
    if (sigma > 0) {
      noise.Gaussians(n, deviate.data());
      for (int i = 0; i < n; ++i) level[i] += sigma * deviate[i];
    }
    ToBgrBytes(level.data(), n, row);
  });
  return out;
}

}  // namespace floorbench::sim
