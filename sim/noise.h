// Fast reproducible noise for the sensor models: a counter-based stream per image row (so rows
// render in parallel and the image depends on the seed alone), Gaussian deviates by table.
#pragma once

#include <cstdint>
#include <vector>

namespace floorbench::sim {

// The standard normal's quantiles at (i + 0.5) / 2^16: a 16-bit uniform draw picks a deviate (the
// tails cut at 4.3 sigma; variance 0.9997), far cheaper than a Box-Muller or polar draw.
const std::vector<float>& NormalQuantiles();

// SplitMix64's step and output mix (Steele, Lea and Flood): a 64-bit hash of z.
constexpr std::uint64_t kSplitMixGamma = 0x9E3779B97F4A7C15ull;
inline std::uint64_t SplitMix64(std::uint64_t z) {
  z += kSplitMixGamma;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// A SplitMix64 stream: every seed starts a good one, so one per row is cheap.
class RowNoise {
 public:
  RowNoise(std::uint32_t seed, int row)
      : state_((static_cast<std::uint64_t>(seed) << 32) | static_cast<std::uint32_t>(row)),
        gauss_(NormalQuantiles().data()) {}
  std::uint64_t Next() {
    const std::uint64_t z = SplitMix64(state_);
    state_ += kSplitMixGamma;
    return z;
  }
  // A standard normal deviate; four come from one 64-bit draw.
  float Gaussian() {
    if (left_ == 0) bits_ = Next(), left_ = 4;
    const float g = gauss_[bits_ & 0xFFFF];
    bits_ >>= 16, --left_;
    return g;
  }
  // n deviates, exactly as n calls of Gaussian() give them: whole draws hashed and looked up in
  // loops that vectorise (the stream is a counter, so draw j needs no draw before it).
  void Gaussians(int n, float* out);
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }  // in [0, 1)

 private:
  std::uint64_t state_;
  const float* gauss_;
  std::uint64_t bits_ = 0;
  int left_ = 0;
};

}  // namespace floorbench::sim
