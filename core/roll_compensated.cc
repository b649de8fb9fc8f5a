#include "core/roll_compensated.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <stdexcept>

#include "core/vectorise.h"

namespace floorbench {
namespace {

// Depth bin of every pixel, kNoBin where invalid, so scoring an angle reads one uint16 a sample.
constexpr std::uint16_t kNoBin = 0xFFFF;

// Depth bins of every `decimation`-th pixel; (cx, cy) is the principal point in grid pixels.
struct BinGrid {
  cv::Mat_<std::uint16_t> bins;
  double cx = 0, cy = 0;
  int decimation = 1;
};

// One rotated row's samples: `count` pixels from (u, v), half a pixel added so truncation rounds,
// in steps of (du, dv).
struct RowWalk {
  int count = 0, first = 0;  // first: where its bins start in the gathered array
  float u = 0, v = 0;
};

// The bins along two rows, walked in one loop: each walk is a chain of dependent float adds, which
// alone would bound the loop by their latency.
void GatherRowPair(const std::uint16_t* data, int cols, int last_row, float du, float dv,
                   const RowWalk& a, const RowWalk& b, std::uint16_t* out) {
  const auto at = [&](float u, float v) {
    const int row = std::min(static_cast<int>(v), last_row);
    return data[row * cols + std::min(static_cast<int>(u), cols - 1)];
  };
  float ua = a.u, va = a.v, ub = b.u, vb = b.v;
  const int both = std::min(a.count, b.count);
  int i = 0;
  for (; i < both; ++i, ua += du, va += dv, ub += du, vb += dv) {
    out[a.first + i] = at(ua, va);
    out[b.first + i] = at(ub, vb);
  }
  for (int j = i; j < a.count; ++j, ua += du, va += dv) out[a.first + j] = at(ua, va);
  for (int j = i; j < b.count; ++j, ub += du, vb += dv) out[b.first + j] = at(ub, vb);
}

// counts: kNoBin + 1 zeros, left zero.
double ScoreAngle(const BinGrid& grid, double theta, int stride_px,
                  std::vector<std::uint16_t>& counts) {
  const cv::Mat_<std::uint16_t>& bins = grid.bins;
  const int stride = std::max(1, stride_px / grid.decimation);
  const double s = std::sin(theta), c = std::cos(theta);
  const double half = FarthestCornerDistance(grid.cx, grid.cy, bins.cols, bins.rows) + 1;
  const float du = static_cast<float>(c * stride), dv = static_cast<float>(-s * stride);
  std::vector<RowWalk> walks;
  int total = 0;
  for (double vr = -half; vr <= half; vr += stride) {
    // Rotated row vr: pixel offsets (x, y) = (c t + s vr, -s t + c vr) for t along the row.
    double t0, t1;
    if (!RotatedRowSpan(vr, s, c, grid.cx, grid.cy, bins.cols, bins.rows, &t0, &t1)) continue;
    const double t_start = std::ceil(t0 / stride) * stride;
    if (t_start > t1) continue;
    RowWalk walk;
    walk.count = static_cast<int>(std::floor((t1 - t_start) / stride)) + 1;
    walk.first = total;
    // Offsets by half a pixel so truncation rounds; the clip keeps every sample inside.
    walk.u = static_cast<float>(c * t_start + s * vr + grid.cx + 0.5);
    walk.v = static_cast<float>(-s * t_start + c * vr + grid.cy + 0.5);
    walks.push_back(walk);
    total += walk.count;
  }
  // Every row's bins first, two rows a loop (no calls, so u and v stay in registers), ...
  std::vector<std::uint16_t> gathered_bins(total);
  std::uint16_t* const gathered_all = gathered_bins.data();
  const std::uint16_t* data = bins.ptr<std::uint16_t>(0);
  for (std::size_t r = 0; r < walks.size(); r += 2) {
    const RowWalk& b = r + 1 < walks.size() ? walks[r + 1] : RowWalk{};
    GatherRowPair(data, bins.cols, bins.rows - 1, du, dv, walks[r], b, gathered_all);
  }
  double score = 0;
  for (const RowWalk& walk : walks) {
    const int samples = walk.count;
    const std::uint16_t* const gathered = gathered_all + walk.first;
    // ... then counted without branches (bins change every sample or two on noisy depth, which
    // a branch mispredicts): every sample's bin incremented, the row's quarters interleaved so
    // that a run of one bin is not one chain of increments through memory; then every sample's
    // bin read and cleared, its first read seeing the full count. Invalid samples land in bin
    // kNoBin, unread.
    std::uint16_t* const hist = counts.data();
    const int quarter = samples / 4;
    for (int i = 0; i < quarter; ++i) {
      for (int k = 0; k < 4; ++k) ++hist[gathered[i + k * quarter]];
    }
    for (int i = 4 * quarter; i < samples; ++i) ++hist[gathered[i]];
    int peak = 0;
    for (int i = 0; i < samples; ++i) {
      const int bin = gathered[i];
      peak = std::max(peak, bin == kNoBin ? 0 : static_cast<int>(hist[bin]));
      hist[bin] = 0;
    }
    score += peak;
  }
  return score;
}

// The (band, bin) cell each point votes into at one angle: band = s x + c y + offset, truncated.
FLOORBENCH_KERNEL void VoteCells(const float* __restrict x, const float* __restrict y,
                                 const std::uint32_t* __restrict bin, int n, float s, float c,
                                 float offset, int bins, std::uint32_t* __restrict cell) {
  for (int i = 0; i < n; ++i) {
    const int band = static_cast<int>(s * x[i] + c * y[i] + offset);
    cell[i] = static_cast<std::uint32_t>(band) * static_cast<std::uint32_t>(bins) + bin[i];
  }
}

// The largest count of a band's histogram (a kernel, so that the reduction vectorises).
FLOORBENCH_KERNEL int RowPeak(const std::uint16_t* __restrict row, int n) {
  std::uint16_t peak = 0;
  for (int i = 0; i < n; ++i) peak = row[i] > peak ? row[i] : peak;
  return peak;
}

// Scores every angle at once from a sparse point set: each point votes into the (rotated band,
// depth bin) cell it falls in, bands `stride` pixels tall. Cheaper than sampling rotated rows, and
// good enough to pick the best angle of the set; the refinement then samples 1-px rows.
std::vector<double> CoarseScores(const BinGrid& grid, const std::vector<double>& angles_rad,
                                 int stride_px, int bins) {
  struct Point {
    float x, y;
    std::uint16_t bin;
  };
  std::vector<Point> points;
  const int step = std::max(1, stride_px / grid.decimation);
  for (int v = 0; v < grid.bins.rows; v += step) {
    for (int u = 0; u < grid.bins.cols; u += step) {
      const std::uint16_t bin = grid.bins(v, u);
      if (bin != kNoBin) {
        points.push_back({static_cast<float>((u - grid.cx) * grid.decimation),
                          static_cast<float>((v - grid.cy) * grid.decimation), bin});
      }
    }
  }
  // Neighbours in raster order mostly vote into one cell: the order interleaves four quarters of
  // the image, so that consecutive votes do not wait on each other's increment through memory.
  std::vector<Point> order(points.size());
  const std::size_t quarter = (points.size() + 3) / 4;
  for (std::size_t i = 0, j = 0; i < quarter; ++i) {
    for (std::size_t k = i; k < points.size(); k += quarter) order[j++] = points[k];
  }
  points.swap(order);
  const double half =
      FarthestCornerDistance(grid.cx, grid.cy, grid.bins.cols, grid.bins.rows) * grid.decimation +
      grid.decimation + 1;
  const int bands = static_cast<int>(2 * half / stride_px) + 2;
  std::vector<std::uint16_t> table(static_cast<size_t>(bands) * bins);
  std::vector<float> xs(points.size()), ys(points.size());
  std::vector<std::uint32_t> cell(points.size()), bin_of(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    xs[i] = points[i].x, ys[i] = points[i].y, bin_of[i] = points[i].bin;
  }
  const int n = static_cast<int>(points.size());
  std::vector<double> scores;
  for (double theta : angles_rad) {
    std::fill(table.begin(), table.end(), 0);
    const float s = static_cast<float>(std::sin(theta) / stride_px);
    const float c = static_cast<float>(std::cos(theta) / stride_px);
    const float offset = static_cast<float>(half / stride_px);
    VoteCells(xs.data(), ys.data(), bin_of.data(), n, s, c, offset, bins, cell.data());
    for (int i = 0; i < n; ++i) ++table[cell[i]];
    double score = 0;
    for (int b = 0; b < bands; ++b) score += RowPeak(&table[static_cast<size_t>(b) * bins], bins);
    scores.push_back(score);
  }
  return scores;
}

// Each rotated row's maximum depth and valid count: pixel (u, v) is in rotated row
// cy + c (v - cy) + s (u - cx) - offset, rounded. Sixteen pixels at a time: a chunk spans 1 + 16
// |s| rotated rows, each of which takes the chunk's lanes in it into a 16-lane accumulator of its
// own, so there is no branch a pixel and no horizontal reduction until the end. Max and count are
// exact in any order.
void RotatedEnvelope(const DepthImage& depth, const CameraIntrinsics& k, int offset, double c,
                     double s, std::vector<float>* value, std::vector<int>* valid) {
  using Floats = float __attribute__((vector_size(64)));
  using Ints = int __attribute__((vector_size(64)));
  using Doubles = double __attribute__((vector_size(64)));
  using Ints8 = int __attribute__((vector_size(32)));
  constexpr int kLanes = 16;
  const int rows = static_cast<int>(value->size()), cols = depth.cols;
  std::vector<Floats> max(rows, Floats{});
  std::vector<Ints> count(rows, Ints{});
  const Doubles lane = {0, 1, 2, 3, 4, 5, 6, 7};
  for (int v = 0; v < depth.rows; ++v) {
    const float* z = depth.ptr<float>(v);
    const double row_base = k.cy + c * (v - k.cy) - s * k.cx - offset + 0.5;
    int u = 0;
    for (; u + kLanes <= cols; u += kLanes) {
      Floats chunk;
      std::memcpy(&chunk, z + u, sizeof(chunk));
      const Ints ok = chunk > 0.f;  // -1 where valid
      const Floats masked = ok ? chunk : 0.f;
      const Doubles lo = row_base + s * (lane + u), hi = row_base + s * (lane + (u + 8));
      const Ints8 i_lo = __builtin_convertvector(lo, Ints8);
      const Ints8 i_hi = __builtin_convertvector(hi, Ints8);
      Ints index;
      std::memcpy(&index, &i_lo, sizeof(i_lo));
      std::memcpy(reinterpret_cast<char*>(&index) + sizeof(i_lo), &i_hi, sizeof(i_hi));
      const int first = std::min(index[0], index[kLanes - 1]);
      const int last = std::max(index[0], index[kLanes - 1]);
      for (int k = first; k <= last; ++k) {
        const Ints in = index == k;
        max[k] = in ? (masked > max[k] ? masked : max[k]) : max[k];
        count[k] -= in & ok;
      }
    }
    for (; u < cols; ++u) {
      const int k = static_cast<int>(row_base + s * u);
      const float value_u = z[u] > 0.f ? z[u] : 0.f;
      max[k][0] = value_u > max[k][0] ? value_u : max[k][0];
      count[k][0] += z[u] > 0.f;
    }
  }
  for (int k = 0; k < rows; ++k) {
    float m = 0.f;
    int n = 0;
    for (int l = 0; l < kLanes; ++l) {
      m = max[k][l] > m ? max[k][l] : m;
      n += count[k][l];
    }
    (*value)[k] = m;
    (*valid)[k] = n;
  }
}

}  // namespace

void RollCompensatedOptions::Check() const {
  pitch.Check();
  CheckFields(*this);
  if (!(max_angle_deg >= min_angle_deg)) {
    throw OptionError("max_angle_deg", "must be >= min_angle_deg");
  }
  if (coarse_stride_px < search_stride_px) {
    throw OptionError("coarse_stride_px", "must be >= search_stride_px");
  }
}

RollSearch SearchRoll(const DepthImage& depth, const CameraIntrinsics& intrinsics,
                      const RollCompensatedOptions& options) {
  options.Check();
  RollSearch search;
  // Scoring samples every few pixels, so a grid decimated by 2 loses nothing and fits in cache.
  BinGrid grid;
  grid.decimation = options.search_stride_px % 2 == 0 ? 2 : 1;
  grid.cx = intrinsics.cx / grid.decimation;
  grid.cy = intrinsics.cy / grid.decimation;
  const int grid_rows = (depth.rows + grid.decimation - 1) / grid.decimation;
  const int grid_cols = (depth.cols + grid.decimation - 1) / grid.decimation;
  // Bins count from 0 m, so bin edges do not move with the frame's nearest reading. Clamped in
  // floating point: one huge or infinite reading must not overflow the cast.
  const float inv_bin = static_cast<float>(1.0 / options.histogram_bin_m);
  constexpr float kTopBin = 65001.f;
  int top = 0;  // the highest bin; one loop without branches takes it with the bins (vectorised)
  grid.bins.create(grid_rows, grid_cols);
  for (int v = 0; v < grid_rows; ++v) {
    const float* z = depth.ptr<float>(v * grid.decimation);
    std::uint16_t* out = grid.bins.ptr<std::uint16_t>(v);
    for (int u = 0; u < grid_cols; ++u) {
      const float value = z[u * grid.decimation];
      const bool valid = value > 0.f;
      const auto bin = static_cast<std::uint16_t>(valid ? std::min(value * inv_bin, kTopBin) : 0.f);
      out[u] = valid ? bin : kNoBin;
      top = std::max(top, static_cast<int>(bin));
    }
  }
  const int bins = std::min(top, 65000) + 2;
  std::vector<std::uint16_t> counts(kNoBin + 1, 0);
  const int steps =
      static_cast<int>(std::floor(
          (options.max_angle_deg - options.min_angle_deg) / options.angle_step_deg + 1e-9)) +
      1;
  std::vector<double> radians;
  for (int i = 0; i < steps; ++i) {
    search.angles_deg.push_back(options.min_angle_deg + i * options.angle_step_deg);
    radians.push_back(search.angles_deg.back() * kRadPerDeg);
  }
  search.scores = CoarseScores(grid, radians, options.coarse_stride_px, bins);
  const int best = static_cast<int>(std::max_element(search.scores.begin(), search.scores.end()) -
                                    search.scores.begin());
  search.best_deg = search.angles_deg[best];
  if (!options.refine) return search;
  // A 1-degree residual roll moves the far image corners by 5 px of row, which is centimetres of
  // depth: so the best angle is refined on a grid of a quarter step over its two neighbours.
  const double fine_step = options.angle_step_deg / 4;
  constexpr int kFine = 5;  // the coarse winner is within half a step of the peak
  std::vector<double> fine(kFine);
  int fi = kFine / 2;
  for (int i = 0; i < kFine; ++i) {
    const double deg = search.best_deg + (i - kFine / 2) * fine_step;
    // The refinement stays inside the user's angle range.
    const bool inside = deg >= options.min_angle_deg - 1e-9 && deg <= options.max_angle_deg + 1e-9;
    fine[i] = inside ? ScoreAngle(grid, deg * kRadPerDeg, options.search_stride_px, counts) : -1.0;
    if (fine[i] > fine[fi]) fi = i;
  }
  double fine_best = search.best_deg + (fi - kFine / 2) * fine_step;
  if (fi > 0 && fi < kFine - 1) {
    const double curvature = fine[fi - 1] - 2 * fine[fi] + fine[fi + 1];
    if (curvature < 0) {
      fine_best +=
          std::clamp(0.5 * (fine[fi - 1] - fine[fi + 1]) / curvature, -0.5, 0.5) * fine_step;
    }
  }
  search.best_deg = std::clamp(fine_best, options.min_angle_deg, options.max_angle_deg);
  return search;
}

CurveDetectionResult DetectRollCompensated(const DepthImage& depth,
                                           const CameraIntrinsics& intrinsics,
                                           const RollCompensatedOptions& options) {
  options.Check();
  CurveDetectionResult result;
  const RollSearch search = SearchRoll(depth, intrinsics, options);
  result.roll_deg = search.best_deg;
  const double s = std::sin(search.best_deg * kRadPerDeg),
               c = std::cos(search.best_deg * kRadPerDeg);

  // Rotated rows cy + s x + c y, as integers from row_offset; the envelope is their maximum depth.
  const double half =
      FarthestCornerDistance(intrinsics.cx, intrinsics.cy, depth.cols, depth.rows) + 2;
  Envelope envelope;
  envelope.row_offset = static_cast<int>(std::floor(intrinsics.cy - half));
  const int rows = static_cast<int>(2 * half) + 2;
  envelope.value.assign(rows, 0.f);
  std::vector<int> valid(rows, 0);
  const int cols = depth.cols;
  RotatedEnvelope(depth, intrinsics, envelope.row_offset, c, s, &envelope.value, &valid);
  if (std::all_of(valid.begin(), valid.end(), [](int n) { return n == 0; })) {
    MarkFailed(depth, Status::kNoValidDepth, "the frame has no valid depth", &result);
    result.roll_deg = 0;
    return result;
  }
  for (int i = 0; i < rows; ++i) {
    if (valid[i] < options.pitch.min_valid_per_row) envelope.value[i] = 0.f;
  }
  AdoptEnvelopeFit(FitEnvelope(envelope, options.pitch), options.pitch, depth, &result);
  if (!result.ok()) return result;
  if (options.pitch.refit_on_ground) {
    RefitOnGround(depth, intrinsics, search.best_deg, options.pitch, &result);
  }

  // Ground depth tabulated every quarter rotated row, read by linear interpolation (a relative
  // error of 1e-6 of the double exponential): for the band's spread and for the bounds.
  constexpr int kSub = 4;
  std::vector<float> ground(rows * kSub);
  for (int j = 0; j < rows * kSub; ++j) {
    ground[j] =
        static_cast<float>(result.curve(envelope.row_offset + static_cast<double>(j) / kSub));
  }
  auto lookup = [&](const std::vector<float>& table, double x) {
    const int k = std::clamp(static_cast<int>(x), 0, static_cast<int>(table.size()) - 2);
    const float f = static_cast<float>(x - k);
    return table[k] + f * (table[k + 1] - table[k]);
  };
  if (options.pitch.threshold.SelfCalibrated()) {
    // Rotated row cy + c (v - cy) + s (u - cx) of pixel (u, v), as the tables below index it.
    const double first = result.first_row, last = result.last_row;
    result.spread = EstimateGroundSpread(
        depth,
        [&](int u, int v) {
          const double row = intrinsics.cy + c * (v - intrinsics.cy) + s * (u - intrinsics.cx);
          return row >= first && row <= last
                     ? static_cast<double>(lookup(ground, kSub * (row - envelope.row_offset)))
                     : 0.0;
        },
        options.pitch.threshold, intrinsics.fy);
  }
  // With a constant band the residual z - z_g is what is banded, afterwards.
  const bool constant = options.pitch.threshold.mode == ThresholdMode::kConstant;
  const BandForm band = options.pitch.threshold.Form(intrinsics.fy, &result.spread);
  // Along an image row the rotated row, so the ground depth and the bounds, vary smoothly: they
  // are taken at the row's knots and interpolated between.
  const int knots = RowKnots(cols);
  std::vector<float> knot_ground(knots), knot_lo(knots), knot_hi(knots);
  std::vector<float> row_lo(cols), row_hi(cols);
  result.labels.create(depth.rows, depth.cols);
  if (constant) result.residual.create(depth.rows, depth.cols);
  for (int v = 0; v < depth.rows; ++v) {
    const double base =
        kSub * (intrinsics.cy + c * (v - intrinsics.cy) - s * intrinsics.cx - envelope.row_offset);
    for (int j = 0; j < knots; ++j) {
      knot_ground[j] = lookup(ground, base + kSub * s * RowKnotColumn(j, cols));
    }
    const float* __restrict z = depth.ptr<float>(v);
    if (constant) {
      InterpolateRowKnots(knot_ground.data(), cols, row_lo.data());
      float* __restrict e = result.residual.ptr<float>(v);
      const float* __restrict g = row_lo.data();
      for (int u = 0; u < cols; ++u) e[u] = z[u] - g[u];
      continue;
    }
    for (int j = 0; j < knots; ++j) {
      const float w = band.At(knot_ground[j]);
      knot_lo[j] = knot_ground[j] - w;
      knot_hi[j] = knot_ground[j] + w;
    }
    InterpolateRowKnots(knot_lo.data(), cols, row_lo.data());
    InterpolateRowKnots(knot_hi.data(), cols, row_hi.data());
    std::uint8_t* __restrict out = result.labels.ptr<std::uint8_t>(v);
    const float* __restrict l = row_lo.data();
    const float* __restrict h = row_hi.data();
    for (int u = 0; u < cols; ++u) {
      const float value = z[u];
      out[u] = static_cast<std::uint8_t>((value > 0.f) * (1 + (value < l[u]) + 2 * (value > h[u])));
    }
  }
  if (constant) {
    LabelsFromResidual(result.residual, depth, options.pitch.threshold.constant, &result.labels);
  }
  return result;
}

}  // namespace floorbench
