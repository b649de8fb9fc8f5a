// The spread of a ground model's inliers as a function of depth, measured on the frame itself:
// what a self-calibrating band (threshold.mode "auto") is set from.
#pragma once

#include <cstdint>
#include <vector>

#include "core/threshold.h"
#include "core/types.h"

namespace floorbench {

// One ground pixel: the model's depth there and the measured depth minus it.
struct GroundResidual {
  float z_ground_m = 0;
  float residual_m = 0;
};

struct SpreadBin {
  double z_m = 0;      // mean ground depth of the bin's samples
  double sigma_m = 0;  // robust scale of their residuals, 1.4826 median |r|
  int count = 0;
};

// The form sigma(z)^2 = s0^2 + (s1 z)^2 + (s2 z^2)^2, in metres of depth at ground depth z: s2 is
// the sensor's disparity noise (and distortion), s1 a floor that is not flat (a height error is a
// depth error times z over the camera height), s0 the rest.
struct GroundSpread {
  bool fitted = false;  // false: too few ground samples; the band falls back to mode "sensor"
  double s0_m = 0, s1 = 0, s2_per_m = 0;
  double quantization_per_m = 0;  // 1 / (8 f b): the step at depth z is this times z^2
  std::vector<SpreadBin> bins;    // by depth
  int samples = 0;                // residuals inside the wide gate

  double FormSigma(double z_m) const;  // the fitted form alone
  // What the band is set from: the form, never below the quantization noise z^2 / (8 f b sqrt 12).
  // Not the bins' own scales: far bins hold wall bases and obstacles' feet, which the form,
  // fitted on all bins at once, outvotes.
  double Sigma(double z_m) const;
};

// Fits GroundSpread to residuals (already inside the wide gate below): per depth bin a robust
// scale; the three coefficients by non-negative weighted least squares. `samples` counts them.
GroundSpread FitGroundSpread(std::vector<GroundResidual> samples, const ThresholdOptions& options,
                             double focal_px);

// The wide first gate on |residual| at ground depth z, 0.03 m + 0.05 z + 6 quantization steps:
// 4 sigma of a 1 cm RMS uneven floor seen from 0.6 m up, with a Kinect's noise, at 1-4 m.
inline double InitialSpreadGate(double z_m, const ThresholdOptions& options, double focal_px) {
  return 0.03 + 0.05 * z_m + 6 * options.sensor.QuantizationStep(z_m, focal_px);
}

// Appends the samples[i] with keep[i] != 0 to out; returns how many.
int CompactSamples(const GroundResidual* samples, const std::uint8_t* keep, int count,
                   GroundResidual* out);

// Samples every options.sample_stride_px-th pixel of `depth` against the model: ground_depth(u, v)
// returns the model's ground depth at pixel (u, v) (<= 0 where the model has none, e.g. above the
// horizon), and is called at every sampled pixel, valid depth or not.
template <typename GroundDepth>
GroundSpread EstimateGroundSpread(const DepthImage& depth, const GroundDepth& ground_depth,
                                  const ThresholdOptions& options, double focal_px) {
  const int stride = options.sample_stride_px;
  const int per_row = (depth.cols + stride - 1) / stride;
  std::vector<GroundResidual> samples(static_cast<std::size_t>((depth.rows + stride - 1) / stride) *
                                      per_row);
  // A row is gated first and compacted after: compacting as it goes would make each sample's
  // store wait for the previous one's gate, two divisions deep.
  std::vector<GroundResidual> row(per_row);
  std::vector<std::uint8_t> keep(per_row);
  std::size_t n = 0;
  for (int v = stride / 2; v < depth.rows; v += stride) {
    const float* z = depth.ptr<float>(v);
    int m = 0;
    for (int u = stride / 2; u < depth.cols; u += stride, ++m) {
      const double zg = ground_depth(u, v);
      keep[m] = 0;
      if (!(zg > 0)) continue;  // where the model has ground is one run a row
      const double r = z[u] - zg;
      keep[m] = (z[u] > 0.f) & (std::abs(r) <= InitialSpreadGate(zg, options, focal_px));
      row[m] = {static_cast<float>(zg), static_cast<float>(r)};
    }
    n += CompactSamples(row.data(), keep.data(), m, samples.data() + n);
  }
  samples.resize(n);
  return FitGroundSpread(std::move(samples), options, focal_px);
}

// EstimateGroundSpread for a model whose ground depth depends on the row alone (the curve
// detectors'): ground_by_row[v] on rows first_row..last_row, none elsewhere. The same samples in
// the same order, with each row's gate computed once rather than at every pixel.
GroundSpread EstimateGroundSpreadByRow(const DepthImage& depth,
                                       const std::vector<float>& ground_by_row, int first_row,
                                       int last_row, const ThresholdOptions& options,
                                       double focal_px);

}  // namespace floorbench
