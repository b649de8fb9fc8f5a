#include "core/threshold.h"

#include <algorithm>
#include <cmath>

#include "core/ground_spread.h"
#include "core/types.h"

namespace floorbench {

void ThresholdOptions::Check() const {
  CheckFields(*this);
  if (mode == ThresholdMode::kSensorAware && floor_m == 0 && steps == 0) {
    throw OptionError("steps", "a sensor-aware threshold needs floor_m > 0 or steps > 0");
  }
}

BandForm ThresholdOptions::Form(double focal_px, const GroundSpread* spread) const {
  BandForm form;
  if (mode == ThresholdMode::kConstant) {
    form.floor = constant;
    return form;
  }
  form.floor = floor_m;
  form.step = steps * sensor.QuantizationStep(1.0, focal_px);
  if (mode == ThresholdMode::kSelfCalibrated && spread != nullptr && spread->fitted) {
    // sigmas x max(FormSigma(z), quantization z^2 / sqrt 12): GroundSpread::Sigma, expanded.
    const double k2 = sigmas * sigmas;
    form.a = k2 * spread->s0_m * spread->s0_m;
    form.b = k2 * spread->s1 * spread->s1;
    form.c = k2 * spread->s2_per_m * spread->s2_per_m;
    form.q = sigmas * spread->quantization_per_m / std::sqrt(12.0);
  }
  return form;
}

}  // namespace floorbench
