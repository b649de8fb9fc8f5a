#include "core/homography_search.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <optional>
#include <random>

namespace floorbench {
namespace {

// Tracks in pixels and, where they have one, their level rays in both images.
struct Problem {
  const CameraIntrinsics* k = nullptr;
  const LevelRotation* r1 = nullptr;
  const HomographySearchOptions* options = nullptr;
  std::vector<Eigen::Vector2d> x1, x2;  // pixels
  std::vector<Eigen::Vector2d> n1, n2;  // level rays (u, v)
  std::vector<char> below;              // 1: both rays valid and below the horizon in image 1
  std::vector<int> candidates;          // the indices with below = 1
};

Problem MakeProblem(const std::vector<FeatureTrack>& tracks, const CameraIntrinsics& k,
                    const LevelRotation& r1, const HomographySearchOptions& options) {
  Problem p;
  p.k = &k;
  p.r1 = &r1;
  p.options = &options;
  const std::size_t n = tracks.size();
  p.x1.resize(n);
  p.x2.resize(n);
  p.n1.assign(n, Eigen::Vector2d::Zero());
  p.n2.assign(n, Eigen::Vector2d::Zero());
  p.below.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    p.x1[i] = {tracks[i].first.x, tracks[i].first.y};
    p.x2[i] = {tracks[i].second.x, tracks[i].second.y};
    const auto a = NormalizePixel(p.x1[i], k, r1), b = NormalizePixel(p.x2[i], k, r1);
    if (!a || !b || a->y() <= options.horizon_margin) continue;
    p.n1[i] = *a;
    p.n2[i] = *b;
    p.below[i] = 1;
    p.candidates.push_back(static_cast<int>(i));
  }
  return p;
}

// Inliers of a pixel homography: among the tracks below the horizon, or all.
int CountInliers(const Problem& p, const Eigen::Matrix3d& h, bool below_only,
                 std::vector<char>* inlier) {
  const Eigen::Matrix3d h_inverse = h.inverse();
  const double threshold = p.options->inlier_px;
  int count = 0;
  inlier->assign(p.x1.size(), 0);
  for (std::size_t i = 0; i < p.x1.size(); ++i) {
    if (below_only && !p.below[i]) continue;
    if (SymmetricTransferError(h, h_inverse, p.x1[i], p.x2[i]) <= threshold) {
      (*inlier)[i] = 1;
      ++count;
    }
  }
  return count;
}

int CountGroundInliers(const Problem& p, const GroundMotion& m, std::vector<char>* inlier) {
  return CountInliers(p, m.Pixel(*p.k, *p.r1), true, inlier);
}

std::optional<GroundMotion> SolveOn(const Problem& p, const std::vector<char>& inlier) {
  std::vector<Eigen::Vector2d> a, b;
  for (std::size_t i = 0; i < inlier.size(); ++i) {
    if (!inlier[i]) continue;
    a.push_back(p.n1[i]);
    b.push_back(p.n2[i]);
  }
  return SolveGroundMotion(a, b);
}

// The symmetric transfer error in pixels of one track under eq. 9's (θ, a, b).
struct TransferCost {
  TransferCost(const Eigen::Vector2d& n1, const Eigen::Vector2d& n2, const Eigen::Matrix3d& kr)
      : n1_(n1), n2_(n2), kr_(kr) {}

  template <typename T>
  static void ToPixel(const Eigen::Matrix3d& kr, const T q[3], T out[2]) {
    T p[3];
    for (int r = 0; r < 3; ++r) p[r] = kr(r, 0) * q[0] + kr(r, 1) * q[1] + kr(r, 2) * q[2];
    out[0] = p[0] / p[2];
    out[1] = p[1] / p[2];
  }

  template <typename T>
  bool operator()(const T* m, T* residual) const {
    using std::cos;
    using std::sin;
    const T c = cos(m[0]), s = sin(m[0]);
    // Ĥ = [[c, a, s], [0, 1, 0], [-s, b, c]] and Ĥ⁻¹ = [[c, -g1, -s], [0, 1, 0], [s, -g3, c]]
    // with (g1, g3) = (c a - s b, s a + c b).
    const T u(n1_.x()), v(n1_.y()), u2(n2_.x()), v2(n2_.y());
    const T forward[3] = {c * u + m[1] * v + s, v, -s * u + m[2] * v + c};
    const T g1 = c * m[1] - s * m[2], g3 = s * m[1] + c * m[2];
    const T backward[3] = {c * u2 - g1 * v2 - s, v2, s * u2 - g3 * v2 + c};
    T x2[2], x1[2], seen2[2], seen1[2];
    const T one(1);
    const T q1[3] = {u, v, one}, q2[3] = {u2, v2, one};
    ToPixel(kr_, forward, x2);
    ToPixel(kr_, q2, seen2);
    ToPixel(kr_, backward, x1);
    ToPixel(kr_, q1, seen1);
    residual[0] = x2[0] - seen2[0];
    residual[1] = x2[1] - seen2[1];
    residual[2] = x1[0] - seen1[0];
    residual[3] = x1[1] - seen1[1];
    return true;
  }

  Eigen::Vector2d n1_, n2_;
  Eigen::Matrix3d kr_;
};

GroundMotion Refine(const Problem& p, const GroundMotion& start, const std::vector<char>& inlier) {
  double m[3] = {start.theta_rad, start.x0_over_d, start.z0_over_d};
  // Huber acts on the squared norm of a track's 4 residuals, 2 e² at a symmetric error e. One
  // loss serves every track, and the checks of a general problem are skipped: this one is a
  // single block of 3 parameters, and its set-up had cost as much as the solve.
  ceres::HuberLoss loss(std::sqrt(2.0) * p.options->huber_px);
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.disable_all_safety_checks = true;
  ceres::Problem problem(problem_options);
  const Eigen::Matrix3d kr_full = p.k->Matrix() * p.r1->camera_from_level;
  for (std::size_t i = 0; i < inlier.size(); ++i) {
    if (!inlier[i]) continue;
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TransferCost, 4, 3>(
                                 new TransferCost(p.n1[i], p.n2[i], kr_full)),
                             &loss, m);
  }
  if (problem.NumResidualBlocks() < 3) return start;
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.max_num_iterations = p.options->refine_iterations;
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  if (!summary.IsSolutionUsable() || !std::isfinite(m[0] + m[1] + m[2])) return start;
  return {m[0], m[1], m[2]};
}

// The 2-point RANSAC with local optimisation and the translation gate.
struct Best {
  GroundMotion motion;
  std::vector<char> inlier;
  int inliers = -1;
  int iterations = 0;
  int valid_samples = 0;
};

Best TwoPointRansac(const Problem& p) {
  const HomographySearchOptions& o = *p.options;
  std::mt19937 rng(o.seed);
  const int n = static_cast<int>(p.candidates.size());
  std::uniform_int_distribution<int> pick(0, n - 1);
  Best best;
  std::vector<char> inlier;
  int needed = o.max_iterations;
  for (int it = 0; it < std::min(needed, o.max_iterations); ++it) {
    ++best.iterations;
    const int i = p.candidates[pick(rng)], j = p.candidates[pick(rng)];
    if (i == j) continue;
    const std::optional<GroundMotion> m = SolveGroundMotion({p.n1[i], p.n1[j]}, {p.n2[i], p.n2[j]});
    if (!m || m->TranslationOverHeight() < o.min_translation) continue;
    ++best.valid_samples;
    int count = CountGroundInliers(p, *m, &inlier);
    if (count <= best.inliers) continue;
    // Local optimisation: least squares on the inliers, while their set grows. A consensus whose
    // own fit has no translation (a wall seen while turning) is no ground: the sample is dropped.
    GroundMotion motion = *m;
    std::vector<char> members = inlier;
    bool ground = true;
    for (int lo = 0; lo < o.lo_iterations; ++lo) {
      const std::optional<GroundMotion> refit = SolveOn(p, members);
      if (!refit || refit->TranslationOverHeight() < o.min_translation) {
        ground = false;  // the consensus itself has no translation
        break;
      }
      const int grown = CountGroundInliers(p, *refit, &inlier);
      if (grown < count) break;
      motion = *refit;
      members = inlier;
      if (grown == count) break;
      count = grown;
    }
    if (!ground || count <= best.inliers) continue;
    best.motion = motion;
    best.inlier = members;
    best.inliers = count;
    needed = RansacIterations(1.0 - static_cast<double>(best.inliers) / n, 2, o.confidence);
  }
  return best;
}

// Direct linear transform of a homography from >= 4 points, Hartley-normalised.
std::optional<Eigen::Matrix3d> Dlt(const std::vector<Eigen::Vector2d>& a,
                                   const std::vector<Eigen::Vector2d>& b) {
  auto normaliser = [](const std::vector<Eigen::Vector2d>& x) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : x) mean += p;
    mean /= static_cast<double>(x.size());
    double spread = 0;
    for (const auto& p : x) spread += (p - mean).norm();
    spread /= static_cast<double>(x.size());
    const double s = spread > 1e-12 ? std::sqrt(2.0) / spread : 1.0;
    Eigen::Matrix3d t;
    t << s, 0, -s * mean.x(), 0, s, -s * mean.y(), 0, 0, 1;
    return t;
  };
  const Eigen::Matrix3d ta = normaliser(a), tb = normaliser(b);
  Eigen::MatrixXd m(2 * a.size(), 9);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const Eigen::Vector3d p = ta * a[i].homogeneous(), q = tb * b[i].homogeneous();
    m.row(2 * i) << 0, 0, 0, -p.transpose(), q.y() * p.transpose();
    m.row(2 * i + 1) << p.transpose(), 0, 0, 0, -q.x() * p.transpose();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(m, Eigen::ComputeFullV);
  const Eigen::VectorXd h = svd.matrixV().col(8);
  const Eigen::Matrix3d normalised =
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(h.data());
  const Eigen::Matrix3d out = tb.inverse() * normalised * ta;
  if (!out.allFinite()) return std::nullopt;
  return out;
}

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d u = b - a, v = c - a;
  return std::abs(u.x() * v.y() - u.y() * v.x());
}

// Point `seed` and its four nearest neighbours (in image 1) of which no three are collinear.
std::optional<std::vector<int>> Neighbourhood(const Problem& p, int seed) {
  std::vector<std::pair<double, int>> by_distance;
  for (const int j : p.candidates) {
    if (j != seed) by_distance.emplace_back((p.x1[j] - p.x1[seed]).squaredNorm(), j);
  }
  const std::size_t take = std::min<std::size_t>(by_distance.size(), 24);
  std::partial_sort(by_distance.begin(), by_distance.begin() + take, by_distance.end());
  std::vector<int> chosen = {seed};
  for (std::size_t k = 0; k < take && chosen.size() < 5; ++k) {
    const int c = by_distance[k].second;
    bool collinear = (p.x1[c] - p.x1[seed]).norm() < 1.0;
    for (std::size_t a = 0; a < chosen.size() && !collinear; ++a) {
      for (std::size_t b = a + 1; b < chosen.size() && !collinear; ++b) {
        // Twice the triangle's area below 1 px² per px of its longest side: collinear.
        const double area = Cross(p.x1[chosen[a]], p.x1[chosen[b]], p.x1[c]);
        const double side =
            std::max({(p.x1[chosen[a]] - p.x1[chosen[b]]).norm(),
                      (p.x1[chosen[a]] - p.x1[c]).norm(), (p.x1[chosen[b]] - p.x1[c]).norm()});
        collinear = area < side;
      }
    }
    if (!collinear) chosen.push_back(c);
  }
  if (chosen.size() < 5) return std::nullopt;
  return chosen;
}

// Ĥ of the normalized points `ids`, fitted to eq. 9; nullopt when it does not fit.
std::optional<GroundFormFit> FitOn(const Problem& p, const std::vector<int>& ids) {
  std::vector<Eigen::Vector2d> a, b;
  for (const int i : ids) {
    a.push_back(p.n1[i]);
    b.push_back(p.n2[i]);
  }
  const std::optional<Eigen::Matrix3d> h = Dlt(a, b);
  if (!h) return std::nullopt;
  GroundFormFit fit = FitGroundForm(*h);
  if (!fit.valid) return std::nullopt;
  if (const std::optional<GroundMotion> m = SolveGroundMotion(a, b)) fit.motion = *m;
  if (ids.size() <= 5) {
    // "Fits eq. 9": the constrained model reproduces its own sample to within inlier_px.
    const Eigen::Matrix3d g = fit.motion.Pixel(*p.k, *p.r1), gi = g.inverse();
    for (const int i : ids)
      if (!(SymmetricTransferError(g, gi, p.x1[i], p.x2[i]) <= p.options->inlier_px))
        return std::nullopt;
  } else if (fit.deviation > p.options->max_form_deviation) {
    return std::nullopt;
  }
  if (fit.motion.TranslationOverHeight() < p.options->min_translation) return std::nullopt;
  return fit;
}

Best PaperSearch(const Problem& p, double* deviation) {
  const HomographySearchOptions& o = *p.options;
  std::mt19937 rng(o.seed);
  std::vector<int> order = p.candidates;
  std::shuffle(order.begin(), order.end(), rng);
  // "Loop for N feature points": every candidate once, in random order, up to max_iterations.
  const int samples = std::min<int>(static_cast<int>(order.size()), o.max_iterations);
  Best best;
  std::vector<char> inlier;
  for (int s = 0; s < samples; ++s) {
    ++best.iterations;
    const std::optional<std::vector<int>> ids = Neighbourhood(p, order[s]);
    if (!ids) continue;
    std::optional<GroundFormFit> fit = FitOn(p, *ids);
    if (!fit) continue;
    ++best.valid_samples;
    GroundFormFit current = *fit;
    int count = CountGroundInliers(p, current.motion, &inlier);
    std::vector<char> current_inlier = inlier;
    for (int round = 0; round < o.max_refits; ++round) {
      std::vector<int> members;
      for (std::size_t i = 0; i < current_inlier.size(); ++i) {
        if (current_inlier[i]) members.push_back(static_cast<int>(i));
      }
      if (members.size() < 4) break;
      // Its inliers must fit eq. 9 too, or the sample found no ground ("if it fails to fit").
      const std::optional<GroundFormFit> refit = FitOn(p, members);
      if (!refit) {
        count = -1;
        break;
      }
      const int grown = CountGroundInliers(p, refit->motion, &inlier);
      if (grown <= count) break;
      current = *refit;
      count = grown;
      current_inlier = inlier;
    }
    if (count > best.inliers) {
      best.motion = current.motion;
      best.inlier = current_inlier;
      best.inliers = count;
      *deviation = current.deviation;
    }
  }
  return best;
}

HomographySearchResult Unconstrained(const Problem& p, HomographySearchResult result) {
  const HomographySearchOptions& o = *p.options;
  std::vector<cv::Point2f> a, b;
  for (std::size_t i = 0; i < p.x1.size(); ++i) {
    a.emplace_back(static_cast<float>(p.x1[i].x()), static_cast<float>(p.x1[i].y()));
    b.emplace_back(static_cast<float>(p.x2[i].x()), static_cast<float>(p.x2[i].y()));
  }
  cv::Mat h;
  cv::Mat mask;
  if (o.method == HomographyMethod::kUsac) {
    cv::UsacParams params;
    params.threshold = o.inlier_px;
    params.confidence = o.confidence;
    params.maxIterations = o.max_iterations;
    params.randomGeneratorState = static_cast<int>(o.seed);
    params.sampler = cv::SAMPLING_UNIFORM;
    params.score = cv::SCORE_METHOD_MAGSAC;
    params.loMethod = cv::LOCAL_OPTIM_SIGMA;
    params.loIterations = 10;
    params.loSampleSize = 14;
    params.isParallel = false;
    h = cv::findHomography(a, b, mask, params);
  } else {
    cv::setRNGSeed(static_cast<int>(o.seed));
    h = cv::findHomography(a, b, cv::RANSAC, o.inlier_px, mask, o.max_iterations, o.confidence);
  }
  if (h.empty() || h.rows != 3 || h.cols != 3) {
    result.status = MonoStatus::kNoGroundFound;
    result.message = "findHomography found no homography";
    return result;
  }
  Eigen::Matrix3d pixel;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) pixel(r, c) = h.at<double>(r, c);
  }
  // Its inliers by the same test as the others', not OpenCV's mask (which can hold outliers).
  result.inliers = CountInliers(p, pixel, false, &result.inlier);
  result.homography = pixel;
  const Eigen::Matrix3d kr = p.k->Matrix() * p.r1->camera_from_level;
  const GroundFormFit fit = FitGroundForm(kr.inverse() * pixel * kr);
  result.motion = fit.motion;
  result.form_deviation = fit.valid ? fit.deviation : std::numeric_limits<double>::infinity();
  const double outliers = 1.0 - static_cast<double>(result.inliers) / p.x1.size();
  result.iterations = std::min(o.max_iterations, RansacIterations(outliers, 4, o.confidence));
  if (result.inliers < o.min_inliers) {
    result.status = MonoStatus::kNoGroundFound;
    result.message = "the dominant homography has " + std::to_string(result.inliers) +
                     " inliers, fewer than min_inliers = " + std::to_string(o.min_inliers);
  }
  return result;
}

double Median(std::vector<double> x) {
  if (x.empty()) return 0;
  std::nth_element(x.begin(), x.begin() + x.size() / 2, x.end());
  return x[x.size() / 2];
}

// Before any search: does the pair carry translation at all? Rotation alone moves every level ray
// by R_y(θ); fit θ robustly and see how many tracks it explains.
std::optional<HomographySearchResult> MotionCheck(const Problem& p, HomographySearchResult result,
                                                  GroundMotion* defer = nullptr) {
  const HomographySearchOptions& o = *p.options;
  std::vector<double> flow, angles;
  for (std::size_t i = 0; i < p.x1.size(); ++i) {
    flow.push_back((p.x2[i] - p.x1[i]).norm());
    const auto a = NormalizePixel(p.x1[i], *p.k, *p.r1), b = NormalizePixel(p.x2[i], *p.k, *p.r1);
    if (a && b) angles.push_back(std::atan(b->x()) - std::atan(a->x()));
  }
  const double median_flow = Median(flow);
  if (median_flow < o.min_flow_px) {
    result.status = MonoStatus::kNoMotion;
    result.message = "the median track moved " + std::to_string(median_flow) +
                     " px, less than min_flow_px: nothing moved";
    return result;
  }
  GroundMotion rotation{Median(angles), 0, 0};
  std::vector<char> inlier;
  const int fit = CountInliers(p, rotation.Pixel(*p.k, *p.r1), false, &inlier);
  if (defer != nullptr) {
    *defer = rotation;
    return std::nullopt;
  }
  if (fit >= o.rotation_share * static_cast<double>(p.x1.size())) {
    result.status = MonoStatus::kPureRotation;
    result.motion = rotation;
    result.message = "a rotation of " + std::to_string(rotation.theta_rad * kDegPerRad) +
                     " deg alone explains " + std::to_string(fit) + " of " +
                     std::to_string(p.x1.size()) +
                     " tracks: without translation floor and obstacles move alike";
    return result;
  }
  return std::nullopt;
}

bool AnyCornerBelowHorizon(const CameraIntrinsics& k, const LevelRotation& r1, double margin) {
  for (const Eigen::Vector2d& corner :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(k.width - 1, 0), Eigen::Vector2d(0, k.height - 1),
        Eigen::Vector2d(k.width - 1, k.height - 1)}) {
    const auto n = NormalizePixel(corner, k, r1);
    if (n && n->y() > margin) return true;
  }
  return false;
}

HomographySearchResult Search(const Problem& p, HomographySearchResult result) {
  const HomographySearchOptions& o = *p.options;
  const int tracks = static_cast<int>(p.x1.size());
  if (tracks < o.min_tracks) {
    result.status = MonoStatus::kTooFewTracks;
    result.message =
        std::to_string(tracks) + " tracks, fewer than min_tracks = " + std::to_string(o.min_tracks);
    return result;
  }
  if (p.k->width > 0 && !AnyCornerBelowHorizon(*p.k, *p.r1, o.horizon_margin)) {
    result.status = MonoStatus::kNoGroundInView;
    result.message = "R1 (pitch " + std::to_string(p.r1->PitchDeg()) +
                     " deg) puts the whole image above the horizon: no floor can be in view";
    return result;
  }
  const bool baseline =
      o.method == HomographyMethod::kUnconstrained || o.method == HomographyMethod::kUsac;
  GroundMotion rotation;
  if (auto stopped = MotionCheck(p, result, baseline ? nullptr : &rotation)) return *stopped;
  if (baseline) return Unconstrained(p, result);
  // Pure rotation: fewer than min_inliers of the winner's inliers are off the rotation-only
  // transfer by more than 2 inlier_px (or no winner at all).
  const auto pure_rotation = [&](HomographySearchResult r, int winner) {
    std::vector<char> still;
    const int explained =
        CountGroundInliers(p, rotation, &still);  // below the horizon, as the winner's
    if (winner > explained || explained < o.min_inliers)
      return std::optional<HomographySearchResult>();
    r.status = MonoStatus::kPureRotation;
    r.motion = rotation;
    r.message = "a rotation of " + std::to_string(rotation.theta_rad * kDegPerRad) +
                " deg alone explains " + std::to_string(explained) +
                " tracks, the best ground model " + std::to_string(winner);
    return std::optional<HomographySearchResult>(r);
  };
  if (result.below_horizon < o.min_tracks) {
    result.status = MonoStatus::kNearHorizon;
    result.message = std::to_string(result.below_horizon) + " of " + std::to_string(tracks) +
                     " tracks lie below the horizon (v > horizon_margin), fewer than min_tracks";
    return result;
  }
  double deviation = 0;
  Best best = o.method == HomographyMethod::kPaper ? PaperSearch(p, &deviation) : TwoPointRansac(p);
  result.iterations = best.iterations;
  if (best.inliers < o.min_inliers) {
    if (auto r = pure_rotation(result, 0)) return *r;
  }
  if (best.valid_samples == 0) {
    result.status = MonoStatus::kDegenerateSamples;
    result.message = "none of " + std::to_string(best.iterations) +
                     " samples gave a ground model with translation: collinear, coincident or "
                     "not ground-like";
    return result;
  }
  if (o.method == HomographyMethod::kTwoPoint && o.refine) {
    const GroundMotion refined = Refine(p, best.motion, best.inlier);
    std::vector<char> inlier;
    const int count = CountGroundInliers(p, refined, &inlier);
    if (count >= best.inliers && refined.TranslationOverHeight() >= o.min_translation) {
      best.motion = refined;
      best.inlier = inlier;
      best.inliers = count;
    }
  }
  if (auto r = pure_rotation(result, best.inliers)) return *r;
  result.motion = best.motion;
  result.form_deviation = deviation;
  result.homography = best.motion.Pixel(*p.k, *p.r1);
  result.inlier = best.inlier;
  result.inliers = best.inliers;
  if (best.inliers < o.min_inliers) {
    result.status = MonoStatus::kNoGroundFound;
    result.message = "the best ground model has " + std::to_string(std::max(best.inliers, 0)) +
                     " inliers, fewer than min_inliers = " + std::to_string(o.min_inliers);
  }
  return result;
}

}  // namespace

std::string_view HomographyMethodName(HomographyMethod method) {
  switch (method) {
    case HomographyMethod::kPaper:
      return "paper";
    case HomographyMethod::kTwoPoint:
      return "2pt";
    case HomographyMethod::kUnconstrained:
      return "unconstrained";
    case HomographyMethod::kUsac:
      return "usac";
  }
  return "?";
}

std::string_view MonoStatusName(MonoStatus status) {
  switch (status) {
    case MonoStatus::kOk:
      return "ok";
    case MonoStatus::kTooFewFeatures:
      return "too_few_features";
    case MonoStatus::kTooFewTracks:
      return "too_few_tracks";
    case MonoStatus::kNoGroundInView:
      return "no_ground_in_view";
    case MonoStatus::kNearHorizon:
      return "near_horizon";
    case MonoStatus::kNoMotion:
      return "no_motion";
    case MonoStatus::kPureRotation:
      return "pure_rotation";
    case MonoStatus::kDegenerateSamples:
      return "degenerate_samples";
    case MonoStatus::kNoGroundFound:
      return "no_ground_found";
  }
  return "?";
}

void HomographySearchOptions::Check() const {
  CheckFields(*this);
  if (min_inliers > min_tracks) {
    throw OptionError("min_inliers", "must be <= min_tracks (" + std::to_string(min_tracks) + ")");
  }
}

int RansacIterations(double outlier_ratio, int sample_size, double confidence) {
  const double good = std::pow(std::clamp(1.0 - outlier_ratio, 0.0, 1.0), sample_size);
  if (good >= 1.0) return 1;
  if (good <= 0.0) return std::numeric_limits<int>::max();
  const double n = std::ceil(std::log(1.0 - confidence) / std::log(1.0 - good));
  return n > 1e9 ? std::numeric_limits<int>::max() : std::max(1, static_cast<int>(n));
}

HomographySearchResult SearchGroundHomography(const std::vector<FeatureTrack>& tracks,
                                              const CameraIntrinsics& k, const LevelRotation& r1,
                                              const HomographySearchOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  const Problem problem = MakeProblem(tracks, k, r1, options);
  HomographySearchResult result;
  result.method = options.method;
  result.inlier.assign(tracks.size(), 0);
  result.below_horizon = static_cast<int>(problem.candidates.size());
  result = Search(problem, std::move(result));
  if (result.inlier.size() != tracks.size()) result.inlier.assign(tracks.size(), 0);
  if (!result.ok()) {
    result.inlier.assign(tracks.size(), 0);
    result.inliers = 0;
  }
  result.milliseconds = MillisecondsSince(start);
  return result;
}

}  // namespace floorbench
