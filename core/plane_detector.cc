#include "core/plane_detector.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "core/depth_io.h"

namespace floorbench {
namespace {

struct Sample {
  float u, v, w;  // w = 1 / z
};

bool Plausible(const GroundPlane& p, const PlaneOptions& o) {
  return std::isfinite(p.height_m) && p.height_m >= o.min_height_m &&
         p.height_m <= o.max_height_m && p.pitch_deg >= o.min_pitch_deg &&
         p.pitch_deg <= o.max_pitch_deg && std::abs(p.roll_deg) <= o.max_abs_roll_deg;
}

// Least squares of w = alpha u + beta v + gamma over the samples within tol of `model`.
bool Refit(const std::vector<Sample>& samples, double tol, Eigen::Vector3d* model, int* inliers) {
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  int n = 0;
  for (const Sample& s : samples) {
    const double r = (*model)[0] * s.u + (*model)[1] * s.v + (*model)[2] - s.w;
    if (std::abs(r) > tol) continue;
    const Eigen::Vector3d x(s.u, s.v, 1.0);
    ata.noalias() += x * x.transpose();
    atb.noalias() += x * s.w;
    ++n;
  }
  *inliers = n;
  if (n < 3) return false;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(ata);
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-14)) return false;
  *model = ldlt.solve(atb);
  return model->allFinite();
}

double InlierRms(const std::vector<Sample>& samples, const Eigen::Vector3d& m, double tol) {
  double se = 0;
  int n = 0;
  for (const Sample& s : samples) {
    const double r = m[0] * s.u + m[1] * s.v + m[2] - s.w;
    if (std::abs(r) <= tol) se += r * r, ++n;
  }
  return n > 0 ? std::sqrt(se / n) : 0.0;
}

int CountInliers(const std::vector<Sample>& samples, const Eigen::Vector3d& m, double tol) {
  int n = 0;
  const float a = static_cast<float>(m[0]), b = static_cast<float>(m[1]),
              c = static_cast<float>(m[2]), t = static_cast<float>(tol);
  for (const Sample& s : samples) n += std::abs(a * s.u + b * s.v + c - s.w) <= t;
  return n;
}

}  // namespace

GroundPlane GroundPlane::FromInverseDepth(double alpha, double beta, double gamma,
                                          const CameraIntrinsics& k) {
  GroundPlane p;
  p.alpha = alpha;
  p.beta = beta;
  p.gamma = gamma;
  // 1/z = -(n . ray) / h with ray = ((u - cx)/fx, (v - cy)/fy, 1) and |n| = 1.
  const Eigen::Vector3d scaled(alpha * k.fx, beta * k.fy, gamma + alpha * k.cx + beta * k.cy);
  const double norm = scaled.norm();
  p.height_m = norm > 0 ? 1.0 / norm : INFINITY;
  p.up_in_camera = -scaled * p.height_m;
  p.pitch_deg = std::asin(std::clamp(-p.up_in_camera.z(), -1.0, 1.0)) * kDegPerRad;
  p.roll_deg = std::atan2(-p.up_in_camera.x(), -p.up_in_camera.y()) * kDegPerRad;
  return p;
}

GroundPlane GroundPlane::FromPose(double height_m, double pitch_deg, double roll_deg,
                                  const CameraIntrinsics& k) {
  const double phi = pitch_deg / kDegPerRad, psi = roll_deg / kDegPerRad;
  const Eigen::Vector3d n(-std::sin(psi) * std::cos(phi), -std::cos(psi) * std::cos(phi),
                          -std::sin(phi));
  // Inverse depth -(n . ray)/h expanded in u and v.
  const double alpha = -n.x() / (height_m * k.fx), beta = -n.y() / (height_m * k.fy);
  const double gamma = -(n.z() - n.x() * k.cx / k.fx - n.y() * k.cy / k.fy) / height_m;
  return FromInverseDepth(alpha, beta, gamma, k);
}

void PlaneOptions::Check() const {
  CheckGroup("threshold", threshold);
  CheckFields(*this);
  if (!(max_height_m > min_height_m)) throw OptionError("max_height_m", "must be > min_height_m");
  if (!(max_pitch_deg > min_pitch_deg))
    throw OptionError("max_pitch_deg", "must be > min_pitch_deg");
}

PlaneDetectionResult DetectPlane(const DepthImage& depth, const CameraIntrinsics& k,
                                 const PlaneOptions& options) {
  options.Check();
  PlaneDetectionResult result;
  std::vector<Sample> samples;
  samples.reserve(depth.total() / (options.sample_stride_px * options.sample_stride_px) + 1);
  for (int v = options.sample_stride_px / 2; v < depth.rows; v += options.sample_stride_px) {
    for (int u = options.sample_stride_px / 2; u < depth.cols; u += options.sample_stride_px) {
      const float z = depth(v, u);
      if (z > 0.f) samples.push_back({static_cast<float>(u), static_cast<float>(v), 1.f / z});
    }
  }
  result.samples = static_cast<int>(samples.size());
  if (samples.empty() && CountValid(depth) == 0) {
    MarkFailed(depth, Status::kNoValidDepth, "the frame has no valid depth", &result);
    return result;
  }
  if (result.samples < options.min_inliers) {
    MarkFailed(depth, Status::kTooFewPoints,
               "only " + std::to_string(result.samples) + " valid samples for the plane fit",
               &result);
    return result;
  }
  const double fb = k.fx * options.threshold.sensor.baseline_m;
  const double tol = options.inlier_disparity_px / fb;  // in inverse metres
  std::mt19937 rng(options.seed);
  std::uniform_int_distribution<int> pick(0, result.samples - 1);
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  int best_count = 0;
  int needed = options.max_iterations;
  for (int it = 0; it < std::min(needed, options.max_iterations); ++it) {
    ++result.iterations;
    const Sample &a = samples[pick(rng)], &b = samples[pick(rng)], &c = samples[pick(rng)];
    Eigen::Matrix3d m;
    m << a.u, a.v, 1, b.u, b.v, 1, c.u, c.v, 1;
    // Nearly collinear triples give no plane worth scoring.
    if (std::abs(m.determinant()) < 1.0) continue;
    const Eigen::Vector3d model = m.partialPivLu().solve(Eigen::Vector3d(a.w, b.w, c.w));
    if (!model.allFinite() ||
        !Plausible(GroundPlane::FromInverseDepth(model[0], model[1], model[2], k), options)) {
      continue;
    }
    const int count = CountInliers(samples, model, tol);
    if (count <= best_count) continue;
    best_count = count;
    best = model;
    const double ratio = static_cast<double>(count) / result.samples;
    const double miss = std::clamp(1.0 - ratio * ratio * ratio, 1e-12, 1.0 - 1e-12);
    // In double and clamped before the cast: a poor first hypothesis asks for billions.
    const double n = std::ceil(std::log(1 - options.confidence) / std::log(miss));
    needed = n >= options.max_iterations ? options.max_iterations : static_cast<int>(n);
  }
  if (best_count < options.min_inliers) {
    MarkFailed(depth, Status::kNoGroundFound,
               "no plausible ground plane (height, pitch and roll priors) with enough support",
               &result);
    return result;
  }
  int inliers = best_count;
  double refine_tol = tol;
  for (int i = 0; i < options.refine_iterations; ++i) {
    Eigen::Vector3d refined = best;
    if (!Refit(samples, refine_tol, &refined, &inliers) || inliers < options.min_inliers) break;
    best = refined;
    refine_tol =
        std::max(options.refine_min_disparity_px / fb, 2.5 * InlierRms(samples, best, tol));
  }
  result.plane = GroundPlane::FromInverseDepth(best[0], best[1], best[2], k);
  if (!Plausible(result.plane, options)) {
    MarkFailed(depth, Status::kNoGroundFound, "the refined plane left the ground priors", &result);
    return result;
  }
  result.inliers = CountInliers(samples, best, refine_tol);
  result.fit_rms = InlierRms(samples, best, refine_tol) * fb;
  result.reliable = result.fit_rms <= options.reliable_rms_px;

  const ThresholdOptions& t = options.threshold;
  if (t.SelfCalibrated()) {
    result.spread = EstimateGroundSpread(
        depth,
        [&](int u, int v) {
          const double s = best[0] * u + best[1] * v + best[2];
          return s > 0 ? 1.0 / s : 0.0;
        },
        t, k.fy);
  }
  // Height above the plane of the point at depth z along pixel (u, v): h (1 - z s), s = 1/z_ground.
  const double h = result.plane.height_m;
  const bool constant = t.mode == ThresholdMode::kConstant;
  result.labels.create(depth.rows, depth.cols);
  if (constant) result.residual.create(depth.rows, depth.cols);
  const float h_f = static_cast<float>(h), kInf = std::numeric_limits<float>::infinity();
  const int cols = depth.cols;  // locals and __restrict let the compiler vectorise the loops
  const float a = static_cast<float>(best[0]);
  const BandForm band = t.Form(k.fy, &result.spread);
  const float floor_f = static_cast<float>(band.floor), step_f = static_cast<float>(band.step);
  // The band relative to z_ground is a smooth function of s, which is linear along a row. With a
  // fitted spread it is taken at the row's knots and interpolated between, so the per-pixel loop
  // needs no roots; the sensor-aware band alone costs one division a pixel, taken there.
  const bool fitted = t.SelfCalibrated() && result.spread.fitted;
  const int knots = RowKnots(cols);
  std::vector<float> knot_u(knots), knot_rel(knots), row_rel(cols);
  for (int j = 0; j < knots; ++j) knot_u[j] = static_cast<float>(RowKnotColumn(j, cols));
  for (int v = 0; v < depth.rows; ++v) {
    const float* __restrict z = depth.ptr<float>(v);
    std::uint8_t* __restrict out = result.labels.ptr<std::uint8_t>(v);
    const float row_s = static_cast<float>(best[1] * v + best[2]);
    if (constant) {
      // Residual: height below the plane, h (z s - 1); at or above the horizon, above it.
      float* __restrict e = result.residual.ptr<float>(v);
      for (int u = 0; u < cols; ++u) {
        const float s = a * static_cast<float>(u) + row_s;
        e[u] = s > 0.f ? h_f * (z[u] * s - 1.f) : -kInf;
      }
      continue;
    }
    // z s < 1 - rel: above the plane (obstacle); z s > 1 + rel: below it (drop-off), with rel the
    // depth band at z_ground = 1/s relative to z_ground; at or above the horizon (s <= 0) every
    // point is above the plane. Branch-free, so the compiler vectorises it.
    const auto label_row = [a, row_s, cols](const float* __restrict z, std::uint8_t* __restrict out,
                                            const auto& relative_band) {
      for (int u = 0; u < cols; ++u) {
        const float s = a * static_cast<float>(u) + row_s;
        const float rel = relative_band(u, s) * static_cast<float>(s > 0.f);
        const float zs = z[u] * s;
        const int valid = z[u] > 0.f, above = zs < 1.f - rel;
        const int below = (s > 0.f) & (zs > 1.f + rel);
        out[u] = static_cast<std::uint8_t>(valid * (1 + above + 2 * below));
      }
    };
    if (!fitted) {
      label_row(z, out, [&](int, float s) { return floor_f * s + step_f / std::max(s, 1e-12f); });
      continue;
    }
    for (int j = 0; j < knots; ++j) {
      const float s = a * knot_u[j] + row_s;
      knot_rel[j] = band.RelativeAt(std::max(s, 1e-12f)) * static_cast<float>(s > 0.f);
    }
    InterpolateRowKnots(knot_rel.data(), cols, row_rel.data());
    const float* __restrict rel_band = row_rel.data();
    label_row(z, out, [rel_band](int u, float) { return rel_band[u]; });
  }
  if (constant) LabelsFromResidual(result.residual, depth, t.constant, &result.labels);
  return result;
}

}  // namespace floorbench
