#include "sim/sensor_model.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <mutex>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <tuple>

#include "core/depth_io.h"
#include "core/image_io.h"
#include "core/kinect_raw.h"
#include "core/vectorise.h"
#include "sim/noise.h"
#include "sim/parallel.h"

namespace floorbench::sim {
namespace {

// Kinect disparity units are 1/8 px of the Kinect's native 640-px-wide depth image.
constexpr double kNativeWidthPx = 640.0;
constexpr double kUnitsPerNativePx = 8.0;
// Pattern PNGs: D = (value - kPngOffset) / kPngCountsPerUnit Kinect units.
constexpr double kPngOffset = 32768.0;
constexpr double kPngCountsPerUnit = 100.0;

// The built-in pattern's smooth part: a least-squares fit (ours) to the dc_beta map of the
// DCCT toolbox's sample calibration, in x, y in [-1, 1] over the frame (docs/sensor.md).
struct Lobe {
  double amplitude, x0, sx, sy;
};
constexpr Lobe kCentre{4.84, 0.0, 0.319, 0.371};
constexpr Lobe kSides{-3.62, 0.503, 0.231, 0.369};  // at x0 and -x0
constexpr double kCornerAmplitude = -8.99, kCornerPower = 5.30, kOffset = 0.174;
// Its mid-scale part: value noise on a 10 x 4 lattice (the sample's structure is about 32 px
// wide and 64 px tall at half correlation), sized so the whole pattern has the sample's rms.
constexpr int kLatticeX = 10, kLatticeY = 4;
constexpr std::uint64_t kLatticeSeed = 0x4865727265726121ull;
constexpr double kSampleRmsUnits = 1.7686;  // dc_beta over the 640 x 472 pixels it covers

// A lattice node's value in [-1, 1), the same on every platform.
double LatticeValue(int i, int j) {
  const std::uint64_t key = kLatticeSeed ^ (static_cast<std::uint64_t>(i) * 0x100000001B3ull) ^
                            (static_cast<std::uint64_t>(j) << 32);
  return static_cast<double>(SplitMix64(key) >> 11) * 0x1.0p-53 * 2.0 - 1.0;
}

double Gauss(double t) { return std::exp(-0.5 * t * t); }

double Smoothstep(double t) { return t * t * (3 - 2 * t); }

}  // namespace

DepthSensorModel DepthSensorModel::Kinect() { return DepthSensorModel{}; }

DepthSensorModel DepthSensorModel::KinectNear() {
  DepthSensorModel model;
  model.name = "kinect_near";
  model.min_range_m = 0.4;
  model.max_range_m = 3.0;
  return model;
}

DepthSensorModel DepthSensorModel::KinectDistorted() {
  DepthSensorModel model;
  model.name = "kinect_distorted";
  model.distortion = "herrera";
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
  if (distortion.empty()) fail("distortion", "must be none, herrera or a pattern image");
  if (!(std::abs(distortion_scale) <= 10)) fail("distortion_scale", "must be in [-10, 10]");
  if (!(std::abs(distortion_alpha0) <= 20)) fail("distortion_alpha0", "must be in [-20, 20]");
  if (!(distortion_alpha1 >= 0 && distortion_alpha1 <= 1)) {
    fail("distortion_alpha1", "must be in [0, 1]");
  }
}

CastOptions DepthSensorModel::Cast() const {
  CastOptions options;
  options.projector_offset_m = projector_shadows ? baseline_m : 0.0;
  return options;
}

const std::vector<std::string>& SensorPresetNames() {
  static const std::vector<std::string> names = {"kinect", "kinect_near", "kinect_distorted",
                                                 "none"};
  return names;
}

bool IsSensorPreset(const std::string& name) {
  const std::vector<std::string>& names = SensorPresetNames();
  return std::find(names.begin(), names.end(), name) != names.end();
}

DepthSensorModel ReadSensorModel(const std::string& name_or_path) {
  if (name_or_path == "kinect") return DepthSensorModel::Kinect();
  if (name_or_path == "kinect_near") return DepthSensorModel::KinectNear();
  if (name_or_path == "kinect_distorted") return DepthSensorModel::KinectDistorted();
  if (name_or_path == "none") return DepthSensorModel::None();
  const std::string& path = name_or_path;
  if (!PathExists(path)) {
    throw InputError(path +
                     ": no such sensor model file (built in: kinect, kinect_near, "
                     "kinect_distorted, none)");
  }
  cv::FileStorage fs = OpenStorageFile(path, "a sensor model (JSON/YAML)");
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
  if (const cv::FileNode node = fs["distortion"]; !node.empty()) {
    if (!node.isString() || static_cast<std::string>(node).empty()) {
      throw InputError(path + ": 'distortion' must be none, herrera or a pattern image's path");
    }
    model.distortion = static_cast<std::string>(node);
  }
  number("distortion_scale", &model.distortion_scale);
  number("distortion_alpha0", &model.distortion_alpha0);
  number("distortion_alpha1", &model.distortion_alpha1);
  CheckAt(model, path);
  if (model.Distorted() && model.distortion != "herrera") {
    // A pattern image sits beside the sensor file; read now, so a bad one fails before rendering.
    const std::filesystem::path image(model.distortion);
    model.distortion = image.is_absolute()
                           ? image.string()
                           : (std::filesystem::path(path).parent_path() / image).string();
    model.distortion_image =
        std::make_shared<const cv::Mat1f>(ReadDistortionPattern(model.distortion));
  }
  return model;
}

cv::Mat1f HerreraPattern(int width, int height) {
  if (width < 1 || height < 1) throw std::invalid_argument("HerreraPattern: empty frame");
  cv::Mat1f smooth(height, width), noise(height, width);
  std::vector<double> lattice((kLatticeX + 1) * (kLatticeY + 1));
  for (int j = 0; j <= kLatticeY; ++j) {
    for (int i = 0; i <= kLatticeX; ++i) lattice[j * (kLatticeX + 1) + i] = LatticeValue(i, j);
  }
  double ss = 0, sn = 0, nn = 0;
  for (int v = 0; v < height; ++v) {
    const double y = (v + 0.5) / height * 2 - 1;
    const double gy = (v + 0.5) / height * kLatticeY;
    const int j = std::min(static_cast<int>(gy), kLatticeY - 1);
    const double wy = Smoothstep(gy - j);
    for (int u = 0; u < width; ++u) {
      const double x = (u + 0.5) / width * 2 - 1;
      const double centre = kCentre.amplitude * Gauss(x / kCentre.sx) * Gauss(y / kCentre.sy);
      const double sides =
          kSides.amplitude * Gauss(y / kSides.sy) *
          (Gauss((x - kSides.x0) / kSides.sx) + Gauss((x + kSides.x0) / kSides.sx));
      const double corners = kCornerAmplitude * std::pow(std::abs(x * y), kCornerPower);
      const double s = centre + sides + corners + kOffset;
      const double gx = (u + 0.5) / width * kLatticeX;
      const int i = std::min(static_cast<int>(gx), kLatticeX - 1);
      const double wx = Smoothstep(gx - i);
      const double* row0 = &lattice[j * (kLatticeX + 1)];
      const double* row1 = row0 + (kLatticeX + 1);
      const double top = row0[i] + (row0[i + 1] - row0[i]) * wx;
      const double bottom = row1[i] + (row1[i + 1] - row1[i]) * wx;
      const double n = top + (bottom - top) * wy;
      smooth(v, u) = static_cast<float>(s);
      noise(v, u) = static_cast<float>(n);
      ss += s * s;
      sn += s * n;
      nn += n * n;
    }
  }
  // The noise's weight a makes mean((s + a n)^2) the sample's rms squared.
  const double count = static_cast<double>(width) * height;
  ss /= count, sn /= count, nn /= count;
  const double target = kSampleRmsUnits * kSampleRmsUnits;
  const double a = (-sn + std::sqrt(std::max(0.0, sn * sn - nn * (ss - target)))) / nn;
  cv::Mat1f pattern;
  cv::scaleAdd(noise, a, smooth, pattern);
  return pattern;
}

cv::Mat1f ReadDistortionPattern(const std::string& path) {
  namespace fs = std::filesystem;
  const std::string extension = fs::path(path).extension().string();
  if (extension != ".png" && extension != ".exr") {
    throw InputError(path + ": a distortion pattern is a 16-bit .png or a float .exr image");
  }
  if (!IsRegularFile(path)) throw InputError(path + ": no such distortion pattern image");
  const cv::Mat raw = ReadImage(path);
  cv::Mat1f pattern;
  if (extension == ".png") {
    if (raw.type() != CV_16UC1) {
      throw InputError(path +
                       ": a distortion pattern PNG must be 16-bit, one channel (D = (value - " +
                       "32768) / 100 Kinect units)");
    }
    raw.convertTo(pattern, CV_32F, 1.0 / kPngCountsPerUnit, -kPngOffset / kPngCountsPerUnit);
  } else {
    if (raw.type() != CV_32FC1) {
      throw InputError(path +
                       ": a distortion pattern EXR must be one float channel (D in Kinect units)");
    }
    pattern = raw;
    if (cv::checkRange(pattern, true) == false) {
      throw InputError(path + ": the distortion pattern has a value that is not a finite number");
    }
  }
  if (pattern.cols < 4 || pattern.rows < 3) {
    throw InputError(path + ": a distortion pattern must be at least 4x3 pixels");
  }
  return pattern;
}

void WriteDistortionPattern(const cv::Mat1f& pattern, const std::string& path) {
  const std::string extension = std::filesystem::path(path).extension().string();
  if (extension == ".exr") {
    WriteImageAtomic(pattern, path);
    return;
  }
  if (extension != ".png") throw InputError(path + ": a distortion pattern is a .png or an .exr");
  double lo = 0, hi = 0;
  cv::minMaxLoc(pattern, &lo, &hi);
  if (lo * kPngCountsPerUnit + kPngOffset < 0 || hi * kPngCountsPerUnit + kPngOffset > 65535) {
    throw InputError(path + ": the pattern exceeds a PNG's +-327 Kinect units");
  }
  cv::Mat1w counts;
  pattern.convertTo(counts, CV_16U, kPngCountsPerUnit, kPngOffset);
  WriteImageAtomic(counts, path);
}

namespace {

// A pattern image at a frame size: as is, or resized when it has the frame's aspect ratio.
cv::Mat1f FitImage(const cv::Mat1f& image, const std::string& path, int width, int height) {
  if (image.cols == width && image.rows == height) return image;
  const double mismatch =
      std::abs(static_cast<double>(image.cols) * height - static_cast<double>(image.rows) * width) /
      (static_cast<double>(image.rows) * width);
  if (mismatch > 0.01) {
    throw InputError(path + ": the distortion pattern is " + std::to_string(image.cols) + "x" +
                     std::to_string(image.rows) + ", the depth frames are " +
                     std::to_string(width) + "x" + std::to_string(height) +
                     " (a pattern is resized to the frames, so it needs their aspect ratio)");
  }
  cv::Mat1f fitted;
  const bool shrinking = image.cols > width;
  cv::resize(image, fitted, cv::Size(width, height), 0, 0,
             shrinking ? cv::INTER_AREA : cv::INTER_LINEAR);
  return fitted;
}

// The cached pattern itself, shared: read it, never write it.
cv::Mat1f CachedPattern(const DepthSensorModel& model, int width, int height) {
  if (!model.Distorted()) return {};
  // Frames of one size share a pattern; the image is kept so its address stays its own.
  struct Entry {
    std::shared_ptr<const cv::Mat1f> image;
    cv::Mat1f pattern;
  };
  using Key = std::tuple<std::string, const cv::Mat1f*, int, int>;
  static std::mutex mutex;
  static std::map<Key, Entry> cache;
  const Key key{model.distortion, model.distortion_image.get(), width, height};
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (const auto it = cache.find(key); it != cache.end()) return it->second.pattern;
  }
  Entry entry{model.distortion_image, {}};
  if (model.distortion == "herrera") {
    entry.pattern = HerreraPattern(width, height);
  } else {
    const cv::Mat1f image =
        model.distortion_image ? *model.distortion_image : ReadDistortionPattern(model.distortion);
    entry.pattern = FitImage(image, model.distortion, width, height);
  }
  const std::lock_guard<std::mutex> lock(mutex);
  if (cache.size() >= 16) cache.clear();
  cache.emplace(key, entry);
  return entry.pattern;
}

}  // namespace

cv::Mat1f DistortionPattern(const DepthSensorModel& model, int width, int height) {
  return CachedPattern(model, width, height).clone();
}

void CheckDistortionFits(const DepthSensorModel& model, const CameraIntrinsics& intrinsics) {
  if (model.Distorted()) CachedPattern(model, intrinsics.width, intrinsics.height);
}

double KinectDisparityUnits(double z_m) { return (1.0 / z_m - kKinectRawOffset) / kKinectRawSlope; }

double DistortionShiftUnits(double pattern_units, double z_m, double alpha0, double alpha1) {
  if (!(z_m > 0)) return kNaN;
  if (pattern_units == 0) return 0.0;
  // y = c exp(alpha1 y): Newton from y = c climbs monotonically to the smaller root.
  const double c = pattern_units * std::exp(alpha0 - alpha1 * KinectDisparityUnits(z_m));
  if (!std::isfinite(c)) return kNaN;
  if (alpha1 * c > 1.0 / std::numbers::e) return kNaN;  // d_k - d has no solution: folded over
  double y = c;
  for (int i = 0; i < 32; ++i) {
    const double e = c * std::exp(alpha1 * y);
    const double step = (y - e) / (1 - alpha1 * e);
    y -= step;
    if (std::abs(step) < 1e-9) return y;
  }
  return std::isfinite(y) ? y : kNaN;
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
  const double fb = k.fx * model.baseline_m;
  const double min_cos = std::cos(model.max_incidence_deg * std::numbers::pi / 180) - 1e-12;
  // Distortion off costs one predictable branch per pixel; on, the pattern is cached per size.
  const cv::Mat1f pattern = CachedPattern(model, cols, rows);
  const bool distorted = !pattern.empty();
  const double px_per_unit = cols / (kNativeWidthPx * kUnitsPerNativePx);
  // A stream per row, each pixel drawing the same four numbers whatever it uses: the image
  // depends on the seed alone, rows render in parallel.
  ParallelFor(0, rows, [&](int v) {
    RowNoise rng(seed, v);
    for (int u = 0; u < cols; ++u) {
      const double jitter_u = rng.Gaussian(), jitter_v = rng.Gaussian(), noise = rng.Gaussian();
      const double drop = rng.Uniform();
      int su = u, sv = v;
      if (model.lateral_jitter_px > 0) {
        su = std::clamp(static_cast<int>(RoundHalfAway(u + model.lateral_jitter_px * jitter_u)), 0,
                        cols - 1);
        sv = std::clamp(static_cast<int>(RoundHalfAway(v + model.lateral_jitter_px * jitter_v)), 0,
                        rows - 1);
      }
      const double z = exact.depth(sv, su);
      if (!(z > 0) || z < model.min_range_m || z > model.max_range_m) continue;
      if (exact.cos_incidence(sv, su) < min_cos || drop < model.speckle_dropout) continue;
      double d = fb / z;
      if (distorted) {
        // The raw value reads y units low; raw grows with depth, so the pixel disparity reads high.
        const double y = DistortionShiftUnits(model.distortion_scale * pattern(v, u), z,
                                              model.distortion_alpha0, model.distortion_alpha1);
        if (!std::isfinite(y)) continue;
        d += y * px_per_unit;
      }
      d += model.sigma_disparity_px * noise;
      if (model.disparity_subpixel > 0) {
        d = RoundHalfAway(d * model.disparity_subpixel) / model.disparity_subpixel;
      }
      if (d > 0) out(v, u) = static_cast<float>(fb / d);
    }
  });
  if (model.validity_window_px > 0) ApplyValidityWindow(model, &out);
  return out;
}

}  // namespace floorbench::sim
