#include "tools/floorbench/methods.h"

#include <chrono>

#include "core/curve_detectors.h"
#include "core/plane_detector.h"
#include "core/roll_compensated.h"
#include "core/vdisparity.h"

namespace floorbench::cli {
namespace {

using Json = nlohmann::json;

void Apply(const MethodParameters& p, ThresholdOptions* threshold) {
  if (p.threshold_mode) threshold->mode = ParseThresholdMode(*p.threshold_mode);
  if (p.threshold) threshold->constant = *p.threshold;
  threshold->Check();
}

Json ThresholdJson(const ThresholdOptions& t, const std::string& unit) {
  Json j{{"mode", ThresholdModeName(t.mode)}};
  if (t.mode == ThresholdMode::kConstant) {
    j["value"] = t.constant;
    j["unit"] = unit;
  } else {
    j["floor_m"] = t.floor_m;
    j["quantization_steps"] = t.steps;
    j["baseline_m"] = t.sensor.baseline_m;
  }
  return j;
}

Json CurveJson(const DoubleExponential& c) {
  return {
      {"formula", "a*exp(b*row) + c*exp(d*row)"}, {"a", c.a}, {"b", c.b}, {"c", c.c}, {"d", c.d}};
}

Json CurveReport(const CurveDetectionResult& r, const ThresholdOptions& t) {
  Json j{{"parameters", {{"threshold", ThresholdJson(t, "m of depth")}}},
         {"model", CurveJson(r.curve)},
         {"fit_rms_m", r.fit_rms},
         {"inlier_rms_m", r.inlier_rms_m},
         {"inlier_fraction", r.inlier_fraction},
         {"fitted_rows", {r.first_row, r.last_row}}};
  return j;
}

template <typename F>
double TimeMs(F&& f) {
  const auto start = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

const std::vector<std::string>& MethodNames() {
  static const std::vector<std::string> names = {"a1", "a2", "a3", "vdisp", "plane"};
  return names;
}

Method ParseMethod(const std::string& name) {
  if (name == "a1") return Method::kA1;
  if (name == "a2") return Method::kA2;
  if (name == "a3") return Method::kA3;
  if (name == "vdisp") return Method::kVDisparity;
  if (name == "plane") return Method::kPlane;
  throw InputError("unknown method '" + name + "' (use a1, a2, a3, vdisp or plane)");
}

std::string MethodName(Method method) { return MethodNames()[static_cast<int>(method)]; }

Json LabelCounts(const LabelImage& labels) {
  return {{"invalid", cv::countNonZero(labels == 0)},
          {"ground", cv::countNonZero(labels == 1)},
          {"obstacle", cv::countNonZero(labels == 2)},
          {"drop_off", cv::countNonZero(labels == 3)}};
}

MethodRun RunMethod(Method method, const DepthImage& depth, const CameraIntrinsics& k,
                    const MethodParameters& parameters) {
  MethodRun run;
  Json report;
  switch (method) {
    case Method::kA1: {
      if (!parameters.reference) {
        throw InputError(
            "method a1 needs --reference REF.json (make one with floorbench calibrate)");
      }
      FixedPitchOptions options;
      Apply(parameters, &options.threshold);
      CurveDetectionResult r;
      run.milliseconds =
          TimeMs([&] { r = DetectFixedPitch(depth, k, parameters.reference->curve, options); });
      report = CurveReport(r, options.threshold);
      report["fit_rms_m"] = parameters.reference->rms_m;  // the calibration fit's
      report.erase("inlier_rms_m");
      report.erase("inlier_fraction");
      report["reference"] = parameters.reference->source;
      r.fit_rms = parameters.reference->rms_m;
      run.result = r;
      break;
    }
    case Method::kA2: {
      PitchCompensatedOptions options;
      Apply(parameters, &options.threshold);
      CurveDetectionResult r;
      run.milliseconds = TimeMs([&] { r = DetectPitchCompensated(depth, k, options); });
      report = CurveReport(r, options.threshold);
      run.result = r;
      break;
    }
    case Method::kA3: {
      RollCompensatedOptions options;
      Apply(parameters, &options.pitch.threshold);
      CurveDetectionResult r;
      run.milliseconds = TimeMs([&] { r = DetectRollCompensated(depth, k, options); });
      report = CurveReport(r, options.pitch.threshold);
      report["roll_deg"] = r.roll_deg;
      report["parameters"]["angles_deg"] = {options.min_angle_deg, options.max_angle_deg,
                                            options.angle_step_deg};
      report["parameters"]["histogram_bin_m"] = options.histogram_bin_m;
      run.result = r;
      break;
    }
    case Method::kVDisparity: {
      VDisparityOptions options;
      Apply(parameters, &options.threshold);
      VDisparityResult r;
      run.milliseconds = TimeMs([&] { r = DetectVDisparity(depth, k, options); });
      report = {{"parameters",
                 {{"threshold", ThresholdJson(options.threshold, "px of disparity")},
                  {"hough_angles_deg", {options.min_angle_deg, options.max_angle_deg}}}},
                {"model",
                 {{"formula", "disparity_px = slope*row + intercept"},
                  {"slope", r.slope_px},
                  {"intercept", r.intercept_px},
                  {"hough_angle_deg", r.hough_angle_deg}}},
                {"fit_rms_px", r.fit_rms}};
      run.result = r;
      break;
    }
    case Method::kPlane: {
      PlaneOptions options;
      Apply(parameters, &options.threshold);
      PlaneDetectionResult r;
      run.milliseconds = TimeMs([&] { r = DetectPlane(depth, k, options); });
      report = {{"parameters", {{"threshold", ThresholdJson(options.threshold, "m of height")}}},
                {"model",
                 {{"formula", "1/z = alpha*u + beta*v + gamma"},
                  {"alpha", r.plane.alpha},
                  {"beta", r.plane.beta},
                  {"gamma", r.plane.gamma},
                  {"height_m", r.plane.height_m},
                  {"pitch_deg", r.plane.pitch_deg},
                  {"roll_deg", r.plane.roll_deg}}},
                {"fit_rms_px", r.fit_rms},
                {"inliers", r.inliers}};
      run.result = r;
      break;
    }
  }
  report["method"] = MethodName(method);
  report["status"] = std::string(StatusName(run.result.status));
  if (!run.result.message.empty()) report["message"] = run.result.message;
  report["reliable"] = run.result.reliable;
  report["milliseconds"] = run.milliseconds;
  report["labels"] = LabelCounts(run.result.labels);
  run.report = std::move(report);
  return run;
}

}  // namespace floorbench::cli
