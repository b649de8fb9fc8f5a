#include "core/vdisparity.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "core/depth_io.h"

namespace floorbench {
namespace {

struct Line {
  double slope = 0, intercept = 0, angle_deg = 0;  // column = slope * row + intercept, in bins
  bool found = false;
};

// A V-disparity cell with enough pixels to vote: row v, disparity column x, pixel count w.
struct Cell {
  float v, x, w;
};

// Weighted Hough transform over the voting cells, normal angle in [min, max]. Per angle the cells'
// rho bins are computed in a loop the compiler vectorises, then added into four interleaved
// accumulators (neighbouring cells mostly share a bin: one accumulator would chain the adds
// through memory). Weights are pixel counts, whole numbers, so the sums are exact in any order.
Line HoughGroundLine(const std::vector<Cell>& cells, int rows, int cols,
                     const VDisparityOptions& o) {
  const int angles = static_cast<int>((o.max_angle_deg - o.min_angle_deg) / o.angle_step_deg) + 1;
  const double rho_max = std::hypot(rows, cols);
  const int rhos = static_cast<int>(2 * rho_max / o.rho_step) + 1;
  constexpr int kLanes = 4;
  std::vector<float> acc(static_cast<size_t>(angles) * rhos, 0.f);
  std::vector<float> lanes(static_cast<size_t>(kLanes) * rhos);
  std::vector<double> cosines(angles), sines(angles);
  const int n = static_cast<int>(cells.size());
  std::vector<float> xs(n), vs(n), ws(n);
  for (int i = 0; i < n; ++i) xs[i] = cells[i].x, vs[i] = cells[i].v, ws[i] = cells[i].w;
  std::vector<std::int32_t> bin(n);
  for (int a = 0; a < angles; ++a) {
    const double theta = (o.min_angle_deg + a * o.angle_step_deg) * kRadPerDeg;
    cosines[a] = std::cos(theta);
    sines[a] = std::sin(theta);
    const float c = static_cast<float>(cosines[a] / o.rho_step);
    const float s = static_cast<float>(sines[a] / o.rho_step);
    const float offset = static_cast<float>(rho_max / o.rho_step);
    const float* __restrict x = xs.data();
    const float* __restrict v = vs.data();
    std::int32_t* __restrict b = bin.data();
    for (int i = 0; i < n; ++i) b[i] = static_cast<std::int32_t>(x[i] * c + v[i] * s + offset);
    std::fill(lanes.begin(), lanes.end(), 0.f);
    float* __restrict lane = lanes.data();
    int i = 0;
    for (; i + kLanes <= n; i += kLanes) {
      for (int l = 0; l < kLanes; ++l) lane[l * rhos + b[i + l]] += ws[i + l];
    }
    for (; i < n; ++i) lane[b[i]] += ws[i];
    // Angle-major, so one angle's votes form one accumulator row.
    float* __restrict row = &acc[static_cast<size_t>(a) * rhos];
    for (int r = 0; r < rhos; ++r) {
      row[r] = (lane[r] + lane[rhos + r]) + (lane[2 * rhos + r] + lane[3 * rhos + r]);
    }
  }
  const auto best = std::max_element(acc.begin(), acc.end());
  Line line;
  if (acc.empty() || *best <= 0.f) return line;
  const int a = static_cast<int>((best - acc.begin()) / rhos);
  const double rho = ((best - acc.begin()) % rhos + 0.5) * o.rho_step - rho_max;
  // x cos + v sin = rho  ->  x = (rho - v sin) / cos; cos > 0 over the allowed angles.
  if (std::abs(cosines[a]) < 1e-9) return line;
  line.slope = -sines[a] / cosines[a];
  line.intercept = rho / cosines[a];
  line.angle_deg = o.min_angle_deg + a * o.angle_step_deg;
  line.found = true;
  return line;
}

// Weighted least squares x = m v + q over the cells near the line; returns the RMS in bins and
// the number of rows with a voting cell near the final line.
double RefineLine(const std::vector<Cell>& cells, int rows, const VDisparityOptions& o, Line* line,
                  int* supported_rows) {
  auto near = [&](const Cell& cell) {
    return std::abs(cell.x - (line->slope * cell.v + line->intercept)) <= o.refine_band_bins;
  };
  if (o.refine) {
    double sw = 0, sv = 0, sx = 0, svv = 0, svx = 0;
    for (const Cell& c : cells) {
      if (!near(c)) continue;
      sw += c.w, sv += c.w * c.v, sx += c.w * c.x, svv += c.w * c.v * c.v, svx += c.w * c.v * c.x;
    }
    const double det = sw * svv - sv * sv;
    if (sw > 0 && std::abs(det) > 1e-9 * sw * sw) {
      line->slope = (sw * svx - sv * sx) / det;
      line->intercept = (sx - line->slope * sv) / sw;
    }
  }
  double se = 0, w_total = 0;
  std::vector<bool> supported(rows, false);
  for (const Cell& c : cells) {
    if (!near(c)) continue;
    const double e = c.x - (line->slope * c.v + line->intercept);
    se += c.w * e * e;
    w_total += c.w;
    supported[static_cast<int>(c.v)] = true;
  }
  *supported_rows = static_cast<int>(std::count(supported.begin(), supported.end(), true));
  return w_total > 0 ? std::sqrt(se / w_total) : 0.0;
}

}  // namespace

void VDisparityOptions::Check() const {
  CheckGroup("threshold", threshold);
  CheckFields(*this);
  if (!(max_angle_deg > min_angle_deg))
    throw OptionError("max_angle_deg", "must be > min_angle_deg");
}

VDisparityResult DetectVDisparity(const DepthImage& depth, const CameraIntrinsics& intrinsics,
                                  const VDisparityOptions& options) {
  options.Check();
  VDisparityResult result;
  const double fb = intrinsics.fx * options.threshold.sensor.baseline_m;
  // The disparity axis's extent comes from a high percentile, so one near object does not squash
  // it.
  std::vector<float> inverse;
  inverse.reserve(depth.total() / 16);
  for (int v = 0; v < depth.rows; v += 4) {
    for (int u = 0; u < depth.cols; u += 4) {
      if (depth(v, u) > 0.f) inverse.push_back(1.f / depth(v, u));
    }
  }
  if (inverse.size() < 16 && CountValid(depth) == 0) {
    MarkFailed(depth, Status::kNoValidDepth, "the frame has no valid depth", &result);
    return result;
  }
  if (inverse.size() < 16) {
    MarkFailed(depth, Status::kTooFewPoints, "too few valid pixels for V-disparity", &result);
    return result;
  }
  const size_t k = std::min(inverse.size() - 1,
                            static_cast<size_t>(options.max_disparity_percentile * inverse.size()));
  std::nth_element(inverse.begin(), inverse.begin() + k, inverse.end());
  const double d_max = fb * inverse[k] * 1.05;
  if (!(d_max > 0) || !std::isfinite(d_max)) {
    MarkFailed(depth, Status::kDegenerate, "no finite disparity range (depths are not finite)",
               &result);
    return result;
  }
  const int bins = options.disparity_bins > 0 ? options.disparity_bins : depth.rows;
  result.bin_width_px = d_max / bins;
  const float to_bin = static_cast<float>(fb / result.bin_width_px);

  result.vdisparity = cv::Mat1f(depth.rows, bins, 0.f);
  // Neighbouring pixels fall in the same bin: eight interleaved counters break the chain of
  // increments through one memory cell. Bin `bins` collects what lies beyond the axis.
  constexpr int kLanes = 8;
  const int stride = bins + 1;
  std::vector<std::uint16_t> lanes(static_cast<size_t>(kLanes) * stride, 0);
  const int cols = depth.cols;
  std::vector<std::int32_t> index_of(cols);
  std::vector<Cell> cells;
  const float min_count = static_cast<float>(options.min_cell_count);
  for (int v = 0; v < depth.rows; ++v) {
    const float* __restrict z = depth.ptr<float>(v);
    std::int32_t* __restrict index = index_of.data();
    // Each pixel's counter (lane and bin) and the row's range of bins, in a loop the compiler
    // vectorises (divisions included); invalid and NaN land in bin `bins`, past the axis.
    const float last = static_cast<float>(bins);
    int lo = bins, hi = 0;
    for (int u = 0; u < cols; ++u) {
      const float zz = z[u] > 0.f ? z[u] : 1e-9f;
      const std::int32_t x = static_cast<std::int32_t>(std::min(to_bin / zz + 0.5f, last));
      index[u] = (u & (kLanes - 1)) * stride + x;
      lo = std::min(lo, x);
      hi = std::max(hi, x < bins ? x : 0);
    }
    for (int u = 0; u < cols; ++u) ++lanes[index[u]];
    if (lo > hi) {  // no valid pixel in the row: only the last bin counted
      for (int l = 0; l < kLanes; ++l) lanes[l * stride + bins] = 0;
      continue;
    }
    float* hist = result.vdisparity.ptr<float>(v);
    for (int x = lo; x <= hi; ++x) {
      int sum = 0;
      for (int l = 0; l < kLanes; ++l) sum += lanes[l * stride + x];
      hist[x] = static_cast<float>(sum);
    }
    // Column 0 (disparity ~0: depth beyond any floor) does not vote.
    for (int x = std::max(lo, 1); x <= hi; ++x) {
      if (hist[x] >= min_count)
        cells.push_back({static_cast<float>(v), static_cast<float>(x), hist[x]});
    }
    // Only the counters this row touched go back to zero.
    for (int l = 0; l < kLanes; ++l) {
      std::fill_n(lanes.begin() + l * stride + lo, hi - lo + 1, 0);
      lanes[l * stride + bins] = 0;
    }
  }
  Line line = HoughGroundLine(cells, depth.rows, bins, options);
  if (!line.found) {
    MarkFailed(depth, Status::kNoGroundFound, "no ground line in the Hough angle range", &result);
    return result;
  }
  result.hough_angle_deg = line.angle_deg;
  int support = 0;
  const double rms_bins = RefineLine(cells, depth.rows, options, &line, &support);
  // A wall or a single row also has a strongest Hough cell; it is no ground line.
  const double refined_deg = std::atan(-line.slope) / kRadPerDeg;
  if (refined_deg < options.min_angle_deg - options.angle_step_deg ||
      refined_deg > options.max_angle_deg + options.angle_step_deg) {
    MarkFailed(depth, Status::kNoGroundFound,
               "the fitted ground line left the Hough angle range (" + std::to_string(refined_deg) +
                   " deg)",
               &result);
    return result;
  }
  if (support < options.min_line_rows) {
    MarkFailed(depth, Status::kNoGroundFound,
               "the ground line is supported by " + std::to_string(support) + " rows only",
               &result);
    return result;
  }
  result.fit_rms = rms_bins * result.bin_width_px;
  result.reliable = result.fit_rms <= options.reliable_rms_px;
  result.slope_px = line.slope * result.bin_width_px;
  result.intercept_px = line.intercept * result.bin_width_px;

  if (options.threshold.SelfCalibrated()) {
    result.spread = EstimateGroundSpread(
        depth,
        [&](int, int v) {
          const double d = result.slope_px * v + result.intercept_px;
          return d > 0 ? fb / d : 0.0;
        },
        options.threshold, intrinsics.fx);
  }
  const bool constant = options.threshold.mode == ThresholdMode::kConstant;
  const float inf = std::numeric_limits<float>::infinity();
  if (constant) {
    // The band is in disparity: residual d(v) - f b / z, negative for what is closer than the
    // ground; at or above the horizon (d <= 0) nothing is ground.
    result.residual.create(depth.rows, depth.cols);
    const float fb_f = static_cast<float>(fb);
    for (int v = 0; v < depth.rows; ++v) {
      const double d = result.slope_px * v + result.intercept_px;
      const float d_f = static_cast<float>(d);
      const float* __restrict z = depth.ptr<float>(v);
      float* __restrict e = result.residual.ptr<float>(v);
      for (int u = 0; u < depth.cols; ++u) e[u] = d > 0 ? d_f - fb_f / z[u] : -inf;
    }
    LabelsFromResidual(result.residual, depth, options.threshold.constant, &result.labels);
    return result;
  }
  // Per row: depth bounds of the ground band around z = f b / d(v).
  const BandForm form = options.threshold.Form(intrinsics.fx, &result.spread);
  std::vector<float> lo(depth.rows), hi(depth.rows);
  for (int v = 0; v < depth.rows; ++v) {
    const double d = result.slope_px * v + result.intercept_px;
    if (d <= 0) {  // at or above the horizon no depth is ground
      lo[v] = inf;
      hi[v] = inf;
      continue;
    }
    const double zg = fb / d, band = form.At(zg);
    lo[v] = static_cast<float>(zg - band);
    hi[v] = static_cast<float>(zg + band);
  }
  ClassifyByRowBounds(depth, lo, hi, &result.labels);
  return result;
}

}  // namespace floorbench
