#include "core/mono_detector.h"

#include <chrono>
#include <cmath>

namespace floorbench {
namespace {

void Fail(MonoStatus status, std::string message, const cv::Size& size, MonoGroundResult* r) {
  r->mono_status = status;
  r->status = ToStatus(status);
  r->message = std::move(message);
  r->labels = LabelImage(size, ToByte(Label::kInvalid));
  r->reliable = false;
}

LabelImage MaskLabels(const GroundMask& mask) {
  LabelImage labels(mask.state.size(), ToByte(Label::kInvalid));
  for (int r = 0; r < labels.rows; ++r) {
    const std::uint8_t* state = mask.state.ptr<std::uint8_t>(r);
    std::uint8_t* out = labels.ptr<std::uint8_t>(r);
    for (int c = 0; c < labels.cols; ++c) {
      if (state[c] == static_cast<std::uint8_t>(MaskState::kGround)) {
        out[c] = ToByte(Label::kGround);
      } else if (state[c] == static_cast<std::uint8_t>(MaskState::kNotGround)) {
        out[c] = ToByte(Label::kObstacle);
      }
    }
  }
  return labels;
}

double GroundRms(const MonoGroundResult& r) {
  const Eigen::Matrix3d h = r.search.homography, h_inverse = h.inverse();
  double sum = 0;
  int n = 0;
  for (std::size_t i = 0; i < r.tracks.size(); ++i) {
    if (!r.ground[i]) continue;
    const double e =
        SymmetricTransferError(h, h_inverse, {r.tracks[i].first.x, r.tracks[i].first.y},
                               {r.tracks[i].second.x, r.tracks[i].second.y});
    sum += e * e;
    ++n;
  }
  return n > 0 ? std::sqrt(sum / n) : 0;
}

}  // namespace

void MonoDetectorOptions::Check() const {
  CheckFields(*this);
  CheckGroup("features", features);
  CheckGroup("search", search);
  CheckGroup("mask", mask);
}

Status ToStatus(MonoStatus status) {
  switch (status) {
    case MonoStatus::kOk:
      return Status::kOk;
    case MonoStatus::kTooFewFeatures:
    case MonoStatus::kTooFewTracks:
    case MonoStatus::kNearHorizon:
      return Status::kTooFewPoints;
    case MonoStatus::kNoGroundInView:
    case MonoStatus::kNoGroundFound:
      return Status::kNoGroundFound;
    case MonoStatus::kNoMotion:
    case MonoStatus::kPureRotation:
    case MonoStatus::kDegenerateSamples:
      return Status::kDegenerate;
  }
  return Status::kDegenerate;
}

MonoGroundResult DetectGroundMono(const cv::Mat& image1, const cv::Mat& image2,
                                  const CameraIntrinsics& k, const LevelRotation& r1,
                                  const MonoDetectorOptions& options) {
  options.Check();
  r1.Check();
  const auto start = std::chrono::steady_clock::now();
  const cv::Mat1b first = ToGrey(image1), second = ToGrey(image2);
  if (first.size() != second.size()) {
    throw InputError("the two images differ in size (" + std::to_string(first.cols) + "x" +
                     std::to_string(first.rows) + " and " + std::to_string(second.cols) + "x" +
                     std::to_string(second.rows) + ")");
  }
  if (k.width > 0 && (k.width != first.cols || k.height != first.rows)) {
    throw InputError("the intrinsics are for " + std::to_string(k.width) + "x" +
                     std::to_string(k.height) + " images, these are " + std::to_string(first.cols) +
                     "x" + std::to_string(first.rows));
  }
  CameraIntrinsics sized = k;
  sized.width = first.cols;
  sized.height = first.rows;
  MonoGroundResult r;
  FeatureSummary features = TrackFeatures(first, second, options.features);
  r.features = features.features;
  r.tracks = std::move(features.tracks);
  r.features_ms = features.features_ms;
  r.tracking_ms = features.tracking_ms;
  r.ground.assign(r.tracks.size(), 0);
  if (r.features < options.min_features) {
    Fail(MonoStatus::kTooFewFeatures,
         std::to_string(r.features) + " corners in image 1, fewer than min_features = " +
             std::to_string(options.min_features) + " (untextured or dark image?)",
         first.size(), &r);
  } else {
    r.search = SearchGroundHomography(r.tracks, sized, r1, options.search);
    r.search_ms = r.search.milliseconds;
    if (!r.search.ok()) {
      Fail(r.search.status, r.search.message, first.size(), &r);
    } else {
      r.ground = r.search.inlier;
      r.planar = ToPlanarMotion(r.search.motion);
      if (r1.height_m) {
        r.forward_m = r.planar.forward_over_height * *r1.height_m;
        r.right_m = r.planar.right_over_height * *r1.height_m;
      }
      r.fit_rms = GroundRms(r);
      if (options.dense_mask) {
        const cv::Mat1b below =
            BelowHorizonMask(sized, r1, first.cols, first.rows, options.mask.horizon_margin);
        r.mask = ComputeGroundMask(first, second, r.search.homography, below, options.mask);
        r.mask_ms = r.mask.milliseconds;
        r.labels = MaskLabels(r.mask);
      } else {
        r.labels = LabelImage(first.size(), ToByte(Label::kInvalid));
      }
    }
  }
  r.total_ms = MillisecondsSince(start);
  return r;
}

}  // namespace floorbench
