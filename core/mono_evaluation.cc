#include "core/mono_evaluation.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace floorbench {
namespace {

// Where view 1's pixel lands in view 2: through its surface, or at infinity without one;
// nullopt behind view 2.
std::optional<Eigen::Vector2d> TrueSecond(const Eigen::Vector2d& x, float depth,
                                          const PairGroundTruth& t,
                                          const Eigen::Matrix3d& at_infinity) {
  if (depth > 0) return ProjectWithDepth(x, depth, t.world_from_camera1, t.world_from_camera2, t.k);
  const Eigen::Vector3d p = at_infinity * x.homogeneous();
  if (p.z() > 1e-12) return p.hnormalized();
  return std::nullopt;
}

Eigen::Matrix3d InfiniteHomography(const PairGroundTruth& t) {
  const Eigen::Matrix3d camera2_from_camera1 =
      (t.world_from_camera2.inverse() * t.world_from_camera1).linear();
  return t.k.Matrix() * camera2_from_camera1 * t.k.Matrix().inverse();
}

// Whether the 3 x 3 neighbourhood of p holds floor and not floor.
bool MixedLabels(const LabelImage& labels, const cv::Point2f& p) {
  const int c = static_cast<int>(std::lround(p.x)), r = static_cast<int>(std::lround(p.y));
  int floor = 0, other = 0;
  for (int dr = -1; dr <= 1; ++dr) {
    for (int dc = -1; dc <= 1; ++dc) {
      const int rr = std::clamp(r + dr, 0, labels.rows - 1),
                cc = std::clamp(c + dc, 0, labels.cols - 1);
      (labels(rr, cc) == ToByte(Label::kGround) ? floor : other) += 1;
    }
  }
  return floor > 0 && other > 0;
}

template <typename T>
T At(const cv::Mat_<T>& image, const cv::Point2f& p) {
  const int c = std::clamp(static_cast<int>(std::lround(p.x)), 0, image.cols - 1);
  const int r = std::clamp(static_cast<int>(std::lround(p.y)), 0, image.rows - 1);
  return image(r, c);
}

void ScoreMask(const GroundMask& mask, const PairGroundTruth& truth, const Eigen::Matrix3d& h,
               const MonoScoringOptions& options, PairScore* s) {
  if (mask.state.empty() || mask.state.size() != truth.labels.size()) return;
  const cv::Mat1f parallax = ParallaxImage(truth, h);
  s->mask_pixels = static_cast<long>(mask.state.total());
  for (int r = 0; r < mask.state.rows; ++r) {
    for (int c = 0; c < mask.state.cols; ++c) {
      const bool ground = truth.labels(r, c) == ToByte(Label::kGround);
      const bool decidable = ground || parallax(r, c) >= options.min_parallax_px;
      const auto state = static_cast<MaskState>(mask.state(r, c));
      if (!decidable) ++s->mask_undecidable;
      if (state == MaskState::kUnknown) continue;
      ++s->mask_decided;
      if (!decidable) continue;
      const bool said_ground = state == MaskState::kGround;
      s->mask_intersection += said_ground && ground;
      s->mask_union += said_ground || ground;
    }
  }
  // As ground_mask.png has it: unknown is not ground, over every decidable pixel.
  for (int r = 0; r < mask.state.rows; ++r) {
    for (int c = 0; c < mask.state.cols; ++c) {
      const bool ground = truth.labels(r, c) == ToByte(Label::kGround);
      if (!ground && parallax(r, c) < options.min_parallax_px) continue;
      const bool said_ground = mask.state(r, c) == static_cast<std::uint8_t>(MaskState::kGround);
      s->mask_binary_intersection += said_ground && ground;
      s->mask_binary_union += said_ground || ground;
    }
  }
}

}  // namespace

cv::Mat1f ParallaxImage(const PairGroundTruth& truth, const Eigen::Matrix3d& h) {
  // Per pixel x with depth z: image 2 sees K (R K⁻¹ x z + t) = z (K R K⁻¹) x + K t.
  const Eigen::Isometry3d second_from_first =
      truth.world_from_camera2.inverse() * truth.world_from_camera1;
  const Eigen::Matrix3d at_infinity = InfiniteHomography(truth);
  const Eigen::Vector3d shift = truth.k.Matrix() * second_from_first.translation();
  cv::Mat1f out(truth.depth.size(), 0.f);
  for (int r = 0; r < out.rows; ++r) {
    for (int c = 0; c < out.cols; ++c) {
      const Eigen::Vector3d x(c, r, 1);
      const float z = truth.depth(r, c);
      const Eigen::Vector3d seen =
          z > 0 ? Eigen::Vector3d(z * (at_infinity * x) + shift) : Eigen::Vector3d(at_infinity * x);
      const Eigen::Vector3d floor = h * x;
      // Above the floor's horizon (w <= 0) the floor's transfer means nothing: decidable.
      const double parallax = seen.z() > 1e-9 && floor.z() > 1e-12
                                  ? (seen.hnormalized() - floor.hnormalized()).norm()
                                  : 1e6;  // behind view 2: decidable
      out(r, c) = static_cast<float>(std::min(1e6, parallax));
    }
  }
  return out;
}

std::vector<FeatureOutcome> ClassifyFeatures(const MonoGroundResult& result,
                                             const PairGroundTruth& truth,
                                             const MonoScoringOptions& options) {
  std::vector<FeatureOutcome> out;
  if (result.mono_status != MonoStatus::kOk || truth.labels.empty()) return out;
  const PairTruth pair =
      TruePair(truth.world_from_camera1, truth.world_from_camera2, truth.floor_y, truth.k);
  const Eigen::Matrix3d at_infinity = InfiniteHomography(truth);
  for (std::size_t i = 0; i < result.tracks.size(); ++i) {
    const cv::Point2f& p = result.tracks[i].first;
    const bool ground = At(truth.labels, p) == ToByte(Label::kGround);
    const Eigen::Vector2d x(p.x, p.y);
    const std::optional<Eigen::Vector2d> seen =
        TrueSecond(x, At(truth.depth, p), truth, at_infinity);
    // A track that did not follow its point is the tracker's failure, not the search's.
    const cv::Point2f& q = result.tracks[i].second;
    if (seen && (*seen - Eigen::Vector2d(q.x, q.y)).norm() > options.max_track_error_px) {
      out.push_back(FeatureOutcome::kMistracked);
      continue;
    }
    const Eigen::Vector3d floor = pair.homography * x.homogeneous();
    const double parallax = seen && floor.z() > 1e-12
                                ? (*seen - floor.hnormalized()).norm()
                                : std::numeric_limits<double>::infinity();  // decidable
    // On an edge between floor and not (where corners are) one rounded pixel's label says little.
    if ((!ground && parallax < options.min_parallax_px) || MixedLabels(truth.labels, p)) {
      out.push_back(FeatureOutcome::kUndecidable);
      continue;
    }
    const bool said = result.ground[i] != 0;
    out.push_back(said ? (ground ? FeatureOutcome::kTruePositive : FeatureOutcome::kFalsePositive)
                       : (ground ? FeatureOutcome::kFalseNegative : FeatureOutcome::kTrueNegative));
  }
  return out;
}

PairScore ScorePair(const MonoGroundResult& result, const PairGroundTruth& truth,
                    const MonoScoringOptions& options) {
  options.Check();
  PairScore s;
  const PairTruth pair =
      TruePair(truth.world_from_camera1, truth.world_from_camera2, truth.floor_y, truth.k);
  s.truth = pair.planar;
  s.status = result.mono_status;
  s.ok = result.mono_status == MonoStatus::kOk;
  s.tracks = static_cast<int>(result.tracks.size());
  if (!s.ok) return s;
  for (const FeatureOutcome o : ClassifyFeatures(result, truth, options)) {
    s.true_positive += o == FeatureOutcome::kTruePositive;
    s.false_positive += o == FeatureOutcome::kFalsePositive;
    s.false_negative += o == FeatureOutcome::kFalseNegative;
    s.true_negative += o == FeatureOutcome::kTrueNegative;
    s.undecidable += o == FeatureOutcome::kUndecidable;
    s.mistracked += o == FeatureOutcome::kMistracked;
  }
  const int said_ground = s.true_positive + s.false_positive;
  s.inlier_precision = said_ground > 0 ? static_cast<double>(s.true_positive) / said_ground : 0;
  s.found = result.planar;
  s.yaw_error_deg = std::abs(s.found.yaw_left_deg - s.truth.yaw_left_deg);
  s.forward_error = std::abs(s.found.forward_over_height - s.truth.forward_over_height);
  s.right_error = std::abs(s.found.right_over_height - s.truth.right_over_height);
  // The translation bound is relative (a drive's step is a few percent of d), at least 0.02 d
  // so that a turn on the spot is not held to a vanishing bound.
  const double step = std::hypot(s.truth.forward_over_height, s.truth.right_over_height);
  s.virtual_plane = s.inlier_precision < 0.5 || s.yaw_error_deg > options.max_yaw_error_deg ||
                    std::hypot(s.forward_error, s.right_error) >
                        options.max_translation_error * std::max(step, 0.02);
  s.mixed_plane = said_ground > 0 && 1.0 - s.inlier_precision > options.max_mixed_share;
  ScoreMask(result.mask, truth, pair.homography, options, &s);
  return s;
}

}  // namespace floorbench
