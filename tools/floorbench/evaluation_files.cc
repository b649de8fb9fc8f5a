// The files of an evaluation: metrics.json, roc.csv and per_frame.csv (docs/formats.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include "core/depth_io.h"
#include "tools/floorbench/evaluate_dataset.h"

namespace floorbench::cli {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

Json ScoreJson(const LabelScore& s) {
  return {{"accuracy", s.Accuracy()},
          {"precision", s.Precision()},
          {"recall", s.Recall()},
          {"f1", s.F1()},
          {"iou", s.IoU()},
          {"scored_pixels", s.scored},
          {"label_accuracy", s.LabelAccuracy()}};
}

// A threshold's pooled scores with the mean of its frames' accuracies.
Json ThresholdJson(const ThresholdScore& s) {
  Json j = ScoreJson(s.pooled);
  j["mean_frame_accuracy"] = s.MeanFrameAccuracy();
  return j;
}

// The run at the options as configured: the method's own band, no constant override.
Json AtOptionsJson(const EvaluationSummary& e) {
  const MeanFrameScores& m = e.at_options_means;
  const RunStatistics& r = e.at_options_statistics;
  return {{"threshold_mode", e.threshold_mode.empty() ? Json() : Json(e.threshold_mode)},
          {"threshold", e.at_options.threshold},  // the constant band; null for other modes
          {"options", e.configured_options},
          {"pooled", ScoreJson(e.at_options.pooled)},
          {"mean_per_frame",
           {{"accuracy", m.accuracy},
            {"precision", m.precision},
            {"recall", m.recall},
            {"f1", m.f1},
            {"iou", m.iou}}},
          {"median_ms", r.median_ms},
          {"unreliable_frames", r.unreliable_frames},
          {"failed_frames", r.failed_frames}};
}

// The threshold chosen on the even frames and reported on the odd ones; null without both.
Json SplitHalfJson(const EvaluationSummary& e) {
  const SplitHalfScore& h = e.split_half;
  if (h.chosen < 0) return nullptr;
  return {{"rule", "even frame indices (0, 2, ...) choose the threshold, odd ones report it"},
          {"choosing_frames", h.choosing_frames},
          {"reporting_frames", h.reporting_frames},
          {"threshold", h.choosing.threshold},
          {"at_grid_edge", AtGridEdge(e.grid, h.chosen)},
          {"choosing", ThresholdJson(h.choosing)},
          {"reporting", ThresholdJson(h.reporting)},
          {"reporting_own_best",
           {{"threshold", h.reporting_at_own_best.threshold},
            {"accuracy", h.reporting_at_own_best.pooled.Accuracy()}}}};
}

// Truth (rows) against prediction (columns) over ground, obstacle and drop-off.
Json ConfusionJson(const LabelScore& s) {
  const Label labels[] = {Label::kGround, Label::kObstacle, Label::kDropOff};
  Json table = Json::object();
  for (Label t : labels) {
    for (Label p : labels) {
      table[std::string(LabelName(t))][std::string(LabelName(p))] =
          s.confusion[ToByte(t)][ToByte(p)];
    }
  }
  return table;
}

// NaN (no value: no frames kept, no spread) is an empty CSV cell.
std::string Csv(double x) {
  if (std::isnan(x)) return "";
  std::ostringstream s;
  s.precision(9);
  s << x;
  return s.str();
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

void WritePerFrameCsv(const EvaluationSummary& e, const std::string& path) {
  std::string csv = "frame,accuracy,precision,recall,f1,iou,fit_rms,reliable,status,ms\n";
  const auto t = static_cast<std::size_t>(e.best);
  for (std::size_t i = 0; i < e.outcomes.size(); ++i) {
    const FrameOutcome& f = e.outcomes[i];
    csv += fs::path(e.frames[i]).stem().string() + ",";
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

void WriteEvaluation(const EvaluationSummary& e, const std::string& folder) {
  const fs::path out(folder);
  Json metrics = {{"method", e.method},     {"dataset", e.dataset}, {"frames", e.frames.size()},
                  {"labelled", e.labelled}, {"options", e.options}, {"overrides", e.overrides}};
  if (!e.calibration.is_null()) metrics["calibration"] = e.calibration;
  if (e.labelled) {
    const ThresholdScore& best = e.scores[static_cast<std::size_t>(e.best)];
    metrics["thresholds"] = e.grid;
    metrics["threshold_unit"] = e.threshold_unit;
    metrics["auc"] = e.roc.auc;
    metrics["best_threshold"] = e.roc.best_threshold;
    metrics["best_at_grid_edge"] = e.best_at_grid_edge;
    metrics["best"] = ThresholdJson(best);
    metrics["confusion_at_best"] = ConfusionJson(best.pooled);
    if (best.pooled.scored == 0) {
      metrics["note"] = "nothing was scored: no pixel has both sensor depth and a labelled surface";
    }
    metrics["rejection"] =
        RejectionJson(e.outcomes, best.frame_accuracy, static_cast<std::size_t>(e.best));
    metrics["split_half"] = SplitHalfJson(e);
    metrics["at_options"] = AtOptionsJson(e);
    WriteRocCsv(e.scores, (out / "roc.csv").string());
  } else {
    metrics["note"] = "no labels/ folder: fit statistics and timings only";
  }
  metrics["median_ms"] = e.median_ms;
  metrics["median_fit_rms"] = e.median_fit_rms;
  metrics["unreliable_frames"] = e.unreliable_frames;
  metrics["failed_frames"] = e.failed_frames;  // scored as no ground wherever there is depth
  metrics["detector_runs"] = e.detector_runs;
  WritePerFrameCsv(e, (out / "per_frame.csv").string());
  WriteTextAtomic(metrics.dump(2) + "\n", (out / "metrics.json").string());
}

namespace {

void PrintRow(const char* what, const std::string& threshold, const LabelScore& s,
              double mean_frame_accuracy) {
  std::printf("  %-22s %10s  %8.4f  %9.4f  %6.4f  %6.4f  %6.4f  %8.4f\n", what, threshold.c_str(),
              s.Accuracy(), s.Precision(), s.Recall(), s.F1(), s.IoU(), mean_frame_accuracy);
}

std::string Number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

}  // namespace

void PrintEvaluation(const EvaluationSummary& e, const std::string& dataset,
                     const std::string& folder) {
  std::printf("%s on %s: %zu frames", e.method.c_str(), dataset.c_str(), e.frames.size());
  if (e.labelled) {
    const ThresholdScore& best = e.scores[static_cast<std::size_t>(e.best)];
    std::printf(", AUC %.3f, best threshold %g %s\n", e.roc.auc, e.roc.best_threshold,
                e.threshold_unit.c_str());
    std::printf("  %-22s %10s  %8s  %9s  %6s  %6s  %6s  %8s\n", "", "threshold", "accuracy",
                "precision", "recall", "F1", "IoU", "frames");
    PrintRow("best (all frames)", Number(best.threshold), best.pooled, best.MeanFrameAccuracy());
    const SplitHalfScore& h = e.split_half;
    if (h.chosen >= 0) {
      PrintRow("split half (even->odd)", Number(h.reporting.threshold), h.reporting.pooled,
               h.reporting.MeanFrameAccuracy());
    }
    const std::string mode = e.threshold_mode.empty() ? "options" : e.threshold_mode;
    PrintRow(("at options (" + mode + ")").c_str(),
             std::isnan(e.at_options.threshold) ? "-" : Number(e.at_options.threshold),
             e.at_options.pooled, e.at_options_means.accuracy);
    std::printf(
        "  (pooled over pixels; frames: mean frame accuracy; split half: chosen on the %d "
        "even frames, reported on the %d odd)\n",
        h.choosing_frames, h.reporting_frames);
    if (e.best_at_grid_edge) {
      std::printf(
          "  warning: the best threshold %g is the grid's %s value: the best may lie beyond "
          "it (widen --thresholds)\n",
          e.roc.best_threshold,
          e.roc.best_threshold == *std::min_element(e.grid.begin(), e.grid.end()) ? "smallest"
                                                                                  : "largest");
    }
  } else {
    std::printf(" (no labels: fit statistics and timings only)\n");
  }
  std::printf("  median %.2f ms a frame, %d unreliable, %d detector runs; report in %s\n",
              e.median_ms, e.unreliable_frames, e.detector_runs,
              fs::absolute(folder).string().c_str());
}

}  // namespace floorbench::cli
