// Scoring label images against ground truth.
#pragma once

#include <array>
#include <cstdint>

#include "core/types.h"

namespace floorbench {

struct LabelScore {
  // confusion[truth][predicted] over the four label values.
  std::array<std::array<std::int64_t, 4>, 4> confusion{};
  std::int64_t scored = 0;  // pixels with valid depth (predicted != invalid) and a known truth

  // Binary ground vs not-ground over the scored pixels (ground is the positive class).
  std::int64_t TruePositives() const;
  std::int64_t FalsePositives() const;
  std::int64_t FalseNegatives() const;
  std::int64_t TrueNegatives() const;
  double Accuracy() const;
  double Precision() const;
  double Recall() const;
  double F1() const;
  double IoU() const;
  // Fraction of the scored pixels whose full label (ground / obstacle / drop-off) is right.
  double LabelAccuracy() const;
};

// Pixels the detector left invalid (no depth) and pixels with truth 0 are not scored.
LabelScore ScoreLabels(const LabelImage& predicted, const LabelImage& truth);

}  // namespace floorbench
