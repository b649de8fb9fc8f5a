#include "sim/rgb_camera.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>

#include "core/types.h"
#include "sim/json_fields.h"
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
                "ambient_lux", "shadows", "supersample", "exposure", "noise_sigma"},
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
            {"exposure", c.exposure},
            {"noise_sigma", c.noise_sigma}});
  return j;
}

cv::Mat3f RenderRadiance(const RayCaster& caster, const RgbCamera& camera,
                         const Eigen::Isometry3d& world_from_rgb,
                         const std::vector<Light>& lights) {
  camera.Check();
  const std::vector<Light> used = lights.empty() ? DefaultLights() : lights;
  ShadeOptions options;
  options.ambient_lux = camera.ambient_lux;
  options.shadows = camera.shadows;
  const int n = camera.supersample;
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
  // One generator per row, seeded by the row: the same image whatever the thread count.
  ParallelFor(0, radiance.rows, [&](int v) {
    std::mt19937 rng(seed ^ (0x9e3779b9u * static_cast<std::uint32_t>(v + 1)));
    std::normal_distribution<float> noise(0.f, static_cast<float>(noise_sigma));
    for (int u = 0; u < radiance.cols; ++u) {
      const cv::Vec3f& p = radiance(v, u);
      cv::Vec3b& q = out(v, u);
      for (int c = 0; c < 3; ++c) {
        float x = std::clamp(p[c] * scale, 0.f, static_cast<float>(kSteps));
        if (!(x >= 0.f)) x = 0.f;  // NaN (0 * inf light) reads black
        float level = encode[static_cast<std::size_t>(x + 0.5f)];
        if (noise_sigma > 0) level += noise(rng);
        q[2 - c] = cv::saturate_cast<std::uint8_t>(level);
      }
    }
  });
  return out;
}

}  // namespace floorbench::sim
