// Turning per-frame scores into the numbers a study reports: ROC over a threshold grid, its AUC,
// the best threshold, correlations, and what rejecting unreliable frames buys.
#pragma once

#include <string>
#include <vector>

#include "core/metrics.h"
#include "core/segmentation.h"

namespace floorbench {

// One threshold of a sweep: the pooled confusion over every frame, and the per-frame accuracies.
struct ThresholdScore {
  double threshold = 0;
  LabelScore pooled;
  std::vector<double> frame_accuracy;  // NaN for a frame with no scored pixel
  double TruePositiveRate() const { return pooled.Recall(); }
  double FalsePositiveRate() const;  // FP / (FP + TN), 0 when there are no negatives
  double MeanFrameAccuracy() const;  // over the frames that have a value
};

// The labels a frame is scored with. A detector that found no ground model (any failed status)
// says "no ground" for every pixel with depth: giving up costs it the frame's ground pixels,
// instead of dropping the frame from the score.
LabelImage LabelsForScoring(const SegmentationResult& result, const DepthImage& depth);

struct RocSummary {
  double auc = 0;  // area under (FPR, TPR), closed with (0, 0) and (1, 1)
  int best = -1;   // index of the highest pooled accuracy (the lowest threshold on ties)
  double best_threshold = 0;
  double best_accuracy = 0;
};

// Trapezoidal area under the ROC traced by `scores` (any order), from (0, 0) to (1, 1).
RocSummary SummarizeRoc(const std::vector<ThresholdScore>& scores);

// Parses "0.01,0.02,0.05" or "START:STOP:STEP" (STOP included when the steps land on it, within
// rounding).
// Throws InputError naming `what` for an empty, non-numeric or endless grid.
std::vector<double> ParseThresholdGrid(const std::string& text, const std::string& what);

// Pearson correlation of paired values, skipping pairs with a NaN; NaN with fewer than 3 pairs
// or no spread (relative to the values' size).
double PearsonCorrelation(const std::vector<double>& x, const std::vector<double>& y);

// Mean of the values whose `keep` flag is set, skipping NaN; NaN if none. The two must have the
// same length.
double MeanWhere(const std::vector<double>& values, const std::vector<bool>& keep);

}  // namespace floorbench
