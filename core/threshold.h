// The band around a ground model inside which a pixel counts as ground.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include "core/camera.h"
#include "core/fields.h"

namespace floorbench {

enum class ThresholdMode {
  kConstant,     // the paper's constant T, in the method's own unit
  kSensorAware,  // grows with the Kinect's depth quantization step z^2 / (8 f b)
  // Calibrates itself on each frame: sigmas times the spread of the ground model's inliers,
  // fitted as a function of depth (core/ground_spread.h), never below one quantization step.
  kSelfCalibrated,
};

struct GroundSpread;

// The band of ThresholdOptions::DepthBand as coefficients, so that loops over pixels evaluate it
// inline (and vectorised): at ground depth z it is max(sqrt(a + b z^2 + c z^4), q z^2, floor +
// step z^2), the fitted spread, the quantization noise and the sensor-aware band.
struct BandForm {
  double a = 0, b = 0, c = 0;  // (sigmas x sigma(z))^2 = a + b z^2 + c z^4 (mode auto, fitted)
  double q = 0;                // sigmas x the quantization noise z^2 / (8 f b sqrt 12) (same)
  double floor = 0, step = 0;  // floor_m + steps z^2 / (8 f b); mode constant: the constant

  template <typename T>
  T At(T z) const {
    const T z2 = z * z;
    return std::max(std::max(std::sqrt(T(a) + (T(b) + T(c) * z2) * z2), T(q) * z2),
                    T(floor) + T(step) * z2);
  }
  // The band relative to the ground depth, at inverse ground depth s = 1/z > 0: At(1/s) s.
  template <typename T>
  T RelativeAt(T s) const {
    const T inv = T(1) / s;
    return std::max(std::max(std::sqrt(T(a) * s * s + T(b) + T(c) * inv * inv), T(q) * inv),
                    T(floor) * s + T(step) * inv);
  }
};

struct ThresholdOptions {
  ThresholdMode mode = ThresholdMode::kConstant;
  // Constant band in the method's unit: metres of depth (A1, A2, A3), metres of height above the
  // plane (plane), pixels of disparity (V-disparity).
  double constant = 0.03;
  // Sensor-aware band, in metres of depth at ground depth z: floor_m + steps * z^2 / (8 f b).
  // Two steps cover the rounding (half a step) plus about 3 sigma of Nguyen et al.'s axial noise.
  double floor_m = 0.005;
  double steps = 2.0;
  KinectGeometry sensor;
  // Self-calibrated band: sigmas x sigma(z), never narrower than the sensor-aware band above (which
  // binds only on nearly exact depth, where the spread is a model's misfit rather than noise);
  // sigma fitted per frame on depth bins of bin_m from
  // every sample_stride_px-th pixel; bins with fewer than min_bin_samples ground samples are left
  // out, and a frame with no such bin falls back to the sensor-aware band.
  double sigmas = 4.0;
  double bin_m = 0.25;
  int sample_stride_px = 4;
  int min_bin_samples = 30;

  void Check() const;
  bool SelfCalibrated() const { return mode == ThresholdMode::kSelfCalibrated; }

  // Half-width of the band in metres of depth at ground depth z, for a camera of focal length f;
  // mode auto needs the frame's spread (without one, or unfitted, it is the sensor-aware band).
  double DepthBand(double z_m, double focal_px, const GroundSpread* spread = nullptr) const {
    return Form(focal_px, spread).At(z_m);
  }
  BandForm Form(double focal_px, const GroundSpread* spread = nullptr) const;
};

template <typename V>
void Fields(V& v, ThresholdOptions& t) {
  v.Enum("mode", t.mode,
         {{"constant", ThresholdMode::kConstant},
          {"sensor", ThresholdMode::kSensorAware},
          {"auto", ThresholdMode::kSelfCalibrated}},
         "constant: the paper's fixed band; sensor: grows with the depth quantization step; "
         "auto: sigmas x the ground's spread, fitted on each frame");
  v.Num("constant", t.constant, Above(0), "band half-width in the method's unit (constant mode)");
  v.Num("floor_m", t.floor_m, AtLeast(0), "sensor mode: band at zero depth, m of depth");
  v.Num("steps", t.steps, AtLeast(0), "sensor mode: quantization steps z^2/(8 f b) added");
  v.Num("baseline_m", t.sensor.baseline_m, Above(0), "projector-camera baseline b");
  v.Num("disparity_subpixel", t.sensor.disparity_subpixel, Above(0),
        "disparity steps per pixel (8 on a Kinect v1)");
  v.Num("sigmas", t.sigmas, Above(0), "auto mode: band = sigmas x the fitted spread sigma(z)");
  v.Num("bin_m", t.bin_m, Above(0), "auto mode: depth bins of this width, m");
  v.Int("sample_stride_px", t.sample_stride_px, AtLeast(1), "auto mode: every n-th pixel sampled");
  v.Int("min_bin_samples", t.min_bin_samples, AtLeast(5), "auto mode: fewer samples: bin unused");
}

inline ThresholdOptions MakeThreshold(ThresholdMode mode, double constant) {
  ThresholdOptions options;
  options.mode = mode;
  options.constant = constant;
  return options;
}

}  // namespace floorbench
