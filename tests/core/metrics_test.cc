#include "core/metrics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

namespace floorbench {
namespace {

struct Cell {
  int truth, predicted, count;
};

// 100 pixels with a known confusion, scattered over a 10x10 image in a fixed random order.
//   scored: TP 30, FN 5 + 3, FP 4 + 2, TN 20 + 6 + 7 + 1 = 34 -> 78 scored pixels
//   not scored: 8 predicted invalid, 9 truth unknown, 5 both
const std::vector<Cell> kCells = {
    {1, 1, 30}, {1, 2, 5}, {1, 3, 3}, {2, 1, 4}, {3, 1, 2}, {2, 2, 20},
    {3, 3, 6},  {2, 3, 7}, {3, 2, 1}, {1, 0, 8}, {0, 1, 9}, {0, 0, 5},
};

void Fill(const std::vector<Cell>& cells, int rows, int cols, std::uint32_t seed,
          LabelImage* predicted, LabelImage* truth) {
  std::vector<int> order(rows * cols);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937(seed));
  *predicted = LabelImage(rows, cols, std::uint8_t{0});
  *truth = LabelImage(rows, cols, std::uint8_t{0});
  size_t next = 0;
  for (const Cell& cell : cells) {
    for (int i = 0; i < cell.count; ++i, ++next) {
      ASSERT_LT(next, order.size());
      (*predicted)(order[next] / cols, order[next] % cols) = cell.predicted;
      (*truth)(order[next] / cols, order[next] % cols) = cell.truth;
    }
  }
  ASSERT_EQ(next, order.size());
}

TEST(ScoreLabels, CountsTheKnownConfusion) {
  LabelImage predicted, truth;
  Fill(kCells, 10, 10, 3, &predicted, &truth);
  const LabelScore score = ScoreLabels(predicted, truth);
  EXPECT_EQ(score.scored, 78);
  EXPECT_EQ(score.confusion[1][1], 30);
  EXPECT_EQ(score.confusion[1][2], 5);
  EXPECT_EQ(score.confusion[1][3], 3);
  EXPECT_EQ(score.confusion[2][1], 4);
  EXPECT_EQ(score.confusion[3][1], 2);
  EXPECT_EQ(score.confusion[2][2], 20);
  EXPECT_EQ(score.confusion[3][3], 6);
  EXPECT_EQ(score.confusion[2][3], 7);
  EXPECT_EQ(score.confusion[3][2], 1);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(score.confusion[0][i], 0) << i;  // truth unknown: not scored
    EXPECT_EQ(score.confusion[i][0], 0) << i;  // predicted invalid: not scored
  }
  EXPECT_EQ(score.TruePositives(), 30);
  EXPECT_EQ(score.FalsePositives(), 6);
  EXPECT_EQ(score.FalseNegatives(), 8);
  EXPECT_EQ(score.TrueNegatives(), 34);
}

TEST(ScoreLabels, RatiosMatchHandComputedFractions) {
  LabelImage predicted, truth;
  Fill(kCells, 10, 10, 11, &predicted, &truth);
  const LabelScore score = ScoreLabels(predicted, truth);
  EXPECT_DOUBLE_EQ(score.Accuracy(), 64.0 / 78.0);       // (TP + TN) / scored
  EXPECT_DOUBLE_EQ(score.Precision(), 30.0 / 36.0);      // TP / (TP + FP)
  EXPECT_DOUBLE_EQ(score.Recall(), 30.0 / 38.0);         // TP / (TP + FN)
  EXPECT_DOUBLE_EQ(score.F1(), 60.0 / 74.0);             // 2 TP / (2 TP + FP + FN)
  EXPECT_DOUBLE_EQ(score.IoU(), 30.0 / 44.0);            // TP / (TP + FP + FN)
  EXPECT_DOUBLE_EQ(score.LabelAccuracy(), 56.0 / 78.0);  // (30 + 20 + 6) / scored
  // F1 is the harmonic mean of precision and recall.
  const double p = score.Precision(), r = score.Recall();
  EXPECT_NEAR(score.F1(), 2 * p * r / (p + r), 1e-15);
}

TEST(ScoreLabels, DoesNotDependOnPixelPositions) {
  LabelImage p1, t1, p2, t2;
  Fill(kCells, 10, 10, 1, &p1, &t1);
  Fill(kCells, 4, 25, 2, &p2, &t2);
  const LabelScore a = ScoreLabels(p1, t1), b = ScoreLabels(p2, t2);
  EXPECT_EQ(a.confusion, b.confusion);
  EXPECT_EQ(a.scored, b.scored);
  const LabelScore c = ScoreLabels(LabelImage(p1.t()), LabelImage(t1.t()));
  EXPECT_EQ(a.confusion, c.confusion);
}

TEST(ScoreLabels, SmallImageByHand) {
  // truth            predicted
  //  1 1 2 0          1 2 2 1
  //  1 1 2 3          1 1 3 3
  //  1 1 3 3          0 1 1 3
  //  0 0 1 1          1 0 1 2
  const LabelImage truth =
      (cv::Mat_<std::uint8_t>(4, 4) << 1, 1, 2, 0, 1, 1, 2, 3, 1, 1, 3, 3, 0, 0, 1, 1);
  const LabelImage predicted =
      (cv::Mat_<std::uint8_t>(4, 4) << 1, 2, 2, 1, 1, 1, 3, 3, 0, 1, 1, 3, 1, 0, 1, 2);
  const LabelScore score = ScoreLabels(predicted, truth);
  // Scored: all but (0,3), (2,0), (3,0), (3,1) -> 12.
  EXPECT_EQ(score.scored, 12);
  EXPECT_EQ(score.TruePositives(), 5);   // (0,0) (1,0) (1,1) (2,1) (3,2)
  EXPECT_EQ(score.FalseNegatives(), 2);  // (0,1) -> 2, (3,3) -> 2
  EXPECT_EQ(score.FalsePositives(), 1);  // (2,2): truth 3, predicted 1
  EXPECT_EQ(score.TrueNegatives(), 4);   // (0,2) 2->2, (1,2) 2->3, (1,3) 3->3, (2,3) 3->3
  EXPECT_DOUBLE_EQ(score.Accuracy(), 9.0 / 12.0);
  EXPECT_DOUBLE_EQ(score.Precision(), 5.0 / 6.0);
  EXPECT_DOUBLE_EQ(score.Recall(), 5.0 / 7.0);
  EXPECT_DOUBLE_EQ(score.F1(), 10.0 / 13.0);
  EXPECT_DOUBLE_EQ(score.IoU(), 5.0 / 8.0);
  EXPECT_DOUBLE_EQ(score.LabelAccuracy(), 8.0 / 12.0);  // 5 ground + (0,2) + (1,3) + (2,3)
}

TEST(ScoreLabels, PerfectPrediction) {
  LabelImage predicted, truth;
  Fill({{1, 1, 40}, {2, 2, 30}, {3, 3, 30}}, 10, 10, 5, &predicted, &truth);
  const LabelScore score = ScoreLabels(predicted, truth);
  EXPECT_EQ(score.scored, 100);
  EXPECT_DOUBLE_EQ(score.Accuracy(), 1.0);
  EXPECT_DOUBLE_EQ(score.Precision(), 1.0);
  EXPECT_DOUBLE_EQ(score.Recall(), 1.0);
  EXPECT_DOUBLE_EQ(score.F1(), 1.0);
  EXPECT_DOUBLE_EQ(score.IoU(), 1.0);
  EXPECT_DOUBLE_EQ(score.LabelAccuracy(), 1.0);
}

// A rate with nothing to count does not exist: NaN (null in JSON), never a made-up 0.
TEST(ScoreLabels, EmptyScoreGivesNan) {
  const LabelScore empty;
  for (double x : {empty.Accuracy(), empty.Precision(), empty.Recall(), empty.F1(), empty.IoU(),
                   empty.LabelAccuracy()}) {
    EXPECT_TRUE(std::isnan(x));
  }
  // Everything predicted invalid, or no truth: nothing scored.
  const LabelImage zeros(4, 4, std::uint8_t{0}), ground(4, 4, std::uint8_t{1});
  for (const LabelScore& s : {ScoreLabels(zeros, ground), ScoreLabels(ground, zeros)}) {
    EXPECT_EQ(s.scored, 0);
    EXPECT_EQ(s.TrueNegatives(), 0);
    EXPECT_TRUE(std::isnan(s.Accuracy()));
    EXPECT_TRUE(std::isnan(s.F1()));
    EXPECT_TRUE(std::isnan(s.IoU()));
  }
  // No ground anywhere: precision, recall, F1, IoU have empty denominators; accuracy does not.
  const LabelImage obstacles(4, 4, std::uint8_t{2});
  const LabelScore s = ScoreLabels(obstacles, obstacles);
  EXPECT_EQ(s.TrueNegatives(), 16);
  EXPECT_DOUBLE_EQ(s.Accuracy(), 1.0);
  EXPECT_TRUE(std::isnan(s.Precision()));
  EXPECT_TRUE(std::isnan(s.Recall()));
  EXPECT_TRUE(std::isnan(s.F1()));
  EXPECT_TRUE(std::isnan(s.IoU()));
}

TEST(ScoreLabels, SizeMismatchThrows) {
  EXPECT_THROW(ScoreLabels(LabelImage(4, 4, std::uint8_t{1}), LabelImage(4, 5, std::uint8_t{1})),
               std::invalid_argument);
  EXPECT_THROW(ScoreLabels(LabelImage(4, 5, std::uint8_t{1}), LabelImage(5, 4, std::uint8_t{1})),
               std::invalid_argument);
  EXPECT_NO_THROW(
      ScoreLabels(LabelImage(5, 4, std::uint8_t{1}), LabelImage(5, 4, std::uint8_t{1})));
}

}  // namespace
}  // namespace floorbench
