// The monocular detector of Zhou & Li: the ground's normalized homography between two images,
// given R1 (the camera's rotation from the level frame, made once by floorbench calibrate-r1).
#include "tools/floorbench/detectors/homography.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/mono_detector.h"
#include "core/r1_calibration.h"
#include "tools/floorbench/detectors/typed.h"

namespace floorbench::detectors {
namespace {

const LevelRotation& R1Of(const Calibration& c) {
  return std::any_cast<const LevelRotation&>(c.data);
}

Calibration FromR1(LevelRotation r1, const std::string& source) {
  Calibration c;
  c.source = source;
  c.report = Json::parse(R1Json(r1));
  c.report["source"] = source;
  c.data = std::move(r1);
  return c;
}

CalibrationInfo R1Calibration() {
  CalibrationInfo info;
  info.what = "R1 (the camera's rotation from the level frame)";
  info.hint = "--r1 R1.json (make one with floorbench calibrate-r1)";
  // Made from a checkerboard image, not from a depth frame: calibrate-r1 makes it.
  info.read = [](const std::string& path) { return FromR1(ReadR1(path), path); };
  info.write = [](const Calibration& c, const std::string& path) { WriteR1(R1Of(c), path); };
  return info;
}

Json MotionJson(const MonoGroundResult& r) {
  const GroundMotion& m = r.search.motion;
  Json j = {{"yaw_left_deg", r.planar.yaw_left_deg},
            {"forward_over_height", r.planar.forward_over_height},
            {"right_over_height", r.planar.right_over_height},
            {"theta_deg", m.theta_rad * kDegPerRad},
            {"x0_over_d", m.x0_over_d},
            {"z0_over_d", m.z0_over_d}};
  if (r.forward_m) j["forward_m"] = *r.forward_m;
  if (r.right_m) j["right_m"] = *r.right_m;
  return j;
}

class MonoDetector : public Detector {
 public:
  MonoDetector(MonoDetectorOptions options, Calibration r1)
      : options_(std::move(options)), r1_(std::move(r1)) {}

  Detection Run(const DepthImage&, const CameraIntrinsics&) const override {
    throw std::logic_error("the homography detector runs on image pairs (RunPair)");
  }
  Detection RunPair(const cv::Mat& first, const cv::Mat& second,
                    const CameraIntrinsics& k) const override {
    const auto start = std::chrono::steady_clock::now();
    MonoGroundResult r = DetectGroundMono(first, second, k, R1Of(r1_), options_);
    const double ms = MillisecondsSince(start);
    return Detection::Of(std::move(r), ms);
  }
  // result.json's fields beside the registry's own (method, options, milliseconds, labels).
  Json Model(const Detection& d) const override {
    const MonoGroundResult& r = Typed(d);
    Json j = MotionJson(r);
    j["status"] = std::string(MonoStatusName(r.mono_status));
    j["search"] = std::string(HomographyMethodName(options_.search.method));
    j["features"] = r.features;
    j["tracks"] = r.tracks.size();
    j["inliers"] = r.search.inliers;
    j["below_horizon"] = r.search.below_horizon;
    j["iterations"] = r.search.iterations;
    j["form_deviation"] = r.search.form_deviation;
    j["fit_rms_px"] = r.fit_rms;
    Json h = Json::array();
    for (int row = 0; row < 3; ++row) {
      h.push_back(
          {r.search.homography(row, 0), r.search.homography(row, 1), r.search.homography(row, 2)});
    }
    j["homography"] = h;
    // Without a model there is no motion: null, not a zero a reader would take for standing still.
    if (r.mono_status != MonoStatus::kOk) {
      const Json motion = MotionJson(r);
      for (const auto& item : motion.items()) j[item.key()] = nullptr;
      j["homography"] = nullptr;
    }
    j["r1"] = r1_.source;
    j["stage_ms"] = {{"features", r.features_ms},
                     {"tracking", r.tracking_ms},
                     {"search", r.search_ms},
                     {"mask", r.mask_ms},
                     {"total", r.total_ms}};
    return j;
  }
  std::string Summary(const Detection& d) const override {
    const MonoGroundResult& r = Typed(d);
    char buf[120];
    std::snprintf(buf, sizeof buf, "yaw %+.2f deg, forward %.3f h, %d/%zu ground",
                  r.planar.yaw_left_deg, r.planar.forward_over_height, r.search.inliers,
                  r.tracks.size());
    return buf;
  }

 private:
  static const MonoGroundResult& Typed(const Detection& d) {
    const MonoGroundResult* r = d.As<MonoGroundResult>();
    if (r == nullptr) throw std::logic_error("a detection of another detector");
    return *r;
  }
  MonoDetectorOptions options_;
  Calibration r1_;
};

DetectorInfo HomographyInfo() {
  DetectorInfo info{.name = "homography",
                    .title = "normalized ground homography (Zhou & Li)",
                    .order = 60,
                    .input = InputKind::kImagePair,
                    .fit_rms_unit = "px",
                    .calibration = R1Calibration()};
  info.default_options = [] {
    return std::make_unique<TypedOptions<MonoDetectorOptions>>(MonoDetectorOptions{});
  };
  info.build = [](const Options& options,
                  const Calibration* calibration) -> std::unique_ptr<Detector> {
    const MonoDetectorOptions& typed = OptionsAs<MonoDetectorOptions>(options);
    typed.Check();
    if (calibration == nullptr) throw std::logic_error("the homography detector needs R1");
    return std::make_unique<MonoDetector>(typed, *calibration);
  };
  return info;
}

const bool kHomographyRegistered = Register(HomographyInfo());

}  // namespace

Calibration HomographyCalibration(LevelRotation r1, const std::string& source) {
  r1.Check();
  return FromR1(std::move(r1), source);
}

}  // namespace floorbench::detectors
