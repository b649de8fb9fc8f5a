#include "sim/sensor_model.h"

#include <cmath>
#include <filesystem>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace floorbench::sim {

DepthSensorModel DepthSensorModel::Kinect() { return DepthSensorModel{}; }

DepthSensorModel DepthSensorModel::KinectNear() {
  DepthSensorModel model;
  model.name = "kinect_near";
  model.min_range_m = 0.4;
  model.max_range_m = 3.0;
  return model;
}

DepthSensorModel DepthSensorModel::None() {
  DepthSensorModel model;
  model.name = "none";
  model.min_range_m = 0.0;
  model.max_range_m = 1e9;
  model.sigma_disparity_px = 0.0;
  model.disparity_subpixel = 0.0;
  model.max_incidence_deg = 90.0;
  model.projector_shadows = false;
  model.validity_window_px = 0;
  return model;
}

void DepthSensorModel::Check() const {
  auto fail = [](const char* key, const char* problem) { throw OptionError(key, problem); };
  if (!(baseline_m > 0) || !std::isfinite(baseline_m)) fail("baseline_m", "must be positive");
  if (!(min_range_m >= 0)) fail("min_range_m", "must be >= 0");
  if (!(max_range_m > min_range_m)) fail("max_range_m", "must be above min_range_m");
  if (!(sigma_disparity_px >= 0) || !std::isfinite(sigma_disparity_px)) {
    fail("sigma_disparity_px", "must be >= 0");
  }
  if (!(disparity_subpixel >= 0) || !std::isfinite(disparity_subpixel)) {
    fail("disparity_subpixel", "must be >= 0");
  }
  if (!(lateral_jitter_px >= 0) || lateral_jitter_px > 10) {
    fail("lateral_jitter_px", "must be in [0, 10]");
  }
  if (!(speckle_dropout >= 0 && speckle_dropout <= 1)) fail("speckle_dropout", "must be in [0, 1]");
  if (!(max_incidence_deg > 0 && max_incidence_deg <= 90)) {
    fail("max_incidence_deg", "must be in (0, 90]");
  }
  if (validity_window_px < 0 || validity_window_px > 31 ||
      (validity_window_px > 0 && validity_window_px % 2 == 0)) {
    fail("validity_window_px", "must be 0 or odd, up to 31");
  }
  if (!(validity_fraction >= 0 && validity_fraction < 1)) {
    fail("validity_fraction", "must be in [0, 1)");
  }
}

CastOptions DepthSensorModel::Cast() const {
  CastOptions options;
  options.projector_offset_m = projector_shadows ? baseline_m : 0.0;
  return options;
}

DepthSensorModel ReadSensorModel(const std::string& name_or_path) {
  if (name_or_path == "kinect") return DepthSensorModel::Kinect();
  if (name_or_path == "kinect_near") return DepthSensorModel::KinectNear();
  if (name_or_path == "none") return DepthSensorModel::None();
  const std::string& path = name_or_path;
  if (!std::filesystem::exists(path)) {
    throw InputError(path + ": no such sensor model file (built in: kinect, kinect_near, none)");
  }
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) throw InputError(path + ": cannot be parsed");
  } catch (const cv::Exception&) {
    throw InputError(path + ": cannot be parsed as a sensor model (JSON/YAML)");
  }
  DepthSensorModel model;
  model.name = path;
  auto number = [&](const char* key, double* out) {
    const cv::FileNode node = fs[key];
    if (node.empty()) return;
    if (!(node.isReal() || node.isInt())) throw InputError(path + ": '" + key + "' not a number");
    *out = static_cast<double>(node);
  };
  number("baseline_m", &model.baseline_m);
  number("min_range_m", &model.min_range_m);
  number("max_range_m", &model.max_range_m);
  number("sigma_disparity_px", &model.sigma_disparity_px);
  number("disparity_subpixel", &model.disparity_subpixel);
  number("lateral_jitter_px", &model.lateral_jitter_px);
  number("speckle_dropout", &model.speckle_dropout);
  number("max_incidence_deg", &model.max_incidence_deg);
  double window = model.validity_window_px;
  number("validity_window_px", &window);
  if (window != std::floor(window) || !(std::abs(window) < 1000)) {
    throw InputError(path + ": 'validity_window_px' must be a whole number");
  }
  model.validity_window_px = static_cast<int>(window);
  number("validity_fraction", &model.validity_fraction);
  if (!fs["projector_shadows"].empty()) {
    model.projector_shadows = static_cast<int>(fs["projector_shadows"]) != 0;
  }
  CheckAt(model, path);
  return model;
}

namespace {

// Windows at the border count only the pixels inside the image.
void ApplyValidityWindow(const DepthSensorModel& model, DepthImage* depth) {
  const cv::Size window(model.validity_window_px, model.validity_window_px);
  const cv::Mat has_reading = *depth > 0.f;
  cv::Mat1f valid, inside;
  has_reading.convertTo(valid, CV_32F, 1.0 / 255);
  cv::boxFilter(valid, valid, CV_32F, window, cv::Point(-1, -1), false, cv::BORDER_CONSTANT);
  cv::boxFilter(cv::Mat1f(depth->size(), 1.f), inside, CV_32F, window, cv::Point(-1, -1), false,
                cv::BORDER_CONSTANT);
  const float fraction = static_cast<float>(model.validity_fraction);
  for (int v = 0; v < depth->rows; ++v) {
    for (int u = 0; u < depth->cols; ++u) {
      if (valid(v, u) <= fraction * inside(v, u) + 1e-4f) (*depth)(v, u) = 0.f;
    }
  }
}

}  // namespace

DepthImage ApplySensorModel(const CastResult& exact, const DepthSensorModel& model,
                            const CameraIntrinsics& k, std::uint32_t seed) {
  model.Check();
  const int rows = exact.depth.rows, cols = exact.depth.cols;
  DepthImage out(rows, cols, 0.f);
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double fb = k.fx * model.baseline_m;
  const double min_cos = std::cos(model.max_incidence_deg * std::numbers::pi / 180) - 1e-12;
  for (int v = 0; v < rows; ++v) {
    for (int u = 0; u < cols; ++u) {
      // Draws happen for every pixel in a fixed order, so outputs depend only on the seed.
      const double jitter_u = gauss(rng), jitter_v = gauss(rng), noise = gauss(rng);
      const double drop = uniform(rng);
      int su = u, sv = v;
      if (model.lateral_jitter_px > 0) {
        su = std::clamp(static_cast<int>(std::lround(u + model.lateral_jitter_px * jitter_u)), 0,
                        cols - 1);
        sv = std::clamp(static_cast<int>(std::lround(v + model.lateral_jitter_px * jitter_v)), 0,
                        rows - 1);
      }
      const double z = exact.depth(sv, su);
      if (!(z > 0) || z < model.min_range_m || z > model.max_range_m) continue;
      if (exact.cos_incidence(sv, su) < min_cos || drop < model.speckle_dropout) continue;
      double d = fb / z + model.sigma_disparity_px * noise;
      if (model.disparity_subpixel > 0) {
        d = std::round(d * model.disparity_subpixel) / model.disparity_subpixel;
      }
      if (d > 0) out(v, u) = static_cast<float>(fb / d);
    }
  }
  if (model.validity_window_px > 0) ApplyValidityWindow(model, &out);
  return out;
}

}  // namespace floorbench::sim
