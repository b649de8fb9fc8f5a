// One front door to every depth detector for the command line: parse a method name, run it with
// the user's parameters, describe the outcome as JSON.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/curve.h"
#include "core/segmentation.h"

namespace floorbench::cli {

enum class Method { kA1, kA2, kA3, kVDisparity, kPlane };

Method ParseMethod(const std::string& name);  // throws InputError
std::string MethodName(Method method);
const std::vector<std::string>& MethodNames();

// What the user may set on any method; unset values keep the method's defaults.
struct MethodParameters {
  std::optional<double> threshold;
  std::optional<std::string> threshold_mode;  // "constant" | "sensor"
  std::optional<ReferenceCurve> reference;    // A1
};

struct MethodRun {
  SegmentationResult result;
  nlohmann::json report;  // method, parameters, model, fit_rms, reliable, status, ...
  double milliseconds = 0;
};

// Runs `method` once and times it. Throws InputError for a bad parameter or a missing A1 reference.
MethodRun RunMethod(Method method, const DepthImage& depth, const CameraIntrinsics& intrinsics,
                    const MethodParameters& parameters);

// Label counts of a segmentation, for reports.
nlohmann::json LabelCounts(const LabelImage& labels);

}  // namespace floorbench::cli
