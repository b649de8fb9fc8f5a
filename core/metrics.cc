#include "core/metrics.h"

#include <cmath>
#include <stdexcept>

namespace floorbench {
namespace {
constexpr int kG = 1;
// A rate with nothing to count does not exist: NaN (JSON null), not 0.
double Ratio(double num, double den) { return den > 0 ? num / den : std::nan(""); }
}  // namespace

std::int64_t LabelScore::TruePositives() const { return confusion[kG][kG]; }
std::int64_t LabelScore::FalsePositives() const { return confusion[2][kG] + confusion[3][kG]; }
std::int64_t LabelScore::FalseNegatives() const { return confusion[kG][2] + confusion[kG][3]; }
std::int64_t LabelScore::TrueNegatives() const {
  return scored - TruePositives() - FalsePositives() - FalseNegatives();
}
double LabelScore::Accuracy() const { return Ratio(TruePositives() + TrueNegatives(), scored); }
double LabelScore::Precision() const {
  return Ratio(TruePositives(), TruePositives() + FalsePositives());
}
double LabelScore::Recall() const {
  return Ratio(TruePositives(), TruePositives() + FalseNegatives());
}
double LabelScore::F1() const {
  return Ratio(2.0 * TruePositives(), 2.0 * TruePositives() + FalsePositives() + FalseNegatives());
}
double LabelScore::IoU() const {
  return Ratio(TruePositives(), TruePositives() + FalsePositives() + FalseNegatives());
}
double LabelScore::LabelAccuracy() const {
  return Ratio(confusion[1][1] + confusion[2][2] + confusion[3][3], scored);
}

LabelScore ScoreLabels(const LabelImage& predicted, const LabelImage& truth) {
  if (predicted.size() != truth.size()) {
    throw std::invalid_argument("ScoreLabels: predicted and truth differ in size");
  }
  // Branch-free: four interleaved 16-bin histograms of (truth, predicted), so random labels
  // cost what coherent ones do; values above 3 count as 0 (not scored).
  std::int64_t bins[4][16] = {};
  auto index = [](std::uint8_t t, std::uint8_t p) {
    return ((t <= 3 ? t : 0) << 2) | (p <= 3 ? p : 0);
  };
  for (int r = 0; r < predicted.rows; ++r) {
    const std::uint8_t* p = predicted.ptr<std::uint8_t>(r);
    const std::uint8_t* t = truth.ptr<std::uint8_t>(r);
    int c = 0;
    for (; c + 4 <= predicted.cols; c += 4) {
      for (int k = 0; k < 4; ++k) ++bins[k][index(t[c + k], p[c + k])];
    }
    for (; c < predicted.cols; ++c) ++bins[0][index(t[c], p[c])];
  }
  LabelScore score;
  for (int tl = 1; tl <= 3; ++tl) {
    for (int pl = 1; pl <= 3; ++pl) {
      for (const auto& b : bins) score.confusion[tl][pl] += b[(tl << 2) | pl];
      score.scored += score.confusion[tl][pl];
    }
  }
  return score;
}

}  // namespace floorbench
