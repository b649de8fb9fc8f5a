// The band around a ground model inside which a pixel counts as ground.
#pragma once

#include <string>

#include "core/camera.h"

namespace floorbench {

enum class ThresholdMode {
  kConstant,     // the paper's constant T, in the method's own unit
  kSensorAware,  // grows with the Kinect's depth quantization step z^2 / (8 f b)
};

ThresholdMode ParseThresholdMode(const std::string& name);  // "constant" | "sensor"
std::string ThresholdModeName(ThresholdMode mode);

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

  void Check() const;

  // Half-width of the band in metres of depth at ground depth z, for a camera of focal length f.
  double DepthBand(double z_m, double focal_px) const;
};

inline ThresholdOptions MakeThreshold(ThresholdMode mode, double constant) {
  ThresholdOptions options;
  options.mode = mode;
  options.constant = constant;
  return options;
}

}  // namespace floorbench
