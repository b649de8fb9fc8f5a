#include "tools/floorbench/evaluate_dataset.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <limits>

#include "core/depth_io.h"
#include "core/sequence.h"
#include "sim/parallel.h"
#include "tools/floorbench/frames.h"

namespace floorbench::cli {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using detectors::Calibration;
using detectors::Detection;
using detectors::Detector;
using detectors::DetectorInfo;
using detectors::Options;

// The frames of a dataset folder and, where it has them, their ground-truth labels.
struct Dataset {
  std::vector<std::string> depth, labels;  // labels empty: none
  CameraIntrinsics intrinsics;
  bool explicit_intrinsics = false;
  double depth_scale = 1000;
};

Dataset OpenDataset(const EvaluationOptions& o) {
  Dataset d;
  const fs::path root(o.dataset);
  if (!fs::is_directory(root)) throw InputError(o.dataset + ": not a folder");
  const bool rendered = fs::is_directory(root / "depth");
  const std::string depth_folder = rendered ? (root / "depth").string() : o.dataset;
  d.depth = ListDepthFrames(depth_folder);
  if (d.depth.empty()) throw InputError(depth_folder + ": no depth frames (.png/.exr)");
  d.depth_scale = o.depth_scale.value_or(IsTumFolder(o.dataset) ? 5000.0 : 1000.0);
  if (!o.intrinsics.empty()) {
    d.intrinsics = ReadIntrinsics(o.intrinsics);
    d.explicit_intrinsics = true;
  } else if (fs::is_regular_file(root / "sequence.json")) {
    d.intrinsics = ReadSequence((root / "sequence.json").string()).depth_camera;
    d.explicit_intrinsics = true;
  } else if (fs::is_regular_file(root / "intrinsics.yaml")) {  // a recording (live --record)
    d.intrinsics = ReadIntrinsics((root / "intrinsics.yaml").string());
    d.explicit_intrinsics = true;
  }
  if (fs::is_directory(root / "labels")) {
    for (const std::string& frame : d.depth) {
      const fs::path label = root / "labels" / (fs::path(frame).stem().string() + ".png");
      if (!fs::is_regular_file(label)) throw InputError(label.string() + ": label image missing");
      d.labels.push_back(label.string());
    }
  }
  return d;
}

// The detector's calibration: the given file, else one made on the dataset's ground_only frame.
std::optional<Calibration> MakeCalibration(const DetectorInfo& info, const Options& options,
                                           const EvaluationOptions& o, const Dataset& d) {
  if (!info.calibration) return std::nullopt;
  if (!o.calibration.empty()) return info.calibration->read(o.calibration);
  const fs::path ground = fs::path(o.dataset) / "ground_only" / "depth" / "000000.png";
  if (!fs::is_regular_file(ground)) {
    throw InputError(o.dataset + ": method " + info.name + " needs a " + info.calibration->what +
                     ": --reference REF.json or a ground_only/ frame (dataset make renders one)");
  }
  CameraIntrinsics k = d.intrinsics;
  const DepthImage depth = LoadFrame(ground.string(), &k, d.depth_scale, d.explicit_intrinsics);
  return info.calibration->make(depth, k, options, ground.string());
}

// One detector per threshold of the grid (constant bands), then one with the options as they are.
std::vector<std::unique_ptr<Detector>> BuildDetectors(const DetectorInfo& info,
                                                      const Options& options,
                                                      const std::vector<double>& grid,
                                                      const Calibration* calibration,
                                                      Json* options_at) {
  std::vector<std::unique_ptr<Detector>> built;
  for (double t : grid) {
    std::unique_ptr<Options> at = options.Clone();
    if (!at->Set("threshold.mode", "constant", "threshold grid") ||
        !at->Set("threshold.constant", t, "threshold grid")) {
      throw InputError("method " + info.name + " has no threshold to sweep");
    }
    detectors::ApplyOverrides(info, {}, at.get());
    built.push_back(info.build(*at, calibration));
    options_at->push_back(at->ToJson());
  }
  built.push_back(info.build(options, calibration));
  options_at->push_back(options.ToJson());
  return built;
}

// One detector run's entry of a FrameOutcome: its statistics, and its score when there is truth.
void Record(const Detection& run, const LabelScore* score, FrameOutcome* out) {
  const SegmentationResult& r = run.result();
  // A failed frame has no fit: NaN, so it never ranks as the best fit.
  out->fit_rms.push_back(r.ok() ? r.fit_rms : kNaN);
  out->ms.push_back(run.milliseconds());
  out->reliable.push_back(r.reliable);
  out->status.push_back(std::string(StatusName(r.status)));
  if (score != nullptr) out->scores.push_back(*score);
}

// Every threshold of the grid from the run at its first one, when that run has residuals (the
// detector's fit does not depend on the band): false when it has none, and nothing is recorded.
bool SweepFromOneRun(const Detection& run, const DepthImage& depth, const LabelImage& truth,
                     const std::vector<double>& grid, FrameOutcome* out) {
  const SegmentationResult& r = run.result();
  if (r.ok() && r.residual.empty()) return false;
  std::vector<LabelScore> scores;
  if (!truth.empty()) {
    scores = r.ok() ? ScoreBandSweep(r.residual, depth, truth, grid)
                    : std::vector<LabelScore>(grid.size(),
                                              ScoreLabels(LabelsForScoring(r, depth), truth));
  }
  for (std::size_t t = 0; t < grid.size(); ++t) {
    Record(run, truth.empty() ? nullptr : &scores[t], out);
  }
  return true;
}

FrameOutcome EvaluateFrame(const Dataset& d, std::size_t i,
                           const std::vector<std::unique_ptr<Detector>>& detectors,
                           const std::vector<double>& grid, bool one_pass, int* runs) {
  CameraIntrinsics k = d.intrinsics;
  const DepthImage depth = LoadFrame(d.depth[i], &k, d.depth_scale, d.explicit_intrinsics);
  LabelImage truth;
  if (!d.labels.empty()) {
    truth = ReadLabels(d.labels[i]);
    if (truth.size() != depth.size()) throw InputError(d.labels[i] + ": size differs from depth");
  }
  FrameOutcome out;
  std::size_t next = 0;
  if (one_pass && !grid.empty()) {
    const Detection run = detectors[0]->Run(depth, k);
    ++*runs;
    if (SweepFromOneRun(run, depth, truth, grid, &out)) {
      next = grid.size();
    } else {  // no residuals: this run serves its own threshold, the others run below
      const LabelScore score =
          truth.empty() ? LabelScore{} : ScoreLabels(LabelsForScoring(run.result(), depth), truth);
      Record(run, truth.empty() ? nullptr : &score, &out);
      next = 1;
    }
  }
  for (std::size_t j = next; j < detectors.size(); ++j) {
    const Detection run = detectors[j]->Run(depth, k);
    ++*runs;
    const LabelScore score =
        truth.empty() ? LabelScore{} : ScoreLabels(LabelsForScoring(run.result(), depth), truth);
    Record(run, truth.empty() ? nullptr : &score, &out);
  }
  return out;
}

double Median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Timing and fit statistics of the run at entry `at` of every frame.
RunStatistics Statistics(const std::vector<FrameOutcome>& frames, std::size_t at) {
  RunStatistics s;
  std::vector<double> ms, rms;
  for (const FrameOutcome& f : frames) {
    s.failed_frames += f.status[at] == "ok" ? 0 : 1;
    ms.push_back(f.ms[at]);
    if (std::isfinite(f.fit_rms[at])) rms.push_back(f.fit_rms[at]);
    s.unreliable_frames += f.reliable[at] ? 0 : 1;
  }
  s.median_ms = Median(ms);
  s.median_fit_rms = Median(rms);
  return s;
}

// The scores, the best threshold, its split-half counterpart and the run at the options.
void Score(EvaluationSummary* s) {
  std::vector<std::vector<LabelScore>> frame_scores, at_options;
  std::vector<LabelScore> at_options_frames;
  for (const FrameOutcome& f : s->outcomes) {
    frame_scores.push_back(f.scores);
    at_options.push_back({f.scores[s->AtOptionsIndex()]});
    at_options_frames.push_back(f.scores[s->AtOptionsIndex()]);
  }
  s->scores = PoolFrameScores(frame_scores, s->grid);
  s->roc = SummarizeRoc(s->scores);
  s->best = std::max(0, s->roc.best);
  s->best_at_grid_edge = AtGridEdge(s->grid, s->best);
  s->split_half = ChooseOnHalf(frame_scores, s->grid, EvenFrames(frame_scores.size()));
  // A constant band has its threshold; a sensor-aware or self-calibrated one has none.
  const double band = s->threshold_mode == "constant"
                          ? s->configured_options.at("threshold").at("constant").get<double>()
                          : kNaN;
  s->at_options = PoolFrameScores(at_options, {band}).front();
  s->at_options_means = MeanOverFrames(at_options_frames);
}

}  // namespace

EvaluationSummary EvaluateDataset(const EvaluationOptions& o) {
  const DetectorInfo& info = detectors::FindDetector(o.method, detectors::InputKind::kDepthFrame);
  const std::unique_ptr<Options> options = detectors::ConfiguredOptions(info, o.overrides);
  const Dataset d = OpenDataset(o);
  EvaluationSummary s;
  s.method = info.name;
  s.dataset = fs::absolute(o.dataset).string();
  s.threshold_unit = info.threshold_unit;
  s.frames = d.depth;
  s.labelled = !d.labels.empty();
  s.overrides = detectors::OverridesJson(o.overrides);
  s.configured_options = options->ToJson();
  if (s.configured_options.contains("threshold")) {
    s.threshold_mode = s.configured_options["threshold"].value("mode", "");
  }
  if (!o.thresholds.empty() && !s.labelled) {
    throw InputError(o.dataset +
                     ": --thresholds needs ground-truth labels (a labels/ folder); "
                     "without them eval reports fit statistics at the method's default");
  }
  if (!o.thresholds.empty()) s.grid = ParseThresholdGrid(o.thresholds, "--thresholds");
  if (s.grid.empty() && s.labelled) s.grid = ParseThresholdGrid(info.default_grid, "default grid");
  const std::optional<Calibration> calibration = MakeCalibration(info, *options, o, d);
  if (calibration) s.calibration = calibration->report;
  Json options_at = Json::array();
  const std::vector<std::unique_ptr<Detector>> built =
      BuildDetectors(info, *options, s.grid, calibration ? &*calibration : nullptr, &options_at);

  const std::size_t n = d.depth.size();
  s.outcomes.resize(n);
  std::atomic<int> done{0}, runs{0};
  const bool one_pass = !o.per_threshold &&
                        std::all_of(s.grid.begin(), s.grid.end(), [](double t) { return t >= 0; });
  sim::ParallelFor(std::size_t{0}, n, [&](std::size_t i) {
    int frame_runs = 0;
    s.outcomes[i] = EvaluateFrame(d, i, built, s.grid, one_pass, &frame_runs);
    runs += frame_runs;
    if (o.progress) o.progress(++done, static_cast<int>(n));
  });
  s.detector_runs = runs;
  if (s.labelled) Score(&s);
  s.options = options_at[static_cast<std::size_t>(s.best)];
  const RunStatistics best = Statistics(s.outcomes, static_cast<std::size_t>(s.best));
  s.median_ms = best.median_ms;
  s.median_fit_rms = best.median_fit_rms;
  s.unreliable_frames = best.unreliable_frames;
  s.failed_frames = best.failed_frames;
  s.at_options_statistics = Statistics(s.outcomes, s.AtOptionsIndex());
  return s;
}

}  // namespace floorbench::cli
