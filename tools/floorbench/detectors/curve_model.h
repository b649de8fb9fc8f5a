// The report of the curve detectors A1, A2 and A3: eq. 1's coefficients and fit statistics.
#pragma once

#include "core/curve_detectors.h"
#include "tools/floorbench/detectors/registry.h"

namespace floorbench::detectors {

inline Json CurveJson(const DoubleExponential& c) {
  return {
      {"formula", "a*exp(b*row) + c*exp(d*row)"}, {"a", c.a}, {"b", c.b}, {"c", c.c}, {"d", c.d}};
}

inline Json CurveModel(const CurveDetectionResult& r) {
  return {{"model", CurveJson(r.curve)},
          {"fit_rms_m", r.fit_rms},
          {"inlier_rms_m", r.inlier_rms_m},
          {"inlier_fraction", r.inlier_fraction},
          {"fitted_rows", {r.first_row, r.last_row}}};
}

// The curve detectors' band is in metres of depth; eval's grid spans 1 to 30 cm.
inline DetectorInfo CurveDetectorInfo(std::string name, std::string title, int order) {
  return {.name = std::move(name),
          .title = std::move(title),
          .order = order,
          .threshold_unit = "m of depth",
          .default_grid = "0.01:0.3:0.01",
          .fit_rms_unit = "m"};
}

}  // namespace floorbench::detectors
