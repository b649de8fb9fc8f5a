#include "core/mono_evaluation.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace floorbench {
namespace {

Eigen::Matrix3d KMatrix(const CameraIntrinsics& k) {
  Eigen::Matrix3d m;
  m << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1;
  return m;
}

// Where view 1's pixel lands in view 2: through its surface, or at infinity without one.
double PixelParallax(const Eigen::Vector2d& x, float depth, const PairGroundTruth& t,
                     const Eigen::Matrix3d& h, const Eigen::Matrix3d& at_infinity) {
  std::optional<Eigen::Vector2d> seen;
  if (depth > 0) {
    seen = ProjectWithDepth(x, depth, t.world_from_camera1, t.world_from_camera2, t.k);
  } else {
    const Eigen::Vector3d p = at_infinity * x.homogeneous();
    if (p.z() > 1e-12) seen = p.hnormalized();
  }
  if (!seen) return std::numeric_limits<double>::infinity();  // behind view 2: decidable
  return (*seen - (h * x.homogeneous()).hnormalized()).norm();
}

Eigen::Matrix3d InfiniteHomography(const PairGroundTruth& t) {
  const Eigen::Matrix3d camera2_from_camera1 =
      (t.world_from_camera2.inverse() * t.world_from_camera1).linear();
  return KMatrix(t.k) * camera2_from_camera1 * KMatrix(t.k).inverse();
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
}

}  // namespace

cv::Mat1f ParallaxImage(const PairGroundTruth& truth, const Eigen::Matrix3d& h) {
  // Per pixel x with depth z: image 2 sees K (R K⁻¹ x z + t) = z (K R K⁻¹) x + K t.
  const Eigen::Isometry3d second_from_first =
      truth.world_from_camera2.inverse() * truth.world_from_camera1;
  const Eigen::Matrix3d at_infinity = InfiniteHomography(truth);
  const Eigen::Vector3d shift = KMatrix(truth.k) * second_from_first.translation();
  cv::Mat1f out(truth.depth.size(), 0.f);
  for (int r = 0; r < out.rows; ++r) {
    for (int c = 0; c < out.cols; ++c) {
      const Eigen::Vector3d x(c, r, 1);
      const float z = truth.depth(r, c);
      const Eigen::Vector3d seen =
          z > 0 ? Eigen::Vector3d(z * (at_infinity * x) + shift) : Eigen::Vector3d(at_infinity * x);
      const Eigen::Vector3d floor = h * x;
      const double parallax = seen.z() > 1e-9 && std::abs(floor.z()) > 1e-12
                                  ? (seen.hnormalized() - floor.hnormalized()).norm()
                                  : 1e6;  // behind view 2: decidable
      out(r, c) = static_cast<float>(std::min(1e6, parallax));
    }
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
  const Eigen::Matrix3d at_infinity = InfiniteHomography(truth);
  for (std::size_t i = 0; i < result.tracks.size(); ++i) {
    const cv::Point2f& p = result.tracks[i].first;
    const bool ground = At(truth.labels, p) == ToByte(Label::kGround);
    const double parallax =
        PixelParallax({p.x, p.y}, At(truth.depth, p), truth, pair.homography, at_infinity);
    if (!ground && parallax < options.min_parallax_px) {
      ++s.undecidable;
      continue;
    }
    const bool said = result.ground[i] != 0;
    s.true_positive += said && ground;
    s.false_positive += said && !ground;
    s.false_negative += !said && ground;
    s.true_negative += !said && !ground;
  }
  const int said_ground = s.true_positive + s.false_positive;
  s.inlier_precision = said_ground > 0 ? static_cast<double>(s.true_positive) / said_ground : 0;
  s.found = result.planar;
  s.yaw_error_deg = std::abs(s.found.yaw_left_deg - s.truth.yaw_left_deg);
  s.forward_error = std::abs(s.found.forward_over_height - s.truth.forward_over_height);
  s.right_error = std::abs(s.found.right_over_height - s.truth.right_over_height);
  // The translation bound is relative: a drive's step is a few percent of d.
  const double step = std::hypot(s.truth.forward_over_height, s.truth.right_over_height);
  s.virtual_plane =
      s.inlier_precision < 0.5 || s.yaw_error_deg > options.max_yaw_error_deg ||
      std::hypot(s.forward_error, s.right_error) > options.max_translation_error * step;
  s.mixed_plane = said_ground > 0 && 1.0 - s.inlier_precision > options.max_mixed_share;
  ScoreMask(result.mask, truth, pair.homography, options, &s);
  return s;
}

}  // namespace floorbench
