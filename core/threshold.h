// The band around a ground model inside which a pixel counts as ground.
#pragma once

#include <string>

#include "core/camera.h"
#include "core/fields.h"

namespace floorbench {

enum class ThresholdMode {
  kConstant,     // the paper's constant T, in the method's own unit
  kSensorAware,  // grows with the Kinect's depth quantization step z^2 / (8 f b)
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

  void Check() const;

  // Half-width of the band in metres of depth at ground depth z, for a camera of focal length f.
  double DepthBand(double z_m, double focal_px) const;
};

template <typename V>
void Fields(V& v, ThresholdOptions& t) {
  v.Enum("mode", t.mode,
         {{"constant", ThresholdMode::kConstant}, {"sensor", ThresholdMode::kSensorAware}},
         "constant: the paper's fixed band; sensor: grows with the depth quantization step");
  v.Num("constant", t.constant, Above(0), "band half-width in the method's unit (constant mode)");
  v.Num("floor_m", t.floor_m, AtLeast(0), "sensor mode: band at zero depth, m of depth");
  v.Num("steps", t.steps, AtLeast(0), "sensor mode: quantization steps z^2/(8 f b) added");
  v.Num("baseline_m", t.sensor.baseline_m, Above(0), "projector-camera baseline b");
  v.Num("disparity_subpixel", t.sensor.disparity_subpixel, Above(0),
        "disparity steps per pixel (8 on a Kinect v1)");
}

inline ThresholdOptions MakeThreshold(ThresholdMode mode, double constant) {
  ThresholdOptions options;
  options.mode = mode;
  options.constant = constant;
  return options;
}

}  // namespace floorbench
