// The sensor models' noise: the Gaussian table's quantiles and moments, and streams that depend on
// the seed and row alone.
#include "sim/noise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace floorbench::sim {
namespace {

TEST(Noise, TableHoldsTheNormalQuantilesAndItsMoments) {
  const std::vector<float>& q = NormalQuantiles();
  ASSERT_EQ(q.size(), 65536u);
  // Phi(q_i) = (i + 0.5) / 2^16 at a few points, tails included.
  for (const int i : {0, 1, 100, 20000, 32767, 32768, 50000, 65535}) {
    const double p = 0.5 * std::erfc(-q[i] / std::numbers::sqrt2);
    EXPECT_NEAR(p, (i + 0.5) / 65536, 1e-7) << i;
  }
  double sum = 0, sum2 = 0, sum4 = 0;
  for (const float x : q) sum += x, sum2 += x * x, sum4 += static_cast<double>(x) * x * x * x;
  EXPECT_NEAR(sum / q.size(), 0.0, 1e-6);
  EXPECT_NEAR(sum2 / q.size(), 1.0, 5e-4);  // the tails past 4.3 sigma are cut
  EXPECT_NEAR(sum4 / q.size(), 3.0, 0.01);
}

TEST(Noise, StreamsDependOnSeedAndRowAloneAndLookGaussian) {
  RowNoise a(7, 3), b(7, 3), other_row(7, 4), other_seed(8, 3);
  double sum = 0, sum2 = 0, uniform = 0;
  int same_row = 0, same_seed = 0;
  constexpr int kDraws = 100000;
  for (int i = 0; i < kDraws; ++i) {
    const float g = a.Gaussian();
    ASSERT_EQ(g, b.Gaussian());
    same_row += g == other_row.Gaussian();
    same_seed += g == other_seed.Gaussian();
    sum += g, sum2 += g * g;
    const double u = a.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    b.Uniform(), other_row.Uniform(), other_seed.Uniform();
    uniform += u;
  }
  EXPECT_LT(same_row, 50);  // equal only by chance: 1 in 2^16 a draw at most
  EXPECT_LT(same_seed, 50);
  EXPECT_NEAR(sum / kDraws, 0.0, 0.02);
  EXPECT_NEAR(sum2 / kDraws, 1.0, 0.02);
  EXPECT_NEAR(uniform / kDraws, 0.5, 0.005);
}

TEST(Noise, GaussiansInBulkAreTheOneByOneDeviates) {
  // Lengths around the 4-per-draw and 256-per-chunk boundaries, from a fresh stream and from one
  // left in the middle of a draw, then one by one again after.
  for (const int skip : {0, 1, 3, 4, 5}) {
    for (const int n : {0, 1, 3, 4, 5, 255, 256, 257, 1023, 1920}) {
      RowNoise bulk(11, 2), single(11, 2);
      for (int i = 0; i < skip; ++i) ASSERT_EQ(bulk.Gaussian(), single.Gaussian());
      std::vector<float> got(n);
      bulk.Gaussians(n, got.data());
      for (int i = 0; i < n; ++i)
        ASSERT_EQ(got[i], single.Gaussian()) << skip << " " << n << " " << i;
      for (int i = 0; i < 9; ++i) ASSERT_EQ(bulk.Gaussian(), single.Gaussian()) << skip << " " << n;
      ASSERT_EQ(bulk.Uniform(), single.Uniform());
    }
  }
}

}  // namespace
}  // namespace floorbench::sim
