// Depth sensor models applied to the ray caster's exact depth: Kinect v1 by default, `none` for
// exact depth. Noise lives in the disparity domain d = f b / z, as the sensor measures it.
#pragma once

#include <cstdint>
#include <string>

#include "core/camera.h"
#include "core/types.h"
#include "sim/raycaster.h"

namespace floorbench::sim {

struct DepthSensorModel {
  std::string name = "kinect";
  double baseline_m = 0.075;  // projector to IR camera, along the camera's x axis
  double min_range_m = 0.5;   // z-depth outside the range gives no reading
  double max_range_m = 4.5;
  // Gaussian disparity noise (px). With the 1/8-px rounding (0.036 px rms) it totals 0.07 px,
  // which follows Nguyen, Izadi & Lovell's axial sigma_z = 0.0012 + 0.0019 (z - 0.4)^2 m within
  // 10 % over 1.5-4.5 m (14 % low at 1 m, where their model has a constant floor).
  double sigma_disparity_px = 0.06;
  double disparity_subpixel = 8.0;  // rounding of disparity to 1 / this many pixels; 0 = none
  double lateral_jitter_px = 0.0;   // Gaussian shift of where each pixel samples (simkinect: 0.5)
  double speckle_dropout = 0.0;     // probability that a valid pixel returns nothing
  double max_incidence_deg = 85.0;  // grazing surfaces beyond this angle return nothing
  bool projector_shadows = true;
  // The dot-pattern correlation window (Blensor, render_kinect): a pixel keeps its reading only
  // if more than validity_fraction of the window around it has one; 0 disables.
  int validity_window_px = 9;
  double validity_fraction = 2.0 / 3.0;

  static DepthSensorModel Kinect();      // default mode: 0.5-4.5 m
  static DepthSensorModel KinectNear();  // near mode: 0.4-3.0 m
  static DepthSensorModel None();        // exact depth, no shadows, no limits
  void Check() const;                    // throws OptionError naming the bad field

  CastOptions Cast() const;  // what the ray caster needs of this model
};

// Reads a sensor model from JSON via OpenCV FileStorage ("kinect", "kinect_near" and "none" are
// built in). Keys: the field names above; absent keys keep the Kinect default.
DepthSensorModel ReadSensorModel(const std::string& name_or_path);

// The sensor's reading of an exact frame: range limits and grazing dropout, lateral jitter,
// disparity noise and quantization, speckle dropout. Same seed, same output.
DepthImage ApplySensorModel(const CastResult& exact, const DepthSensorModel& model,
                            const CameraIntrinsics& intrinsics, std::uint32_t seed);

}  // namespace floorbench::sim
