// The RGB camera beside the depth camera: Lambert shading of the scene's textures under its
// lights with hard shadows, exposure, sRGB encoding and Gaussian sensor noise.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/camera.h"
#include "sim/raycaster.h"
#include "sim/scene.h"

namespace floorbench::sim {

// Kinect v1's colour camera: 640x480, f = 525 (Burrus's and the ROS defaults).
CameraIntrinsics KinectV1RgbIntrinsics();

struct RgbCamera {
  CameraIntrinsics intrinsics = KinectV1RgbIntrinsics();
  // The RGB optical centre in the depth camera's frame: on the Kinect it sits about 2.5 cm from
  // the IR camera, between it and the projector (+x).
  Eigen::Vector3d offset_in_depth_m{0.025, 0.0, 0.0};
  Eigen::Vector3d rotation_deg = Eigen::Vector3d::Zero();  // misalignment about x, y, z
  double ambient_lux = 50.0;  // uniform ambient irradiance added to the lights'
  bool shadows = true;        // hard shadows by occlusion rays
  int supersample = 2;        // n x n rays per pixel, box-filtered
  // Supersamples only pixels an edge, crease, shadow boundary or texture edge crosses, and filters
  // textures over each sample's footprint (mip-mapped); false: every pixel n x n, textures
  // point-sampled (docs/simulator.md compares them).
  bool adaptive = true;
  double exposure = 0.0;     // linear radiance to [0, 1]; 0: set from the first frame
  double noise_sigma = 2.0;  // Gaussian sensor noise in 8-bit levels
  void Check() const;        // throws OptionError naming the key, as in an "rgb_camera" object

  // Rigid transform from RGB camera coordinates to depth camera coordinates.
  Eigen::Isometry3d DepthFromRgb() const;
};

// Reads the keys of an "rgb_camera" object (fx, fy, cx, cy, width, height, offset_m [x, y, z],
// rotation_deg [x, y, z], ambient_lux, shadows, supersample, adaptive, exposure, noise_sigma);
// absent keys keep the defaults. Throws InputError naming `source` and the key.
RgbCamera ReadRgbCamera(const nlohmann::json& j, const std::string& source);
nlohmann::json RgbCameraJson(const RgbCamera& camera);

// Linear RGB radiance (CV_32FC3, R G B order) of one RGB camera pose; `lights` empty means
// DefaultLights().
cv::Mat3f RenderRadiance(const RayCaster& caster, const RgbCamera& camera,
                         const Eigen::Isometry3d& world_from_rgb, const std::vector<Light>& lights);

// The exposure that maps a frame's bright end (98th percentile of luminance over lit surfaces) to
// 0.9, so any scene's light units give a usable image. 0 when nothing is lit: no exposure can
// be read off such a frame.
double AutoExposure(const cv::Mat3f& radiance);

// The exposure a frame is written with: the camera's own when it has one (> 0), else the one the
// first frame that shows something lit gives (AutoExposure), kept for the frames after it.
// `*fixed` carries it from frame to frame: start it at 0; it stays 0 while no frame was lit (what a
// dataset records as exposure_used), and such a frame is written with exposure 1. Without `fixed`,
// the frame alone (preview).
double FrameExposure(const RgbCamera& camera, const cv::Mat3f& radiance, double* fixed = nullptr);

// What the camera writes: exposure, sRGB encoding, Gaussian noise, 8-bit; BGR for OpenCV. Same
// seed, same image.
cv::Mat3b ExposeRgb(const cv::Mat3f& radiance, double exposure, double noise_sigma,
                    std::uint32_t seed);

}  // namespace floorbench::sim
