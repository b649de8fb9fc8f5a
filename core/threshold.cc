#include "core/threshold.h"

#include <cmath>

#include "core/types.h"

namespace floorbench {

void ThresholdOptions::Check() const {
  CheckFields(*this);
  if (mode == ThresholdMode::kSensorAware && floor_m == 0 && steps == 0) {
    throw OptionError("steps", "a sensor-aware threshold needs floor_m > 0 or steps > 0");
  }
}

double ThresholdOptions::DepthBand(double z_m, double focal_px) const {
  if (mode == ThresholdMode::kConstant) return constant;
  return floor_m + steps * sensor.QuantizationStep(z_m, focal_px);
}

}  // namespace floorbench
