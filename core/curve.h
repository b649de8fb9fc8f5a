// The depth paper's ground curve f(x) = a e^(bx) + c e^(dx) (x = image row) and its fit.
#pragma once

#include <string>
#include <vector>

#include "core/fields.h"
#include "core/types.h"

namespace floorbench {

struct DoubleExponential {
  double a = 0, b = 0, c = 0, d = 0;  // in raw row units: f(row) = a e^(b row) + c e^(d row)
  double operator()(double row) const;
  bool IsFinite() const;
};

struct CurveFitOptions {
  int max_iterations = 100;
  // Scale of a Cauchy loss in metres; 0 fits plain least squares, as the paper does.
  double loss_scale_m = 0.0;
  int min_points = 8;
  void Check() const;
};

template <typename V>
void Fields(V& v, CurveFitOptions& o) {
  v.Int("max_iterations", o.max_iterations, AtLeast(1), "solver iterations at most");
  v.Num("loss_scale_m", o.loss_scale_m, AtLeast(0),
        "Cauchy loss scale, m of depth; 0 = plain least squares (the paper's)");
  v.Int("min_points", o.min_points, AtLeast(4), "fewer points to fit: too_few_points");
}

struct CurveFitSummary {
  Status status = Status::kFitFailed;
  std::string message;
  DoubleExponential curve;
  double rms_m = 0;  // weighted RMS of depth residuals over all fitted points
  // With a robust loss: the share of points within 3 loss scales, and their RMS.
  double inlier_fraction = 1;
  double inlier_rms_m = 0;
  int num_points = 0;
  int iterations = 0;
  bool ok() const { return status == Status::kOk; }
};

// Weighted least squares fit of rows -> depth (weights >= 0; empty = all 1). Rows are rescaled to
// [0, 1] internally for conditioning, and the solver starts from Prony's method applied to the
// inverse-depth line 1/z = p + q row, which is exact for a flat floor without roll.
// A given `initial` curve is tried first (a refit starting from a curve it nearly matches).
CurveFitSummary FitDoubleExponential(const std::vector<double>& rows,
                                     const std::vector<double>& depths,
                                     const std::vector<double>& weights,
                                     const CurveFitOptions& options = {},
                                     const DoubleExponential* initial = nullptr);

// Reference curve files (A1): OpenCV FileStorage JSON/YAML with a, b, c, d and fit statistics.
struct ReferenceCurve {
  DoubleExponential curve;
  double rms_m = 0;
  int width = 0, height = 0;  // size of the calibration frame
  std::string source;         // the frame it was fitted on
};
void WriteReferenceCurve(const ReferenceCurve& ref, const std::string& path);
ReferenceCurve ReadReferenceCurve(const std::string& path);  // throws InputError

}  // namespace floorbench
