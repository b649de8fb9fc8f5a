#include "sim/noise.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <numbers>

#include "core/vectorise.h"

namespace floorbench::sim {

const std::vector<float>& NormalQuantiles() {
  static const std::vector<float> table = [] {
    constexpr int kSize = 1 << 16;
    // Acklam's rational approximation of the inverse normal CDF, then one Halley step on erfc.
    static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                               -2.759285104469687e+02, 1.383577518672690e+02,
                               -3.066479806614716e+01, 2.506628277459239e+00};
    static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                               -1.556989798598866e+02, 6.680131188771972e+01,
                               -1.328068155288572e+01};
    static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                               -2.400758277161838e+00, -2.549732539343734e+00,
                               4.374664141464968e+00,  2.938163982698783e+00};
    static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                               3.754408661907416e+00};
    std::vector<float> t(kSize);
    for (int i = 0; i < kSize; ++i) {
      const double p = (i + 0.5) / kSize, tail = std::min(p, 1 - p);
      double x;
      if (tail < 0.02425) {
        const double q = std::sqrt(-2 * std::log(tail));
        x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
            ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
        if (p > 0.5) x = -x;
      } else {
        const double q = p - 0.5, r = q * q;
        x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
            (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
      }
      const double e = 0.5 * std::erfc(-x / std::numbers::sqrt2) - p;
      const double u = e * std::sqrt(2 * std::numbers::pi) * std::exp(x * x / 2);
      t[i] = static_cast<float>(x - u / (1 + x * u / 2));
    }
    return t;
  }();
  return table;
}

namespace {

// out[k] = table[index[k]], a gather: restrict parameters, so that it vectorises.
FLOORBENCH_KERNEL void Lookup(const float* __restrict table, const std::uint16_t* __restrict index,
                              int n, float* __restrict out) {
  for (int k = 0; k < n; ++k) out[k] = table[index[k]];
}

}  // namespace

void RowNoise::Gaussians(int n, float* out) {
  int i = 0;
  for (; i < n && left_ > 0; ++i) out[i] = Gaussian();
  constexpr int kChunk = 64;
  std::uint64_t z[kChunk];
  std::uint16_t index[4 * kChunk];
  // A draw's four 16-bit fields, low first, are its four 16-bit words in memory.
  static_assert(std::endian::native == std::endian::little);
  while (n - i >= 4) {
    const int draws = std::min(kChunk, (n - i) / 4);
    for (int j = 0; j < draws; ++j) z[j] = SplitMix64(state_ + j * kSplitMixGamma);
    state_ += draws * kSplitMixGamma;
    std::memcpy(index, z, sizeof(std::uint64_t) * draws);
    Lookup(gauss_, index, 4 * draws, out + i);
    i += 4 * draws;
  }
  for (; i < n; ++i) out[i] = Gaussian();
}

}  // namespace floorbench::sim
