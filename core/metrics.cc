#include "core/metrics.h"

#include <stdexcept>

namespace floorbench {
namespace {
constexpr int kG = 1;
double Ratio(double num, double den) { return den > 0 ? num / den : 0.0; }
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
  LabelScore score;
  for (int r = 0; r < predicted.rows; ++r) {
    const std::uint8_t* p = predicted.ptr<std::uint8_t>(r);
    const std::uint8_t* t = truth.ptr<std::uint8_t>(r);
    for (int c = 0; c < predicted.cols; ++c) {
      if (p[c] == 0 || t[c] == 0 || p[c] > 3 || t[c] > 3) continue;
      ++score.confusion[t[c]][p[c]];
      ++score.scored;
    }
  }
  return score;
}

}  // namespace floorbench
