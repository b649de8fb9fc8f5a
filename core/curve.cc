#include "core/curve.h"

#include <ceres/tiny_solver.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>

#include "core/depth_io.h"

namespace floorbench {
namespace {

struct Scaled {
  std::vector<double> x, y, w;
};

// Residuals of eq. 1 for Ceres' TinySolver: a small dense Levenberg-Marquardt without the
// per-residual-block overhead of ceres::Problem, which dominated A2's time per frame. A Cauchy
// loss rho(s) = c^2 log(1 + s / c^2) is folded into each residual as sign(r) sqrt(w rho(r^2)), so
// the solver minimises sum_i w_i rho(r_i^2) exactly.
struct CurveCost {
  using Scalar = double;
  enum { NUM_RESIDUALS = Eigen::Dynamic, NUM_PARAMETERS = 4 };
  // Per point at the last point evaluated without a Jacobian: TinySolver evaluates an accepted
  // step twice, for its cost and then for its Jacobian, and the second pass reuses these.
  struct Cache {
    std::array<double, 4> q;
    bool valid = false;
    std::vector<double> eb, ed, r, rp;
  };
  const Scaled* data;
  double loss_scale;
  Cache* cache;

  int NumResiduals() const { return static_cast<int>(data->x.size()); }

  bool operator()(const double* q, double* residuals, double* jacobian) const {
    const int n = NumResiduals();
    const double c2 = loss_scale * loss_scale;
    const bool cached =
        jacobian != nullptr && cache->valid && std::equal(q, q + 4, cache->q.begin());
    if (!cached) {
      cache->eb.resize(n), cache->ed.resize(n), cache->r.resize(n), cache->rp.resize(n);
      for (int i = 0; i < n; ++i) {
        const double x = data->x[i];
        const double eb = std::exp(q[1] * x), ed = std::exp(q[3] * x);
        const double r = q[0] * eb + q[2] * ed - data->y[i];
        cache->eb[i] = eb, cache->ed[i] = ed, cache->r[i] = r;
        cache->rp[i] = loss_scale > 0 ? std::sqrt(data->w[i] * c2 * std::log1p(r * r / c2)) : 0;
      }
      std::copy(q, q + 4, cache->q.begin());
      cache->valid = jacobian == nullptr;
    }
    for (int i = 0; i < n; ++i) {
      const double w = data->w[i], x = data->x[i];
      const double eb = cache->eb[i], ed = cache->ed[i], r = cache->r[i], rp = cache->rp[i];
      double dres_dr = std::sqrt(w);
      if (loss_scale > 0) {
        residuals[i] = r >= 0 ? rp : -rp;
        if (rp > 1e-150) dres_dr = w * std::abs(r) / (rp * (1 + r * r / c2));
      } else {
        residuals[i] = dres_dr * r;
      }
      if (jacobian != nullptr) {  // column-major n x 4
        jacobian[i] = dres_dr * eb;
        jacobian[n + i] = dres_dr * q[0] * x * eb;
        jacobian[2 * n + i] = dres_dr * ed;
        jacobian[3 * n + i] = dres_dr * q[2] * x * ed;
      }
    }
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(residuals[i])) return false;
    }
    return true;
  }
};

// Weighted least squares t(y) = p + q x over the points with positive depth.
template <typename Transform>
std::optional<Eigen::Vector2d> WeightedLine(const Scaled& data, Transform t) {
  Eigen::Matrix2d ata = Eigen::Matrix2d::Zero();
  Eigen::Vector2d atb = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < data.x.size(); ++i) {
    if (data.y[i] <= 0) continue;
    const Eigen::Vector2d row(1.0, data.x[i]);
    ata += data.w[i] * row * row.transpose();
    atb += data.w[i] * row * t(data.y[i]);
  }
  if (std::abs(ata.determinant()) < 1e-12) return std::nullopt;
  return Eigen::Vector2d(ata.ldlt().solve(atb));
}

// Prony's method on the smooth model 1/(p + q x) sampled uniformly: the two real decay rates and
// amplitudes of its best two-exponential approximation.
std::optional<Eigen::Vector4d> PronyInitialGuess(const Scaled& data) {
  const auto line = WeightedLine(data, [](double y) { return 1.0 / y; });
  if (!line) return std::nullopt;
  const Eigen::Vector2d pq = *line;
  const auto [lo, hi] = std::minmax_element(data.x.begin(), data.x.end());
  const double x0 = *lo, span = *hi - *lo;
  if (span <= 0) return std::nullopt;
  constexpr int kSamples = 64;
  const double dx = span / (kSamples - 1);
  Eigen::VectorXd g(kSamples);
  for (int k = 0; k < kSamples; ++k) {
    const double inv = pq[0] + pq[1] * (x0 + k * dx);
    if (inv <= 0) return std::nullopt;  // the line crosses the horizon inside the data
    g[k] = 1.0 / inv;
  }
  // Linear prediction g[k+2] = p1 g[k+1] + p0 g[k]; roots of mu^2 - p1 mu - p0 give e^(rate dx).
  Eigen::MatrixXd a(kSamples - 2, 2);
  Eigen::VectorXd b(kSamples - 2);
  for (int k = 0; k + 2 < kSamples; ++k) {
    a(k, 0) = g[k + 1];
    a(k, 1) = g[k];
    b[k] = g[k + 2];
  }
  const Eigen::Vector2d p = a.colPivHouseholderQr().solve(b);
  const double disc = p[0] * p[0] + 4 * p[1];
  if (!(disc > 0)) return std::nullopt;
  const double mu1 = 0.5 * (p[0] + std::sqrt(disc)), mu2 = 0.5 * (p[0] - std::sqrt(disc));
  if (mu1 <= 0 || mu2 <= 0 || std::abs(mu1 - mu2) < 1e-9) return std::nullopt;
  const double r1 = std::log(mu1) / dx, r2 = std::log(mu2) / dx;
  Eigen::MatrixXd basis(kSamples, 2);
  for (int k = 0; k < kSamples; ++k) {
    basis(k, 0) = std::exp(r1 * k * dx);
    basis(k, 1) = std::exp(r2 * k * dx);
  }
  const Eigen::Vector2d amp = basis.colPivHouseholderQr().solve(g);
  // Amplitudes were solved relative to x0; move them to x = 0.
  Eigen::Vector4d guess(amp[0] * std::exp(-r1 * x0), r1, amp[1] * std::exp(-r2 * x0), r2);
  if (!guess.allFinite()) return std::nullopt;
  return guess;
}

// Fallback: a single exponential from log-linear least squares, split into two close terms.
std::optional<Eigen::Vector4d> LogLinearGuess(const Scaled& data) {
  const auto line = WeightedLine(data, [](double y) { return std::log(y); });
  if (!line) return std::nullopt;
  const Eigen::Vector2d ab = *line;
  const double a = std::exp(ab[0]);
  return Eigen::Vector4d(0.9 * a, ab[1], 0.1 * a, 2.0 * ab[1] - 0.5);
}

struct Residuals {
  double rms = 0, inlier_rms = 0, inlier_fraction = 1;
};

// RMS over all points, and over those within `inlier_band` (0 = all are inliers).
Residuals WeightedRms(const Scaled& data, const Eigen::Vector4d& q, double inlier_band) {
  double sum = 0, wsum = 0, in_sum = 0, in_wsum = 0;
  for (size_t i = 0; i < data.x.size(); ++i) {
    const double f = q[0] * std::exp(q[1] * data.x[i]) + q[2] * std::exp(q[3] * data.x[i]);
    const double e2 = (f - data.y[i]) * (f - data.y[i]);
    sum += data.w[i] * e2;
    wsum += data.w[i];
    if (inlier_band <= 0 || e2 <= inlier_band * inlier_band)
      in_sum += data.w[i] * e2, in_wsum += data.w[i];
  }
  Residuals r;
  if (wsum <= 0) return r;
  r.rms = std::sqrt(sum / wsum);
  r.inlier_rms = in_wsum > 0 ? std::sqrt(in_sum / in_wsum) : 0;
  r.inlier_fraction = in_wsum / wsum;
  return r;
}

}  // namespace

double DoubleExponential::operator()(double row) const {
  return a * std::exp(b * row) + c * std::exp(d * row);
}

bool DoubleExponential::IsFinite() const {
  return std::isfinite(a) && std::isfinite(b) && std::isfinite(c) && std::isfinite(d);
}

void CurveFitOptions::Check() const { CheckFields(*this); }

CurveFitSummary FitDoubleExponential(const std::vector<double>& rows,
                                     const std::vector<double>& depths,
                                     const std::vector<double>& weights,
                                     const CurveFitOptions& options,
                                     const DoubleExponential* initial) {
  options.Check();
  if (rows.size() != depths.size() || (!weights.empty() && weights.size() != rows.size())) {
    throw std::invalid_argument("FitDoubleExponential: rows, depths, weights differ in size");
  }
  CurveFitSummary summary;
  Scaled data;
  double row_min = 1e300, row_max = -1e300;
  for (size_t i = 0; i < rows.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights[i];
    if (!(depths[i] > 0) || !std::isfinite(rows[i]) || !(w > 0)) continue;
    data.x.push_back(rows[i]);
    data.y.push_back(depths[i]);
    data.w.push_back(w);
    row_min = std::min(row_min, rows[i]);
    row_max = std::max(row_max, rows[i]);
  }
  summary.num_points = static_cast<int>(data.x.size());
  if (summary.num_points < options.min_points || row_max - row_min < 3) {
    summary.status = Status::kTooFewPoints;
    summary.message = "curve fit needs at least " + std::to_string(options.min_points) +
                      " points spanning at least 4 rows, got " + std::to_string(summary.num_points);
    return summary;
  }
  // Rows to [0, 1]: e^(b x) with x in the hundreds makes the Jacobian's columns differ by 10^2.
  const double scale = row_max - row_min;
  for (double& x : data.x) x = (x - row_min) / scale;

  std::vector<Eigen::Vector4d> starts;
  if (initial != nullptr && initial->IsFinite()) {
    // Raw rows to scaled: a e^(b row) = [a e^(b row_min)] e^((b scale) x).
    starts.emplace_back(initial->a * std::exp(initial->b * row_min), initial->b * scale,
                        initial->c * std::exp(initial->d * row_min), initial->d * scale);
  }
  if (auto guess = PronyInitialGuess(data)) starts.push_back(*guess);
  if (auto guess = LogLinearGuess(data)) starts.push_back(*guess);
  if (starts.empty()) {
    summary.status = Status::kDegenerate;
    summary.message = "no initial guess: depths are not positive or rows are degenerate";
    return summary;
  }

  ceres::TinySolver<CurveCost> solver;
  solver.options.max_num_iterations = options.max_iterations;
  solver.options.function_tolerance = 1e-8;
  solver.options.parameter_tolerance = 1e-8;
  solver.options.gradient_tolerance = 1e-12;
  CurveCost::Cache cache;
  const CurveCost cost{&data, options.loss_scale_m, &cache};

  double best_rms = 1e300;
  Residuals best_residuals;
  Eigen::Vector4d best;
  bool any = false;
  for (const Eigen::Vector4d& start : starts) {
    Eigen::Vector4d q = start;
    const auto& solved = solver.Solve(cost, &q);
    summary.iterations += solved.iterations;
    if (!(solved.final_cost >= 0) || !std::isfinite(solved.final_cost) || !q.allFinite()) continue;
    const Residuals residuals = WeightedRms(data, q, 3 * options.loss_scale_m);
    // Starts compete on the robust cost when there is one, so outliers do not pick the winner.
    const double rms = options.loss_scale_m > 0 ? solved.final_cost : residuals.rms;
    if (rms < best_rms) {
      best_rms = rms;
      best_residuals = residuals;
      best = q;
      any = true;
    }
    // A start that explains most points (robust) or fits to a centimetre (least squares) needs
    // no second opinion.
    const bool good =
        options.loss_scale_m > 0 ? residuals.inlier_fraction >= 0.8 : residuals.rms < 0.01;
    if (good) break;
  }
  if (!any) {
    summary.status = Status::kFitFailed;
    summary.message = "the least-squares solver found no usable solution";
    return summary;
  }
  // Back to raw rows: a e^(b (row - row_min) / scale) = [a e^(-b row_min / scale)] e^((b / scale)
  // row).
  summary.curve.b = best[1] / scale;
  summary.curve.a = best[0] * std::exp(-summary.curve.b * row_min);
  summary.curve.d = best[3] / scale;
  summary.curve.c = best[2] * std::exp(-summary.curve.d * row_min);
  summary.rms_m = best_residuals.rms;
  summary.inlier_rms_m = best_residuals.inlier_rms;
  summary.inlier_fraction = best_residuals.inlier_fraction;
  if (!summary.curve.IsFinite()) {
    summary.status = Status::kFitFailed;
    summary.message = "the fitted curve is not finite in raw row units";
    return summary;
  }
  summary.status = Status::kOk;
  return summary;
}

void WriteReferenceCurve(const ReferenceCurve& ref, const std::string& path) {
  // FileStorage picks JSON/YAML from the extension, which the temporary name keeps.
  WriteFileAtomic(path, [&](const std::string& temp) {
    cv::FileStorage fs(temp, cv::FileStorage::WRITE);
    if (!fs.isOpened()) return false;
    fs << "model"
       << "double_exponential";
    fs << "formula"
       << "depth_m = a*exp(b*row) + c*exp(d*row), row counted from the top";
    fs << "a" << ref.curve.a << "b" << ref.curve.b << "c" << ref.curve.c << "d" << ref.curve.d;
    fs << "rms_m" << ref.rms_m << "width" << ref.width << "height" << ref.height;
    fs << "source" << ref.source;
    fs.release();
    return true;
  });
}

ReferenceCurve ReadReferenceCurve(const std::string& path) {
  if (!PathExists(path)) throw InputError(path + ": file not found");
  cv::FileStorage fs = OpenStorageFile(path, "a reference curve (JSON/YAML)");
  ReferenceCurve ref;
  auto number = [&](const char* key) {
    const cv::FileNode node = fs[key];
    if (node.empty() || !(node.isReal() || node.isInt())) {
      throw InputError(path + ": missing or non-numeric key '" + key + "'");
    }
    return static_cast<double>(node);
  };
  ref.curve = {number("a"), number("b"), number("c"), number("d")};
  if (!ref.curve.IsFinite()) throw InputError(path + ": curve coefficients are not finite");
  if (!fs["rms_m"].empty()) ref.rms_m = number("rms_m");
  auto size = [&](const char* key) {
    if (fs[key].empty()) return 0;
    const double value = number(key);
    if (!(value >= 1 && value <= 16384) || value != std::floor(value)) {
      throw InputError(path + ": '" + key + "' must be a whole number of pixels in 1..16384");
    }
    return static_cast<int>(value);
  };
  ref.width = size("width");
  ref.height = size("height");
  if (!fs["source"].empty()) ref.source = static_cast<std::string>(fs["source"]);
  return ref;
}

}  // namespace floorbench
