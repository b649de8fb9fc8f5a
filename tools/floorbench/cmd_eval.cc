// floorbench eval: one detector over a dataset folder and a threshold grid, scored against the
// ground-truth labels: metrics.json, per_frame.csv, roc.csv and a short table.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "core/curve_detectors.h"
#include "core/depth_io.h"
#include "core/evaluation.h"
#include "tools/floorbench/commands.h"
#include "tools/floorbench/frames.h"
#include "tools/floorbench/methods.h"
#include "tools/floorbench/progress.h"
#include "tools/floorbench/staged_folder.h"

namespace floorbench::cli {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The frames of a dataset folder and, where it has them, their ground-truth labels.
struct Dataset {
  std::vector<std::string> depth, labels;  // labels empty: none
  CameraIntrinsics intrinsics;
  bool explicit_intrinsics = false;
  double depth_scale = 1000;
};

Dataset OpenDataset(const EvalArgs& args) {
  Dataset d;
  const fs::path root(args.dataset);
  if (!fs::is_directory(root)) throw InputError(args.dataset + ": not a folder");
  const bool rendered = fs::is_directory(root / "depth");
  const std::string depth_folder = rendered ? (root / "depth").string() : args.dataset;
  d.depth = ListDepthFrames(depth_folder);
  if (d.depth.empty()) throw InputError(depth_folder + ": no depth frames (.png/.exr)");
  d.depth_scale = args.depth_scale.value_or(IsTumFolder(args.dataset) ? 5000.0 : 1000.0);
  if (!args.intrinsics.empty()) {
    d.intrinsics = ReadIntrinsics(args.intrinsics);
    d.explicit_intrinsics = true;
  } else if (fs::is_regular_file(root / "sequence.json")) {
    std::ifstream in(root / "sequence.json");
    try {
      const Json camera = Json::parse(in).at("depth_camera");
      d.intrinsics = {camera.at("fx"), camera.at("fy"),    camera.at("cx"),
                      camera.at("cy"), camera.at("width"), camera.at("height")};
      d.explicit_intrinsics = true;
    } catch (const Json::exception& e) {
      throw InputError((root / "sequence.json").string() + ": no usable depth_camera (" + e.what() +
                       ")");
    }
    d.intrinsics.Check((root / "sequence.json").string() + ": depth_camera");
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

std::vector<double> DefaultGrid(Method method) {
  switch (method) {
    case Method::kVDisparity:
      return ParseThresholdGrid("0.05:3:0.05", "default grid");  // px of disparity
    case Method::kPlane:
      return ParseThresholdGrid("0.005:0.15:0.005", "default grid");  // m of height
    default:
      return ParseThresholdGrid("0.01:0.3:0.01", "default grid");  // m of depth
  }
}

// A1's reference: the given file, else one fitted on the dataset's ground_only frame.
std::optional<ReferenceCurve> A1Reference(const EvalArgs& args, const Dataset& d) {
  if (!args.reference.empty()) return ReadReferenceCurve(args.reference);
  const fs::path ground = fs::path(args.dataset) / "ground_only" / "depth" / "000000.png";
  if (!fs::is_regular_file(ground)) {
    throw InputError(args.dataset +
                     ": method a1 needs --reference REF.json or a ground_only/ "
                     "frame (dataset make renders one)");
  }
  CameraIntrinsics k = d.intrinsics;
  const DepthImage depth = LoadFrame(ground.string(), &k, d.depth_scale, d.explicit_intrinsics);
  const CurveFitSummary fit = CalibrateReferenceCurve(depth, {});
  if (!fit.ok()) throw InputError(ground.string() + ": reference fit failed: " + fit.message);
  return ReferenceCurve{fit.curve, fit.rms_m, depth.cols, depth.rows, ground.string()};
}

// What one frame gave at each threshold.
struct FrameOutcome {
  std::vector<LabelScore> scores;   // per threshold; empty without labels
  std::vector<double> fit_rms, ms;  // per threshold
  std::vector<bool> reliable;
  std::vector<std::string> status;
};

FrameOutcome EvaluateFrame(const Dataset& d, std::size_t i, Method method,
                           const std::vector<double>& grid, MethodParameters parameters) {
  CameraIntrinsics k = d.intrinsics;
  const DepthImage depth = LoadFrame(d.depth[i], &k, d.depth_scale, d.explicit_intrinsics);
  LabelImage truth;
  if (!d.labels.empty()) {
    truth = ReadLabels(d.labels[i]);
    if (truth.size() != depth.size()) throw InputError(d.labels[i] + ": size differs from depth");
  }
  FrameOutcome out;
  // Without a grid, one run at the method's own default threshold.
  const std::vector<std::optional<double>> runs =
      grid.empty() ? std::vector<std::optional<double>>{std::nullopt}
                   : std::vector<std::optional<double>>(grid.begin(), grid.end());
  for (const std::optional<double>& t : runs) {
    parameters.threshold = t;
    const MethodRun run = RunMethod(method, depth, k, parameters);
    // A failed frame has no fit: NaN, so it never ranks as the best fit.
    out.fit_rms.push_back(run.result.ok() ? run.result.fit_rms : kNaN);
    out.ms.push_back(run.milliseconds);
    out.reliable.push_back(run.result.reliable);
    out.status.push_back(std::string(StatusName(run.result.status)));
    if (!truth.empty())
      out.scores.push_back(ScoreLabels(LabelsForScoring(run.result, depth), truth));
  }
  return out;
}

double Median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

Json ScoreJson(const LabelScore& s) {
  return {{"accuracy", s.Accuracy()},
          {"precision", s.Precision()},
          {"recall", s.Recall()},
          {"f1", s.F1()},
          {"iou", s.IoU()},
          {"scored_pixels", s.scored},
          {"label_accuracy", s.LabelAccuracy()}};
}

// Truth (rows) against prediction (columns) over ground, obstacle and drop-off.
Json ConfusionJson(const LabelScore& s) {
  const char* names[] = {"ground", "obstacle", "drop_off"};
  Json table = Json::object();
  for (int t = 1; t <= 3; ++t) {
    for (int p = 1; p <= 3; ++p) table[names[t - 1]][names[p - 1]] = s.confusion[t][p];
  }
  return table;
}

// NaN (no value: no frames kept, no spread) is written as JSON null.
std::string Csv(double x) {
  if (std::isnan(x)) return "";
  std::ostringstream s;
  s.precision(9);
  s << x;
  return s.str();
}

// Scores of every frame at every threshold, pooled per threshold.
std::vector<ThresholdScore> PoolScores(const std::vector<FrameOutcome>& frames,
                                       const std::vector<double>& grid) {
  std::vector<ThresholdScore> scores(grid.size());
  for (std::size_t t = 0; t < grid.size(); ++t) {
    scores[t].threshold = grid[t];
    for (const FrameOutcome& f : frames) {
      const LabelScore& s = f.scores[t];
      for (int a = 0; a < 4; ++a) {
        for (int b = 0; b < 4; ++b) scores[t].pooled.confusion[a][b] += s.confusion[a][b];
      }
      scores[t].pooled.scored += s.scored;
      scores[t].frame_accuracy.push_back(s.scored > 0 ? s.Accuracy() : kNaN);
    }
  }
  return scores;
}

void WriteRocCsv(const std::vector<ThresholdScore>& scores, const std::string& path) {
  std::string csv = "threshold,tpr,fpr,accuracy,mean_frame_accuracy,precision,recall,f1,iou\n";
  for (const ThresholdScore& s : scores) {
    csv += Csv(s.threshold) + "," + Csv(s.TruePositiveRate()) + "," + Csv(s.FalsePositiveRate()) +
           "," + Csv(s.pooled.Accuracy()) + "," + Csv(s.MeanFrameAccuracy()) + "," +
           Csv(s.pooled.Precision()) + "," + Csv(s.pooled.Recall()) + "," + Csv(s.pooled.F1()) +
           "," + Csv(s.pooled.IoU()) + "\n";
  }
  WriteTextAtomic(csv, path);
}

void WritePerFrameCsv(const Dataset& d, const std::vector<FrameOutcome>& frames, int at,
                      const std::string& path) {
  std::string csv = "frame,accuracy,precision,recall,f1,iou,fit_rms,reliable,status,ms\n";
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const FrameOutcome& f = frames[i];
    const auto t = static_cast<std::size_t>(at);
    csv += fs::path(d.depth[i]).stem().string() + ",";
    if (!f.scores.empty() && f.scores[t].scored > 0) {
      const LabelScore& s = f.scores[t];
      csv += Csv(s.Accuracy()) + "," + Csv(s.Precision()) + "," + Csv(s.Recall()) + "," +
             Csv(s.F1()) + "," + Csv(s.IoU()) + ",";
    } else {
      csv += ",,,,,";
    }
    csv += Csv(f.fit_rms[t]) + "," + (f.reliable[t] ? "1" : "0") + "," + f.status[t] + "," +
           Csv(f.ms[t]) + "\n";
  }
  WriteTextAtomic(csv, path);
}

// What rejecting frames buys: by the detector's own flag, and by the fit error's top decile.
Json RejectionJson(const std::vector<FrameOutcome>& frames, const std::vector<double>& accuracy,
                   std::size_t t) {
  std::vector<double> rms;
  std::vector<bool> reliable, all(frames.size(), true), low_rms;
  for (const FrameOutcome& f : frames) {
    rms.push_back(f.fit_rms[t]);
    reliable.push_back(f.reliable[t]);
  }
  // The tenth of the fitted frames with the largest error; failed frames (NaN) have no fit.
  std::vector<double> sorted;
  for (double r : rms) {
    if (std::isfinite(r)) sorted.push_back(r);
  }
  std::sort(sorted.begin(), sorted.end());
  const std::size_t rejected = sorted.size() / 10;
  const double cut = rejected > 0 ? sorted[sorted.size() - rejected - 1] : kNaN;
  for (double r : rms) low_rms.push_back(rejected == 0 || !(r > cut));
  const auto count = [](const std::vector<bool>& keep) {
    return static_cast<int>(std::count(keep.begin(), keep.end(), false));
  };
  return {{"all_frames_mean_accuracy", MeanWhere(accuracy, all)},
          {"unreliable_flag",
           {{"rejected", count(reliable)}, {"kept_mean_accuracy", MeanWhere(accuracy, reliable)}}},
          {"fit_rms_top_decile",
           {{"rms_cut", cut},
            {"rejected", count(low_rms)},
            {"kept_mean_accuracy", MeanWhere(accuracy, low_rms)}}},
          {"fit_rms_accuracy_correlation", PearsonCorrelation(rms, accuracy)}};
}

}  // namespace

int RunEval(const EvalArgs& args) {
  const Method method = ParseMethod(args.method);
  const Dataset d = OpenDataset(args);
  const bool labelled = !d.labels.empty();
  MethodParameters parameters;
  if (method == Method::kA1) parameters.reference = A1Reference(args, d);
  std::vector<double> grid;
  if (!args.thresholds.empty() && !labelled) {
    throw InputError(args.dataset +
                     ": --thresholds needs ground-truth labels (a labels/ folder); "
                     "without them eval reports fit statistics at the method's default");
  }
  if (!args.thresholds.empty()) grid = ParseThresholdGrid(args.thresholds, "--thresholds");
  if (grid.empty() && labelled) grid = DefaultGrid(method);
  if (!grid.empty()) parameters.threshold_mode = "constant";  // a grid is of constant bands
  if (fs::exists(args.out) && (!fs::is_directory(args.out) || !fs::is_empty(args.out))) {
    throw InputError(args.out + ": exists and is not an empty folder (choose a new folder)");
  }
  StagedFolder out(args.out);

  const std::size_t n = d.depth.size();
  std::vector<FrameOutcome> frames(n);
  ProgressBar bar("eval " + args.method, static_cast<int>(n));
  std::atomic<int> done{0};
  tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
    frames[i] = EvaluateFrame(d, i, method, grid, parameters);
    bar.Update(++done);
  });
  bar.Finish();

  Json metrics = {{"method", args.method},
                  {"dataset", fs::absolute(args.dataset).string()},
                  {"frames", n},
                  {"labelled", labelled}};
  int at = 0;
  if (labelled) {
    const std::vector<ThresholdScore> scores = PoolScores(frames, grid);
    const RocSummary roc = SummarizeRoc(scores);
    at = roc.best;
    const ThresholdScore& best = scores[static_cast<std::size_t>(at)];
    metrics["thresholds"] = grid;
    metrics["threshold_unit"] = method == Method::kVDisparity ? "px of disparity"
                                : method == Method::kPlane    ? "m of height"
                                                              : "m of depth";
    metrics["auc"] = roc.auc;
    metrics["best_threshold"] = roc.best_threshold;
    metrics["best"] = ScoreJson(best.pooled);
    metrics["best"]["mean_frame_accuracy"] = best.MeanFrameAccuracy();
    metrics["confusion_at_best"] = ConfusionJson(best.pooled);
    if (best.pooled.scored == 0) {
      metrics["note"] = "nothing was scored: no pixel has both sensor depth and a labelled surface";
    }
    metrics["rejection"] = RejectionJson(frames, best.frame_accuracy, static_cast<std::size_t>(at));
    WriteRocCsv(scores, out.Path("roc.csv"));
  } else {
    metrics["note"] = "no labels/ folder: fit statistics and timings only";
  }
  std::vector<double> ms, rms;
  int unreliable = 0, failed = 0;
  for (const FrameOutcome& f : frames) {
    failed += f.status[static_cast<std::size_t>(at)] == "ok" ? 0 : 1;
    ms.push_back(f.ms[static_cast<std::size_t>(at)]);
    const double r = f.fit_rms[static_cast<std::size_t>(at)];
    if (std::isfinite(r)) rms.push_back(r);
    unreliable += f.reliable[static_cast<std::size_t>(at)] ? 0 : 1;
  }
  metrics["median_ms"] = Median(ms);
  metrics["median_fit_rms"] = Median(rms);
  metrics["unreliable_frames"] = unreliable;
  metrics["failed_frames"] = failed;  // scored as no ground wherever there is depth
  WritePerFrameCsv(d, frames, at, out.Path("per_frame.csv"));
  WriteTextAtomic(metrics.dump(2) + "\n", out.Path("metrics.json"));
  out.Commit();

  std::printf("%s on %s: %zu frames", args.method.c_str(), args.dataset.c_str(), n);
  if (labelled) {
    const Json& b = metrics["best"];
    // JSON null (no value) prints as nan.
    const auto num = [](const Json& x) { return x.is_number() ? x.get<double>() : kNaN; };
    std::printf(", AUC %.3f, best threshold %g %s\n", num(metrics["auc"]),
                num(metrics["best_threshold"]),
                metrics["threshold_unit"].get<std::string>().c_str());
    std::printf("  accuracy %.4f  precision %.4f  recall %.4f  F1 %.4f  IoU %.4f\n",
                num(b["accuracy"]), num(b["precision"]), num(b["recall"]), num(b["f1"]),
                num(b["iou"]));
  } else {
    std::printf(" (no labels: fit statistics and timings only)\n");
  }
  std::printf("  median %.2f ms a frame, %d unreliable; report in %s\n", Median(ms), unreliable,
              fs::absolute(args.out).string().c_str());
  return 0;
}

}  // namespace floorbench::cli
