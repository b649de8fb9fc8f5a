#include "tools/floorbench/evaluate_pairs.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <sstream>

#include "core/depth_io.h"
#include "core/image_io.h"
#include "core/sequence.h"
#include "tools/floorbench/detectors/homography.h"
#include "tools/floorbench/detectors/options_json.h"

namespace floorbench::cli {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using detectors::Calibration;
using detectors::Detection;
using detectors::Detector;
using detectors::DetectorInfo;

Sequence OpenDataset(const std::string& dataset) {
  const fs::path root(dataset);
  if (!fs::is_directory(root)) throw InputError(dataset + ": not a folder");
  Sequence s = ReadSequence((root / "sequence.json").string());
  if (!s.rgb_truth) {
    throw InputError(dataset +
                     ": rendered without RGB truth (rgb/, rgb_labels/, rgb_depth_gt/): re-render "
                     "with floorbench dataset make");
  }
  for (const char* sub : {"rgb", "rgb_labels", "rgb_depth_gt"}) {
    if (!fs::is_directory(root / sub)) {
      throw InputError((root / sub).string() + ": folder missing (the dataset is incomplete)");
    }
  }
  return s;
}

// Positions in s.frames of each pair: frames `stride` apart in index order, within one shot.
std::vector<std::pair<std::size_t, std::size_t>> ListPairs(const Sequence& s, int stride,
                                                           int max_pairs) {
  std::vector<std::size_t> order(s.frames.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return s.frames[a].index < s.frames[b].index; });
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  const auto step = static_cast<std::size_t>(stride);
  for (std::size_t i = 0; i + step < order.size(); ++i) {
    if (max_pairs > 0 && static_cast<int>(pairs.size()) >= max_pairs) break;
    const SequenceFrame &a = s.frames[order[i]], &b = s.frames[order[i + step]];
    if (a.shot == b.shot) pairs.emplace_back(order[i], order[i + step]);
  }
  return pairs;
}

void CheckSize(const cv::Mat& image, const CameraIntrinsics& k, const std::string& path) {
  if (k.width > 0 && (image.cols != k.width || image.rows != k.height)) {
    throw InputError(path + ": " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                     ", the dataset's RGB camera is " + std::to_string(k.width) + "x" +
                     std::to_string(k.height));
  }
}

// The detector, built once per R1: the file's for every shot, or each shot's true one.
class Detectors {
 public:
  Detectors(const PairEvaluationOptions& o, const Sequence& s)
      : info_(detectors::FindDetector("homography", detectors::InputKind::kImagePair)),
        options_(detectors::ConfiguredOptions(info_, o.overrides)),
        sequence_(s) {
    if (!o.r1.empty()) file_ = info_.calibration->read(o.r1);
  }

  const DetectorInfo& info() const { return info_; }
  const detectors::Options& options() const { return *options_; }

  const Detector& For(int shot) {
    const int key = file_ ? -1 : shot;
    std::unique_ptr<Detector>& d = built_[key];
    if (!d) {
      calibrations_[key] = file_ ? *file_ : TrueR1(shot);
      d = info_.build(*options_, &calibrations_[key]);
    }
    return *d;
  }
  // The R1 of the first shot, or the file's.
  Json R1Report() {
    For(0);
    return calibrations_.begin()->second.report;
  }

 private:
  // R1 with height from the shot's first RGB pose: a perfect calibration of a rigid rig.
  Calibration TrueR1(int shot) const {
    for (const SequenceFrame& f : sequence_.frames) {
      if (f.shot != shot) continue;
      const double floor_y = sequence_.shots[static_cast<std::size_t>(shot)].floor_y;
      return detectors::HomographyCalibration(
          LevelRotationOfPose(*f.world_from_rgb, floor_y),
          "truth: frame " + std::to_string(f.index) + "'s RGB pose");
    }
    throw std::logic_error("a shot without frames");
  }

  const DetectorInfo& info_;
  std::unique_ptr<detectors::Options> options_;
  const Sequence& sequence_;
  std::optional<Calibration> file_;
  std::map<int, Calibration> calibrations_;
  std::map<int, std::unique_ptr<Detector>> built_;
};

PairRow EvaluatePair(const fs::path& root, const Sequence& s, const SequenceFrame& a,
                     const SequenceFrame& b, Detectors* detectors,
                     const MonoScoringOptions& scoring) {
  const SequenceShot& shot = s.shots[static_cast<std::size_t>(a.shot)];
  const CameraIntrinsics& k = shot.rgb_camera->intrinsics;
  const std::string first = (root / "rgb" / FrameFileName(a.index, "png")).string();
  const std::string second = (root / "rgb" / FrameFileName(b.index, "png")).string();
  const cv::Mat image1 = ReadPairImage(first), image2 = ReadPairImage(second);
  CheckSize(image1, k, first);
  CheckSize(image2, k, second);
  PairGroundTruth truth;
  const std::string labels = (root / "rgb_labels" / FrameFileName(a.index, "png")).string();
  const std::string depth = (root / "rgb_depth_gt" / FrameFileName(a.index, "exr")).string();
  truth.labels = ReadLabels(labels);
  truth.depth = ReadDepth(depth);
  CheckSize(truth.labels, k, labels);
  CheckSize(truth.depth, k, depth);
  if (truth.labels.size() != image1.size()) throw InputError(labels + ": size differs from rgb/");
  if (truth.depth.size() != image1.size()) throw InputError(depth + ": size differs from rgb/");
  truth.world_from_camera1 = *a.world_from_rgb;
  truth.world_from_camera2 = *b.world_from_rgb;
  truth.floor_y = shot.floor_y;
  truth.k = k;
  const Detection run = detectors->For(a.shot).RunPair(image1, image2, k);
  const MonoGroundResult& r = *run.As<MonoGroundResult>();
  PairRow row;
  row.first = a.index;
  row.second = b.index;
  row.score = ScorePair(r, truth, scoring);
  row.milliseconds = run.milliseconds();
  row.iterations = r.search.iterations;
  row.inliers = r.search.inliers;
  row.status = std::string(MonoStatusName(r.mono_status));
  row.features_ms = r.features_ms;
  row.tracking_ms = r.tracking_ms;
  row.search_ms = r.search_ms;
  row.mask_ms = r.mask_ms;
  return row;
}

// Linear interpolation between order statistics (numpy's default); NaN for none.
double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(at));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double Mean(const std::vector<double>& v) {
  return v.empty() ? kNaN
                   : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double Ratio(double a, double b) { return b > 0 ? a / b : kNaN; }

Json Metrics(const std::vector<PairRow>& rows) {
  long tp = 0, fp = 0, fn = 0, tn = 0, undecidable = 0, mistracked = 0, tracks = 0;
  long intersection = 0, union_ = 0, decided = 0, pixels = 0, undecidable_px = 0;
  long binary_intersection = 0, binary_union = 0;
  int with_model = 0, virtual_planes = 0, mixed_planes = 0;
  std::vector<double> yaw, forward, right, ms, iterations, features, tracking, search, mask;
  Json statuses = Json::object();
  for (const PairRow& row : rows) {
    const PairScore& s = row.score;
    statuses[row.status] = statuses.value(row.status, 0) + 1;
    ms.push_back(row.milliseconds);
    features.push_back(row.features_ms);
    tracking.push_back(row.tracking_ms);
    search.push_back(row.search_ms);
    mask.push_back(row.mask_ms);
    if (!s.ok) continue;
    ++with_model;
    virtual_planes += s.virtual_plane;
    mixed_planes += s.mixed_plane;
    tp += s.true_positive;
    fp += s.false_positive;
    fn += s.false_negative;
    tn += s.true_negative;
    undecidable += s.undecidable;
    mistracked += s.mistracked;
    tracks += s.tracks;
    intersection += s.mask_intersection;
    union_ += s.mask_union;
    binary_intersection += s.mask_binary_intersection;
    binary_union += s.mask_binary_union;
    decided += s.mask_decided;
    pixels += s.mask_pixels;
    undecidable_px += s.mask_undecidable;
    yaw.push_back(s.yaw_error_deg);
    forward.push_back(s.forward_error);
    right.push_back(s.right_error);
    iterations.push_back(row.iterations);
  }
  const double precision = Ratio(tp, tp + fp), recall = Ratio(tp, tp + fn);
  return {{"pairs", rows.size()},
          {"pairs_with_model", with_model},
          {"failed_pairs", static_cast<int>(rows.size()) - with_model},
          {"statuses", statuses},
          {"precision", precision},
          {"recall", recall},
          {"f1", Ratio(2 * precision * recall, precision + recall)},
          {"features",
           {{"true_positive", tp},
            {"false_positive", fp},
            {"false_negative", fn},
            {"true_negative", tn},
            {"undecidable", undecidable},
            {"mistracked", mistracked},
            {"tracks", tracks}}},
          {"virtual_plane_rate", Ratio(virtual_planes, with_model)},
          {"virtual_plane_pairs", virtual_planes},
          {"mixed_plane_rate", Ratio(mixed_planes, with_model)},
          {"mixed_plane_pairs", mixed_planes},
          {"yaw_error_deg_median", Percentile(yaw, 0.5)},
          {"yaw_error_deg_p90", Percentile(yaw, 0.9)},
          {"forward_error_median", Percentile(forward, 0.5)},
          {"forward_error_p90", Percentile(forward, 0.9)},
          {"right_error_median", Percentile(right, 0.5)},
          {"right_error_p90", Percentile(right, 0.9)},
          {"mask_iou", Ratio(static_cast<double>(intersection), static_cast<double>(union_))},
          {"mask_iou_binary",
           Ratio(static_cast<double>(binary_intersection), static_cast<double>(binary_union))},
          {"mask_coverage", Ratio(static_cast<double>(decided), static_cast<double>(pixels))},
          {"undecidable_feature_share", Ratio(undecidable, tracks)},
          {"mistracked_share", Ratio(mistracked, tracks)},
          {"undecidable_pixel_share",
           Ratio(static_cast<double>(undecidable_px), static_cast<double>(pixels))},
          {"ms_per_pair_mean", Mean(ms)},
          {"ms_per_pair_median", Percentile(ms, 0.5)},
          {"stage_ms_mean",
           {{"features", Mean(features)},
            {"tracking", Mean(tracking)},
            {"search", Mean(search)},
            {"mask", Mean(mask)}}},
          {"iterations_mean", Mean(iterations)},
          {"iterations_median", Percentile(iterations, 0.5)}};
}

// NaN (nothing to say: a failed pair) is an empty cell.
std::string Csv(double x) {
  if (!std::isfinite(x)) return "";
  std::ostringstream s;
  s.precision(9);
  s << x;
  return s.str();
}

std::string PerPairCsv(const std::vector<PairRow>& rows) {
  std::string csv =
      "first,second,status,tracks,inliers,tp,fp,fn,tn,undecidable,precision,recall,virtual_plane,"
      "mixed_plane,yaw_true,yaw_found,yaw_err,fwd_true,fwd_found,fwd_err,right_true,right_found,"
      "right_err,mask_iou,ms,iterations\n";
  for (const PairRow& row : rows) {
    const PairScore& s = row.score;
    const double found = s.ok ? 1.0 : kNaN;  // multiplies what only a model has
    csv += std::to_string(row.first) + "," + std::to_string(row.second) + "," + row.status + "," +
           std::to_string(s.tracks) + "," + std::to_string(row.inliers) + "," +
           std::to_string(s.true_positive) + "," + std::to_string(s.false_positive) + "," +
           std::to_string(s.false_negative) + "," + std::to_string(s.true_negative) + "," +
           std::to_string(s.undecidable) + "," +
           Csv(found * Ratio(s.true_positive, s.true_positive + s.false_positive)) + "," +
           Csv(found * Ratio(s.true_positive, s.true_positive + s.false_negative)) + "," +
           (s.ok ? (s.virtual_plane ? "1" : "0") : "") + "," +
           (s.ok ? (s.mixed_plane ? "1" : "0") : "") + "," + Csv(s.truth.yaw_left_deg) + "," +
           Csv(found * s.found.yaw_left_deg) + "," + Csv(found * s.yaw_error_deg) + "," +
           Csv(s.truth.forward_over_height) + "," + Csv(found * s.found.forward_over_height) + "," +
           Csv(found * s.forward_error) + "," + Csv(s.truth.right_over_height) + "," +
           Csv(found * s.found.right_over_height) + "," + Csv(found * s.right_error) + "," +
           Csv(Ratio(static_cast<double>(s.mask_intersection), static_cast<double>(s.mask_union))) +
           "," + Csv(row.milliseconds) + "," + std::to_string(row.iterations) + "\n";
  }
  return csv;
}

}  // namespace

cv::Mat ReadPairImage(const std::string& path) { return ReadImage(path); }

PairEvaluationSummary EvaluatePairs(const PairEvaluationOptions& o) {
  if (o.stride < 1) throw InputError("--stride: must be at least 1");
  if (o.max_pairs < 0) throw InputError("--max-pairs: must be 0 (all) or more");
  o.scoring.Check();
  const fs::path root(o.dataset);
  const Sequence s = OpenDataset(o.dataset);
  const auto pairs = ListPairs(s, o.stride, o.max_pairs);
  if (pairs.empty()) {
    throw InputError(o.dataset + ": no two frames " + std::to_string(o.stride) +
                     " apart within one shot (" + std::to_string(s.frames.size()) + " frames)");
  }
  Detectors detectors(o, s);
  PairEvaluationSummary summary;
  summary.method = detectors.options().ToJson()["search"]["method"].get<std::string>();
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    summary.rows.push_back(EvaluatePair(root, s, s.frames[pairs[i].first],
                                        s.frames[pairs[i].second], &detectors, o.scoring));
    if (o.progress) o.progress(static_cast<int>(i + 1), static_cast<int>(pairs.size()));
  }
  Json m = Metrics(summary.rows);
  m["detector"] = detectors.info().name;
  m["method"] = summary.method;
  m["dataset"] = o.dataset;
  m["stride"] = o.stride;
  m["r1"] = detectors.R1Report();
  m["options"] = detectors.options().ToJson();
  m["overrides"] = detectors::OverridesJson(o.overrides);
  m["scoring"] = detectors::OptionsToJson(o.scoring);
  summary.metrics = std::move(m);
  return summary;
}

void WritePairEvaluation(const PairEvaluationSummary& summary, const std::string& folder) {
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw InputError(folder + ": cannot create the report folder (" + ec.message() + ")");
  WriteTextsAtomic({{summary.metrics.dump(2) + "\n", (fs::path(folder) / "metrics.json").string()},
                    {PerPairCsv(summary.rows), (fs::path(folder) / "per_pair.csv").string()}});
}

}  // namespace floorbench::cli
