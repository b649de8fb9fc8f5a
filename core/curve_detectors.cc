#include "core/curve_detectors.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "core/depth_io.h"
#include "core/vectorise.h"

namespace floorbench {
namespace {

std::vector<float> CurveByRow(const DoubleExponential& curve, int rows) {
  std::vector<float> out(rows);
  for (int r = 0; r < rows; ++r) out[r] = static_cast<float>(curve(r));
  return out;
}

// Row maximum and valid count in sixteen lanes, one vector register (GCC/Clang vector extensions:
// GCC 12 leaves the plain lane loop scalar, a compare and a setcc a pixel).
float RowMaxAndCount(const float* z, int n, int* valid) {
  using Floats = float __attribute__((vector_size(64)));
  using Ints = int __attribute__((vector_size(64)));
  constexpr int kLanes = 16;
  Floats m = {};
  Ints count = {};
  int c = 0;
  for (; c + kLanes <= n; c += kLanes) {
    Floats v;
    std::memcpy(&v, z + c, sizeof(v));
    m = v > m ? v : m;
    count -= v > 0.f;  // true is -1
  }
  float best = 0.f;
  int total = 0;
  for (; c < n; ++c) {
    best = z[c] > best ? z[c] : best;
    total += z[c] > 0.f;
  }
  for (int k = 0; k < kLanes; ++k) {
    best = m[k] > best ? m[k] : best;
    total += count[k];
  }
  *valid = total;
  return best;
}

// Depth at pixels t = t_first + 4 i, i < count, of rotated row vr: (cx + c t + s vr, cy - s t +
// c vr), rounded and kept inside the image. A kernel of its own, so that it vectorises.
FLOORBENCH_KERNEL void RotatedRowSamples(const float* __restrict depth, std::size_t stride,
                                         int cols, int rows, double cx, double cy, double s,
                                         double c, double vr, int t_first, int count,
                                         float* __restrict out) {
  for (int i = 0; i < count; ++i) {
    const int t = t_first + 4 * i;
    const int u = static_cast<int>(cx + c * t + s * vr + 0.5);
    const int v = static_cast<int>(cy - s * t + c * vr + 0.5);
    const std::ptrdiff_t row = v < rows - 1 ? v : rows - 1, col = u < cols - 1 ? u : cols - 1;
    out[i] = depth[row * static_cast<std::ptrdiff_t>(stride) + col];
  }
}

std::vector<float> MedianFilter(const std::vector<float>& in, int window) {
  std::vector<float> out(in.size(), 0.f);
  std::vector<float> buf;
  const int half = window / 2, n = static_cast<int>(in.size());
  for (int i = 0; i < n; ++i) {
    if (!(in[i] > 0.f)) continue;
    buf.clear();
    for (int j = std::max(0, i - half); j <= std::min(n - 1, i + half); ++j) {
      if (in[j] > 0.f) buf.push_back(in[j]);
    }
    std::nth_element(buf.begin(), buf.begin() + buf.size() / 2, buf.end());
    out[i] = buf[buf.size() / 2];
  }
  return out;
}

}  // namespace

void PitchCompensatedOptions::Check() const {
  CheckGroup("threshold", threshold);
  CheckGroup("fit", fit);
  CheckFields(*this);
  if (median_window % 2 == 0) throw OptionError("median_window", "must be odd");
}

CurveFitSummary CalibrateReferenceCurve(const DepthImage& ground_only,
                                        const CurveFitOptions& options) {
  std::vector<double> rows, means, counts;
  double within_row = 0;  // sum of squared deviations from each row's mean
  for (int r = 0; r < ground_only.rows; ++r) {
    double sum = 0, sum2 = 0;
    int n = 0;
    for (int c = 0; c < ground_only.cols; ++c) {
      const double z = ground_only(r, c);
      if (z > 0) sum += z, sum2 += z * z, ++n;
    }
    if (n == 0) continue;
    rows.push_back(r);
    means.push_back(sum / n);
    counts.push_back(n);
    within_row += sum2 - sum * sum / n;
  }
  CurveFitSummary summary = FitDoubleExponential(rows, means, counts, options);
  if (summary.ok()) {
    double total = 0, between = 0;
    for (size_t i = 0; i < rows.size(); ++i) {
      const double e = summary.curve(rows[i]) - means[i];
      between += counts[i] * e * e;
      total += counts[i];
    }
    summary.rms_m = std::sqrt(std::max(0.0, between + within_row) / total);
    summary.num_points = static_cast<int>(total);
  }
  return summary;
}

CurveDetectionResult DetectFixedPitch(const DepthImage& depth, const CameraIntrinsics& intrinsics,
                                      const DoubleExponential& reference,
                                      const FixedPitchOptions& options) {
  options.Check();
  CurveDetectionResult result;
  result.curve = reference;
  if (CountValid(depth) == 0) {
    MarkFailed(depth, Status::kNoValidDepth, "the frame has no valid depth", &result);
    return result;
  }
  result.first_row = 0;
  result.last_row = depth.rows - 1;
  ClassifyByRow(depth, CurveByRow(reference, depth.rows), options.threshold, intrinsics.fy,
                result.first_row, result.last_row, &result);
  return result;
}

EnvelopeFit FitEnvelope(const Envelope& envelope, const PitchCompensatedOptions& options) {
  EnvelopeFit out;
  const std::vector<float> smooth = MedianFilter(envelope.value, options.median_window);
  const int n = static_cast<int>(smooth.size());
  float peak = 0.f;
  for (float v : smooth) peak = std::max(peak, v);
  if (peak <= 0.f) {
    out.fit.status = Status::kNoValidDepth;
    out.fit.message = "the depth envelope is empty";
    return out;
  }
  const double tolerance = options.plateau_tolerance_m + options.plateau_tolerance_fraction * peak;
  // Scan from the bottom row up: everything above the first row at the peak is wall or plateau.
  int cut = 0;
  for (int i = n - 1; i >= 0; --i) {
    if (smooth[i] > 0.f && smooth[i] >= peak - tolerance) {
      cut = i;
      break;
    }
  }
  std::vector<double> rows, depths;
  const int step = std::max(1, (n - cut + options.max_fit_rows - 1) / options.max_fit_rows);
  for (int i = n - 1; i >= cut; i -= step) {
    if (smooth[i] > 0.f) {
      rows.push_back(i + envelope.row_offset);
      depths.push_back(smooth[i]);
    }
  }
  out.first_row = cut + envelope.row_offset;
  out.last_row = n - 1 + envelope.row_offset;
  out.fit = FitDoubleExponential(rows, depths, {}, options.fit);
  return out;
}

void AdoptEnvelopeFit(const EnvelopeFit& fit, const PitchCompensatedOptions& options,
                      const DepthImage& depth, CurveDetectionResult* result) {
  result->first_row = fit.first_row;
  result->last_row = fit.last_row;
  if (!fit.fit.ok()) {
    MarkFailed(depth, fit.fit.status, "A2 envelope fit: " + fit.fit.message, result);
    return;
  }
  result->curve = fit.fit.curve;
  result->fit_rms = fit.fit.rms_m;
  result->inlier_rms_m = fit.fit.inlier_rms_m;
  result->inlier_fraction = fit.fit.inlier_fraction;
  result->reliable = fit.fit.inlier_rms_m <= options.reliable_rms_m &&
                     fit.fit.inlier_fraction >= options.reliable_inlier_fraction;
}

void RefitOnGround(const DepthImage& depth, const CameraIntrinsics& k, double roll_deg,
                   const PitchCompensatedOptions& options, CurveDetectionResult* result) {
  const int first = result->first_row, last = result->last_row;
  const int step = std::max(1, (last - first + options.max_fit_rows) / options.max_fit_rows);
  const double q = options.threshold.sensor.QuantizationStep(1.0, k.fy);
  const double s = std::sin(roll_deg * std::numbers::pi / 180);
  const double c = std::cos(roll_deg * std::numbers::pi / 180);
  std::vector<double> rows, medians;
  std::vector<float> values;
  for (int row = last; row >= first; row -= step) {
    const double zg = result->curve(row);
    const double w = options.refit_window_m + options.refit_window_steps * q * zg * zg;
    const float lo = static_cast<float>(zg - w), hi = static_cast<float>(zg + w);
    // Walk the rotated row: pixel (cx + c t + s vr, cy - s t + c vr), vr = row - cy.
    const double vr = row - k.cy;
    values.clear();
    double t0, t1;
    if (!RotatedRowSpan(vr, s, c, k.cx, k.cy, depth.cols, depth.rows, &t0, &t1)) continue;
    // Every 4th pixel: 160 samples put the median within a tenth of the noise of the row's.
    const int t_first = static_cast<int>(std::ceil(t0));
    const int t_last = static_cast<int>(std::floor(t1));
    const int count = t_last >= t_first ? (t_last - t_first) / 4 + 1 : 0;
    values.resize(count);
    RotatedRowSamples(depth.ptr<float>(0), depth.step1(), depth.cols, depth.rows, k.cx, k.cy, s, c,
                      vr, t_first, count, values.data());
    int kept = 0;  // the window's values, compacted without branches
    for (int i = 0; i < count; ++i) {
      const float z = values[i];
      values[kept] = z;
      kept += (z >= lo) & (z <= hi);
    }
    values.resize(kept);
    if (kept < options.min_valid_per_row) continue;
    // The median, not the mean: box bases and wall feet inside the window must not pull it.
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    rows.push_back(row);
    medians.push_back(values[values.size() / 2]);
  }
  // Unweighted, as the envelope fit: weighting by pixel count would favour the near rows and push
  // eq. 1's misfit of the flat floor to the far ones.
  const CurveFitSummary refit =
      FitDoubleExponential(rows, medians, {}, options.fit, &result->curve);
  if (refit.ok()) result->curve = refit.curve;
}

CurveDetectionResult DetectPitchCompensated(const DepthImage& depth,
                                            const CameraIntrinsics& intrinsics,
                                            const PitchCompensatedOptions& options) {
  options.Check();
  CurveDetectionResult result;
  Envelope envelope;
  envelope.value.assign(depth.rows, 0.f);
  int total_valid = 0;
  for (int r = 0; r < depth.rows; ++r) {
    int valid = 0;
    const float m = RowMaxAndCount(depth.ptr<float>(r), depth.cols, &valid);
    total_valid += valid;
    if (valid >= options.min_valid_per_row) envelope.value[r] = m;
  }
  if (total_valid == 0) {
    MarkFailed(depth, Status::kNoValidDepth, "the frame has no valid depth", &result);
    return result;
  }
  AdoptEnvelopeFit(FitEnvelope(envelope, options), options, depth, &result);
  if (!result.ok()) return result;
  if (options.refit_on_ground) RefitOnGround(depth, intrinsics, 0.0, options, &result);
  ClassifyByRow(depth, CurveByRow(result.curve, depth.rows), options.threshold, intrinsics.fy,
                result.first_row, result.last_row, &result);
  return result;
}

}  // namespace floorbench
