// Scoring the monocular detector on every (strided) consecutive pair of a rendered dataset
// against the simulator's exact truth: floorbench homography --dataset and experiment homography.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/mono_evaluation.h"
#include "tools/floorbench/detectors/overrides.h"

namespace floorbench::cli {

struct PairEvaluationOptions {
  std::string dataset;  // a dataset rendered with RGB truth (rgb/, rgb_labels/, rgb_depth_gt/)
  // R1.json; empty: R1 (with height) from each shot's first RGB pose, i.e. a perfect calibration.
  std::string r1;
  std::vector<detectors::Override> overrides;  // of the homography detector's options (--set)
  int stride = 1;                              // pairs (i, i + stride) within one shot
  int max_pairs = 0;                           // > 0: at most this many
  MonoScoringOptions scoring;
  // Called after each pair with the number done and the total (a progress bar).
  std::function<void(int done, int total)> progress;
};

// One pair's row of per_pair.csv.
struct PairRow {
  int first = 0, second = 0;  // frame indices
  PairScore score;
  double milliseconds = 0;  // the detector's, whole pair
  int iterations = 0;
  int inliers = 0;
  std::string status;
  double features_ms = 0, tracking_ms = 0, search_ms = 0, mask_ms = 0;  // the detector's stages
};

struct PairEvaluationSummary {
  std::string method;  // the search: paper, 2pt, unconstrained, usac
  std::vector<PairRow> rows;
  // metrics.json: precision, recall, f1, virtual_plane_rate, motion error medians and 90th
  // percentiles, mask_iou, undecidable shares, ms and iterations per pair, failed pairs, statuses,
  // the options and the scoring bounds.
  nlohmann::json metrics;
};

// An image of a pair as it is stored (grey or colour, 8 or 16 bits; PNG, JPEG, ...). Throws
// InputError naming the file: missing, or not an image.
cv::Mat ReadPairImage(const std::string& path);

// Throws InputError naming the dataset and the problem (no RGB truth, one frame, bad R1, ...).
PairEvaluationSummary EvaluatePairs(const PairEvaluationOptions& options);

// DIR/metrics.json and DIR/per_pair.csv, written together atomically (DIR is created).
void WritePairEvaluation(const PairEvaluationSummary& summary, const std::string& folder);

}  // namespace floorbench::cli
