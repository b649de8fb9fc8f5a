#include "core/ground_spread.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "core/vectorise.h"

namespace floorbench {
namespace {

constexpr double kMadToSigma = 1.4826;  // a Gaussian's sigma over its median absolute deviation
const double kSqrt12 = std::sqrt(12.0);

// Sum of squares of the x <= gate, and their count, in eight double lanes, one vector register
// (GCC/Clang vector extensions: GCC 12 does not vectorise the lane loop itself): one accumulator
// would be a chain of dependent adds, four cycles each. Counted in double too, which is exact.
void GatedSquares(const float* x, int n, float gate, double* sum, int* count) {
  using Floats = float __attribute__((vector_size(32)));
  using Doubles = double __attribute__((vector_size(64)));
  constexpr int kLanes = 8;
  Doubles s = {}, c = {};
  const Doubles g = Doubles{} + static_cast<double>(gate);  // x <= gate in float iff in double
  int i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    Floats chunk;
    std::memcpy(&chunk, x + i, sizeof(chunk));
    const Doubles v = __builtin_convertvector(chunk, Doubles);
    const Doubles in = -__builtin_convertvector(v <= g, Doubles);  // true is -1
    s += v * v * in;
    c += in;
  }
  double total = 0;
  int kept = 0;
  for (; i < n; ++i) {
    if (x[i] <= gate) total += static_cast<double>(x[i]) * x[i], ++kept;
  }
  for (int k = 0; k < kLanes; ++k) total += s[k], kept += static_cast<int>(c[k]);
  *sum = total;
  *count = kept;
}

// The scale of |residuals| r: the median absolute deviation first, which ignores outliers but
// reads low on quantized depth (most residuals sit on one level), then three times the RMS of
// those within 4 sigma, which averages over the levels; never below `floor`.
double RobustScale(float* r, int size, double floor) {
  std::nth_element(r, r + size / 2, r + size);
  double sigma = std::max(kMadToSigma * r[size / 2], floor);
  for (int pass = 0; pass < 3; ++pass) {
    // The largest float not above the gate: for a float x, x <= it exactly when x <= gate.
    const double gate = 4 * sigma;
    float gate_f = static_cast<float>(gate);
    if (static_cast<double>(gate_f) > gate) gate_f = std::nextafter(gate_f, -1.f);
    double sum = 0;
    int n = 0;
    GatedSquares(r, size, gate_f, &sum, &n);
    // A Gaussian cut at 4 sigma keeps 99.89 % of its variance.
    sigma = std::max(std::sqrt(sum / std::max(n, 1) / 0.99893), floor);
  }
  return sigma;
}

// One bin's samples, contiguous: their |residual| and ground depth.
SpreadBin ScoreBin(float* abs_r, const float* z, int count, double quantization) {
  double lanes[4] = {};  // four sums: one would be a chain of dependent adds
  int k = 0;
  for (; k + 4 <= count; k += 4) {
    for (int l = 0; l < 4; ++l) lanes[l] += z[k + l];
  }
  double z_sum = (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
  for (; k < count; ++k) z_sum += z[k];
  SpreadBin bin;
  bin.count = count;
  bin.z_m = z_sum / count;
  bin.sigma_m = RobustScale(abs_r, count, quantization * bin.z_m * bin.z_m / kSqrt12);
  return bin;
}

// One past the last of the run of bins[i]'s value that starts at i; 16 at a time while it lasts.
FLOORBENCH_KERNEL std::size_t RunEnd(const std::uint32_t* __restrict bins, std::size_t i,
                                     std::size_t n) {
  const std::uint32_t b = bins[i];
  std::size_t e = i + 1;
  for (; e + 16 <= n; e += 16) {
    std::uint32_t differ = 0;
    for (int k = 0; k < 16; ++k) differ |= bins[e + k] ^ b;
    if (differ != 0) break;
  }
  while (e < n && bins[e] == b) ++e;
  return e;
}

// A run of samples into the per-bin arrays: |residual| and ground depth.
FLOORBENCH_KERNEL void SplitSamples(const GroundResidual* __restrict samples, std::uint32_t count,
                                    float* __restrict abs_r, float* __restrict z) {
  for (std::uint32_t t = 0; t < count; ++t) {
    abs_r[t] = std::abs(samples[t].residual_m);
    z[t] = samples[t].z_ground_m;
  }
}

// Robust scale per depth bin of the samples, each bin's in sample order. Bins below kDenseBins
// (1 km at 0.25 m) are counting-sorted into one array; the few samples beyond, a plane's far end
// near the horizon, are sorted by bin after them, so that no pass runs over empty bins. Ground
// depths kMaxBins bins or more away are left out. Neighbouring samples mostly share a bin (a row of
// a curve detector's all do), so the sort counts and moves runs of one bin: a count per sample
// would be a chain of increments through one memory cell.
std::vector<SpreadBin> BinSpread(const std::vector<GroundResidual>& samples,
                                 const ThresholdOptions& options, double quantization, int* kept) {
  constexpr std::uint32_t kMaxBins = 1 << 16, kDenseBins = 4096, kNone = ~0u;
  const std::size_t n = samples.size();
  std::vector<std::uint32_t> bin_of(n);
  // Bins first, in a loop of their own without branches (vectorised), then counted.
  const double bin_m = options.bin_m;
  for (std::size_t i = 0; i < n; ++i) {
    const double q = samples[i].z_ground_m / bin_m;
    const bool in = q >= 0 && q < kMaxBins;
    const std::uint32_t bin = static_cast<std::uint32_t>(in ? q : 0.0);
    bin_of[i] = in ? bin : kNone;
  }
  struct Run {
    std::uint32_t bin, first, count;
  };
  std::vector<Run> runs;
  for (std::size_t i = 0; i < n;) {
    const std::size_t e = RunEnd(bin_of.data(), i, n);
    runs.push_back({bin_of[i], static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(e - i)});
    i = e;
  }
  std::uint32_t top = 0;  // one past the highest dense bin
  std::vector<std::uint32_t> far;
  for (const Run& run : runs) {
    if (run.bin < kDenseBins) {
      top = std::max(top, run.bin + 1);
    } else if (run.bin != kNone) {
      for (std::uint32_t i = run.first; i < run.first + run.count; ++i) far.push_back(i);
    }
  }
  std::stable_sort(far.begin(), far.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return bin_of[a] < bin_of[b]; });
  std::vector<int> start(top + 1, 0);
  for (const Run& run : runs) {
    if (run.bin < kDenseBins) start[run.bin + 1] += static_cast<int>(run.count);
  }
  for (std::size_t b = 1; b < start.size(); ++b) start[b] += start[b - 1];
  const int dense = start.back();
  *kept = dense + static_cast<int>(far.size());
  std::vector<float> abs_r(*kept), z(*kept);
  std::vector<int> next(start);
  for (const Run& run : runs) {
    if (run.bin >= kDenseBins) continue;
    const int k = next[run.bin];
    next[run.bin] += static_cast<int>(run.count);
    SplitSamples(samples.data() + run.first, run.count, abs_r.data() + k, z.data() + k);
  }
  for (std::size_t j = 0; j < far.size(); ++j) {
    abs_r[dense + j] = std::abs(samples[far[j]].residual_m);
    z[dense + j] = samples[far[j]].z_ground_m;
  }
  std::vector<SpreadBin> bins;
  const auto add = [&](int first, int count) {
    if (count >= options.min_bin_samples) {
      bins.push_back(ScoreBin(abs_r.data() + first, z.data() + first, count, quantization));
    }
  };
  for (std::size_t b = 0; b + 1 < start.size(); ++b) add(start[b], start[b + 1] - start[b]);
  for (std::size_t j = 0; j < far.size();) {
    std::size_t e = j + 1;
    while (e < far.size() && bin_of[far[e]] == bin_of[far[j]]) ++e;
    add(dense + static_cast<int>(j), static_cast<int>(e - j));
    j = e;
  }
  return bins;
}

// Non-negative weighted least squares of sigma^2 = A + B z^2 + C z^4 over the bins, by trying
// every subset of the terms: with three unknowns that is exact and needs no solver. Weights make
// it a fit of relative error, so near bins (small sigma) count as much as far ones. Among equal
// fits the subset listed first wins: the sensor's own z^2 form, then with a constant, ...
std::array<double, 3> FitCoefficients(const std::vector<SpreadBin>& bins) {
  static const std::vector<std::vector<int>> kSubsets = {{2}, {0, 2}, {1, 2}, {0, 1, 2},
                                                         {1}, {0, 1}, {0}};
  std::array<double, 3> best = {0, 0, 0};
  double best_cost = std::numeric_limits<double>::infinity();
  for (const std::vector<int>& terms : kSubsets) {
    const int n = static_cast<int>(terms.size());
    if (n > static_cast<int>(bins.size())) continue;
    Eigen::MatrixXd a(bins.size(), n);
    Eigen::VectorXd y(bins.size());
    for (std::size_t i = 0; i < bins.size(); ++i) {
      const double s2 = bins[i].sigma_m * bins[i].sigma_m;
      const double w = std::sqrt(bins[i].count) / s2;
      for (int j = 0; j < n; ++j) a(i, j) = w * std::pow(bins[i].z_m, 2 * terms[j]);
      y[i] = w * s2;
    }
    const Eigen::VectorXd x = a.colPivHouseholderQr().solve(y);
    if ((x.array() < 0).any() || !x.allFinite()) continue;
    const double cost = (a * x - y).squaredNorm();
    if (cost < best_cost * (1 - 1e-9) - 1e-15) {
      best_cost = cost;
      best = {0, 0, 0};
      for (int j = 0; j < n; ++j) best[terms[j]] = x[j];
    }
  }
  return best;
}

// One row's samples against one ground depth zg and its gate: each written, and kept by advancing
// the count (the gate is one number here, so no store waits on a division). Eight at a time in
// vector registers (GCC/Clang vector extensions), so that only the stores and the count stay
// scalar.
FLOORBENCH_KERNEL int SampleRow(const float* __restrict z, int first, int cols, int stride,
                                double zg, double gate, GroundResidual* __restrict out) {
  using Floats = float __attribute__((vector_size(32)));
  using Doubles = double __attribute__((vector_size(64)));
  using Masks = std::int64_t __attribute__((vector_size(64)));
  constexpr int kLanes = 8;
  const float zg_f = static_cast<float>(zg);
  int n = 0, u = first;
  for (; u + (kLanes - 1) * stride < cols; u += kLanes * stride) {
    Floats zs;
    for (int l = 0; l < kLanes; ++l) zs[l] = z[u + l * stride];
    const Doubles r = __builtin_convertvector(zs, Doubles) - zg;
    const Masks near = (r <= gate) & (r >= -gate);  // |r| <= gate; false for NaN
    const Masks keep = near & __builtin_convertvector(zs > 0.f, Masks);
    const Floats r_f = __builtin_convertvector(r, Floats);
    for (int l = 0; l < kLanes; ++l) {
      out[n] = {zg_f, r_f[l]};
      n += static_cast<int>(keep[l] & 1);
    }
  }
  for (; u < cols; u += stride) {
    const double r = z[u] - zg;
    const bool keep = (z[u] > 0.f) & (std::abs(r) <= gate);
    out[n] = {zg_f, static_cast<float>(r)};
    n += keep;
  }
  return n;
}

}  // namespace

int CompactSamples(const GroundResidual* samples, const std::uint8_t* keep, int count,
                   GroundResidual* out) {
  int n = 0;
  for (int i = 0; i < count; ++i) {
    out[n] = samples[i];
    n += keep[i];
  }
  return n;
}

GroundSpread EstimateGroundSpreadByRow(const DepthImage& depth,
                                       const std::vector<float>& ground_by_row, int first_row,
                                       int last_row, const ThresholdOptions& options,
                                       double focal_px) {
  const int stride = options.sample_stride_px;
  std::vector<GroundResidual> samples(static_cast<std::size_t>((depth.rows + stride - 1) / stride) *
                                      ((depth.cols + stride - 1) / stride));
  std::size_t n = 0;
  for (int v = stride / 2; v < depth.rows; v += stride) {
    const double zg = v >= first_row && v <= last_row ? ground_by_row[v] : 0.f;
    if (!(zg > 0)) continue;
    n += SampleRow(depth.ptr<float>(v), stride / 2, depth.cols, stride, zg,
                   InitialSpreadGate(zg, options, focal_px), samples.data() + n);
  }
  samples.resize(n);
  return FitGroundSpread(std::move(samples), options, focal_px);
}

double GroundSpread::FormSigma(double z_m) const {
  const double z2 = z_m * z_m;
  return std::sqrt(s0_m * s0_m + s1 * s1 * z2 + s2_per_m * s2_per_m * z2 * z2);
}

double GroundSpread::Sigma(double z_m) const {
  return std::max(FormSigma(z_m), quantization_per_m * z_m * z_m / kSqrt12);
}

GroundSpread FitGroundSpread(std::vector<GroundResidual> samples, const ThresholdOptions& options,
                             double focal_px) {
  GroundSpread spread;
  spread.quantization_per_m = options.sensor.QuantizationStep(1.0, focal_px);
  const double q = spread.quantization_per_m;
  int kept = 0;
  std::vector<SpreadBin> bins = BinSpread(samples, options, q, &kept);
  if (bins.empty()) return spread;
  const std::array<double, 3> c = FitCoefficients(bins);
  spread.s0_m = std::sqrt(c[0]);
  spread.s1 = std::sqrt(c[1]);
  spread.s2_per_m = std::sqrt(c[2]);
  spread.fitted = true;
  spread.bins = std::move(bins);
  spread.samples = kept;
  return spread;
}

}  // namespace floorbench
