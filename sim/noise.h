// Fast reproducible noise for the sensor models: a counter-based stream per image row (so rows
// render in parallel and the image depends on the seed alone), Gaussian deviates by table.
#pragma once

#include <cstdint>
#include <vector>

namespace floorbench::sim {

// The standard normal's quantiles at (i + 0.5) / 2^16: a 16-bit uniform draw picks a deviate (the
// tails cut at 4.3 sigma; variance 0.9997), far cheaper than a Box-Muller or polar draw.
const std::vector<float>& NormalQuantiles();

// SplitMix64 (Steele, Lea and Flood): every seed starts a good stream, so one per row is cheap.
class RowNoise {
 public:
  RowNoise(std::uint32_t seed, int row)
      : state_((static_cast<std::uint64_t>(seed) << 32) | static_cast<std::uint32_t>(row)),
        gauss_(NormalQuantiles().data()) {}
  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  // A standard normal deviate; four come from one 64-bit draw.
  float Gaussian() {
    if (left_ == 0) bits_ = Next(), left_ = 4;
    const float g = gauss_[bits_ & 0xFFFF];
    bits_ >>= 16, --left_;
    return g;
  }
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }  // in [0, 1)

 private:
  std::uint64_t state_;
  const float* gauss_;
  std::uint64_t bits_ = 0;
  int left_ = 0;
};

}  // namespace floorbench::sim
