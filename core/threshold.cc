#include "core/threshold.h"

#include <cmath>
#include <stdexcept>

#include "core/types.h"

namespace floorbench {

ThresholdMode ParseThresholdMode(const std::string& name) {
  if (name == "constant") return ThresholdMode::kConstant;
  if (name == "sensor") return ThresholdMode::kSensorAware;
  throw InputError("unknown threshold mode '" + name + "' (use constant or sensor)");
}

std::string ThresholdModeName(ThresholdMode mode) {
  return mode == ThresholdMode::kConstant ? "constant" : "sensor";
}

void ThresholdOptions::Check() const {
  if (!std::isfinite(constant) || constant <= 0) throw InputError("threshold must be positive");
  if (!std::isfinite(floor_m) || floor_m < 0) throw InputError("threshold floor must be >= 0");
  if (!std::isfinite(steps) || steps < 0) throw InputError("threshold steps must be >= 0");
  if (mode == ThresholdMode::kSensorAware && floor_m == 0 && steps == 0) {
    throw InputError("sensor-aware threshold needs a positive floor or step count");
  }
  if (sensor.baseline_m <= 0 || sensor.disparity_subpixel <= 0) {
    throw InputError("sensor baseline and disparity subpixel factor must be positive");
  }
}

double ThresholdOptions::DepthBand(double z_m, double focal_px) const {
  if (mode == ThresholdMode::kConstant) return constant;
  return floor_m + steps * sensor.QuantizationStep(z_m, focal_px);
}

}  // namespace floorbench
