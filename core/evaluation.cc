#include "core/evaluation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "core/types.h"

namespace floorbench {
namespace {

constexpr std::size_t kMaxGrid = 10000;  // values of a threshold grid at most

double ParseNumber(const std::string& text, const std::string& what) {
  // Plain decimals only: no spaces, hex or infinities.
  const bool plain =
      !text.empty() && text.find_first_not_of("0123456789.eE+-") == std::string::npos;
  std::size_t used = 0;
  double value = 0;
  try {
    if (plain) value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (!plain || used == 0 || used != text.size() || !std::isfinite(value)) {
    throw InputError(what + ": '" + text + "' is not a number");
  }
  return value;
}

// START:STOP:STEP appended to `grid`.
void AppendRange(const std::string& text, const std::string& what, std::vector<double>* grid) {
  std::vector<std::string> parts;
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, ':');) parts.push_back(part);
  if (parts.size() != 3 || text.back() == ':') {
    throw InputError(what + ": a range is START:STOP:STEP");
  }
  const double start = ParseNumber(parts[0], what), stop = ParseNumber(parts[1], what),
               step = ParseNumber(parts[2], what);
  if (!(step > 0) || stop < start || (stop - start) / step >= static_cast<double>(kMaxGrid)) {
    throw InputError(what + ": need START <= STOP and STEP > 0, at most 10000 values");
  }
  const auto count = static_cast<int>(std::floor((stop - start) / step + 1e-9));
  for (int i = 0; i <= count; ++i) grid->push_back(start + i * step);
  // 0.1 + 2 * 0.1 is 0.30000000000000004: the last value is STOP when it means to be.
  if (std::abs(grid->back() - stop) < 1e-9 * step) grid->back() = stop;
}

}  // namespace

double ThresholdScore::FalsePositiveRate() const {
  const double negatives = static_cast<double>(pooled.FalsePositives() + pooled.TrueNegatives());
  return negatives > 0 ? static_cast<double>(pooled.FalsePositives()) / negatives : 0.0;
}

double ThresholdScore::MeanFrameAccuracy() const {
  return MeanWhere(frame_accuracy, std::vector<bool>(frame_accuracy.size(), true));
}

LabelImage LabelsForScoring(const SegmentationResult& result, const DepthImage& depth) {
  if (result.ok()) return result.labels;
  LabelImage no_ground(depth.size(), ToByte(Label::kInvalid));
  no_ground.setTo(ToByte(Label::kObstacle), depth > 0.f);
  return no_ground;
}

std::vector<LabelScore> ScoreBandSweep(const cv::Mat1f& residual, const DepthImage& depth,
                                       const LabelImage& truth, const std::vector<double>& grid) {
  if (residual.size() != depth.size() || truth.size() != depth.size()) {
    throw std::invalid_argument("ScoreBandSweep: residual, depth and truth differ in size");
  }
  // The bands as LabelsFromResidual compares them (in float), ascending. A pixel with residual e
  // is an obstacle (e < 0) or a drop-off (e > 0) at exactly the bands below |e|: the first k of
  // them. One histogram of k per truth label and sign, then running sums over the bands.
  std::vector<float> sorted;
  for (double t : grid) {
    if (!(t >= 0)) throw std::invalid_argument("ScoreBandSweep: a band below 0");
    sorted.push_back(static_cast<float>(t));
  }
  std::vector<int> order(grid.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return sorted[a] < sorted[b]; });
  std::sort(sorted.begin(), sorted.end());
  const int n = static_cast<int>(sorted.size());
  // hist[(closer * (n + 1) + k) * 4 + truth]
  std::vector<std::int64_t> hist(2 * (n + 1) * 4, 0);
  std::array<std::int64_t, 4> valid{};
  const float* bands = sorted.data();
  for (int r = 0; r < depth.rows; ++r) {
    const float* z = depth.ptr<float>(r);
    const float* e = residual.ptr<float>(r);
    const std::uint8_t* t = truth.ptr<std::uint8_t>(r);
    for (int c = 0; c < depth.cols; ++c) {
      if (!(z[c] > 0.f) || t[c] < 1 || t[c] > 3) continue;
      const float a = std::fabs(e[c]);  // NaN: below no band, ground at all of them
      int k = 0;
      if (n <= 64) {
        for (int i = 0; i < n; ++i) k += bands[i] < a;  // vectorises over the bands
      } else {
        k = static_cast<int>(std::lower_bound(sorted.begin(), sorted.end(), a) - sorted.begin());
      }
      ++hist[((e[c] < 0.f) * (n + 1) + k) * 4 + t[c]];
      ++valid[t[c]];
    }
  }
  std::vector<LabelScore> scores(grid.size());
  std::array<std::int64_t, 4> obstacles{}, drop_offs{};  // at sorted bands below k, for k > p
  for (int k = 1; k <= n; ++k) {
    for (int l = 1; l <= 3; ++l) {
      obstacles[l] += hist[((n + 1) + k) * 4 + l];
      drop_offs[l] += hist[k * 4 + l];
    }
  }
  for (int p = 0; p < n; ++p) {
    LabelScore& s = scores[order[p]];
    for (int l = 1; l <= 3; ++l) {
      s.confusion[l][ToByte(Label::kObstacle)] = obstacles[l];
      s.confusion[l][ToByte(Label::kDropOff)] = drop_offs[l];
      s.confusion[l][ToByte(Label::kGround)] = valid[l] - obstacles[l] - drop_offs[l];
      s.scored += valid[l];
      obstacles[l] -= hist[((n + 1) + p + 1) * 4 + l];
      drop_offs[l] -= hist[(p + 1) * 4 + l];
    }
  }
  return scores;
}

RocSummary SummarizeRoc(const std::vector<ThresholdScore>& scores) {
  RocSummary summary;
  std::vector<std::pair<double, double>> curve = {{0.0, 0.0}, {1.0, 1.0}};
  for (std::size_t i = 0; i < scores.size(); ++i) {
    curve.emplace_back(scores[i].FalsePositiveRate(), scores[i].TruePositiveRate());
    const double accuracy = scores[i].pooled.Accuracy();
    const bool tie_lower =
        accuracy == summary.best_accuracy && scores[i].threshold < summary.best_threshold;
    if (summary.best < 0 || accuracy > summary.best_accuracy || tie_lower) {
      summary.best = static_cast<int>(i);
      summary.best_accuracy = accuracy;
      summary.best_threshold = scores[i].threshold;
    }
  }
  // Sorted by FPR, then TPR, the points form the path the trapezoids integrate.
  std::sort(curve.begin(), curve.end());
  for (std::size_t i = 1; i < curve.size(); ++i) {
    summary.auc +=
        (curve[i].first - curve[i - 1].first) * (curve[i].second + curve[i - 1].second) / 2.0;
  }
  // Without positives or without negatives one of the rates does not exist, nor does the area.
  const bool both_classes =
      !scores.empty() && scores[0].pooled.TruePositives() + scores[0].pooled.FalseNegatives() > 0 &&
      scores[0].pooled.FalsePositives() + scores[0].pooled.TrueNegatives() > 0;
  if (!both_classes) summary.auc = kNaN;
  return summary;
}

std::vector<double> ParseThresholdGrid(const std::string& text, const std::string& what) {
  std::vector<double> grid;
  if (!text.empty() && text.back() == ',') throw InputError(what + ": a trailing comma");
  std::stringstream in(text);
  for (std::string part; std::getline(in, part, ',');) {
    if (part.find(':') != std::string::npos) {
      AppendRange(part, what, &grid);
    } else {
      grid.push_back(ParseNumber(part, what));
    }
    if (grid.size() > kMaxGrid) throw InputError(what + ": more than 10000 values");
  }
  if (grid.empty()) throw InputError(what + ": no thresholds");
  for (double t : grid) {
    if (!(t > 0)) throw InputError(what + ": thresholds must be > 0");
  }
  return grid;
}

std::vector<ThresholdScore> PoolFrameScores(
    const std::vector<std::vector<LabelScore>>& frame_scores, const std::vector<double>& grid,
    const std::vector<bool>& keep) {
  if (!keep.empty() && keep.size() != frame_scores.size()) {
    throw std::invalid_argument("PoolFrameScores: keep and frames differ in length");
  }
  std::vector<ThresholdScore> scores(grid.size());
  for (std::size_t t = 0; t < grid.size(); ++t) {
    scores[t].threshold = grid[t];
    for (std::size_t f = 0; f < frame_scores.size(); ++f) {
      if (!keep.empty() && !keep[f]) continue;
      const LabelScore& s = frame_scores[f].at(t);
      for (int a = 0; a < 4; ++a) {
        for (int b = 0; b < 4; ++b) scores[t].pooled.confusion[a][b] += s.confusion[a][b];
      }
      scores[t].pooled.scored += s.scored;
      scores[t].frame_accuracy.push_back(s.scored > 0 ? s.Accuracy() : kNaN);
    }
  }
  return scores;
}

bool AtGridEdge(const std::vector<double>& grid, int index) {
  if (index < 0 || static_cast<std::size_t>(index) >= grid.size()) return false;
  const auto [low, high] = std::minmax_element(grid.begin(), grid.end());
  if (*low == *high) return false;
  const double t = grid[static_cast<std::size_t>(index)];
  return t == *low || t == *high;
}

SplitHalfScore ChooseOnHalf(const std::vector<std::vector<LabelScore>>& frame_scores,
                            const std::vector<double>& grid, const std::vector<bool>& choosing) {
  if (choosing.size() != frame_scores.size()) {
    throw std::invalid_argument("ChooseOnHalf: choosing and frames differ in length");
  }
  SplitHalfScore split;
  std::vector<bool> reporting(choosing.size());
  for (std::size_t f = 0; f < choosing.size(); ++f) {
    reporting[f] = !choosing[f];
    (choosing[f] ? split.choosing_frames : split.reporting_frames) += 1;
  }
  if (split.choosing_frames == 0 || split.reporting_frames == 0 || grid.empty()) return split;
  const std::vector<ThresholdScore> on_choosing = PoolFrameScores(frame_scores, grid, choosing);
  const std::vector<ThresholdScore> on_reporting = PoolFrameScores(frame_scores, grid, reporting);
  split.chosen = std::max(0, SummarizeRoc(on_choosing).best);
  split.reporting_best = std::max(0, SummarizeRoc(on_reporting).best);
  split.choosing = on_choosing[static_cast<std::size_t>(split.chosen)];
  split.reporting = on_reporting[static_cast<std::size_t>(split.chosen)];
  split.reporting_at_own_best = on_reporting[static_cast<std::size_t>(split.reporting_best)];
  return split;
}

std::vector<bool> EvenFrames(std::size_t frames) {
  std::vector<bool> even(frames);
  for (std::size_t f = 0; f < frames; ++f) even[f] = f % 2 == 0;
  return even;
}

MeanFrameScores MeanOverFrames(const std::vector<LabelScore>& frames) {
  std::vector<double> accuracy, precision, recall, f1, iou;
  for (const LabelScore& s : frames) {
    accuracy.push_back(s.Accuracy());
    precision.push_back(s.Precision());
    recall.push_back(s.Recall());
    f1.push_back(s.F1());
    iou.push_back(s.IoU());
  }
  const std::vector<bool> all(frames.size(), true);
  return {MeanWhere(accuracy, all), MeanWhere(precision, all), MeanWhere(recall, all),
          MeanWhere(f1, all), MeanWhere(iou, all)};
}

double PearsonCorrelation(const std::vector<double>& x, const std::vector<double>& y) {
  double n = 0, sx = 0, sy = 0;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
    if (std::isnan(x[i]) || std::isnan(y[i])) continue;
    ++n;
    sx += x[i];
    sy += y[i];
  }
  if (n < 3) return kNaN;
  const double mx = sx / n, my = sy / n;
  double sxx = 0, syy = 0, sxy = 0;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
    if (std::isnan(x[i]) || std::isnan(y[i])) continue;
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
    sxy += (x[i] - mx) * (y[i] - my);
  }
  // Rounding leaves a constant series a spread of order 1e-32 of its square: call that none.
  const double relative = 1e-20 * n;
  return sxx > relative * mx * mx && syy > relative * my * my && sxx > 0 && syy > 0
             ? sxy / std::sqrt(sxx * syy)
             : kNaN;
}

double MeanWhere(const std::vector<double>& values, const std::vector<bool>& keep) {
  if (values.size() != keep.size()) throw std::invalid_argument("MeanWhere: lengths differ");
  double sum = 0;
  int n = 0;
  for (std::size_t i = 0; i < values.size() && i < keep.size(); ++i) {
    if (!keep[i] || std::isnan(values[i])) continue;
    sum += values[i];
    ++n;
  }
  return n > 0 ? sum / n : kNaN;
}

}  // namespace floorbench
