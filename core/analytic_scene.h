// Closed-form depth frames of a pinhole camera over a floor with boxes, pits and a wall, with exact
// labels: the ground truth behind floorbench's tests and `floorbench demo`.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "core/camera.h"
#include "core/types.h"

namespace floorbench {

struct AnalyticBox {  // an obstacle, axis-aligned in the world
  Eigen::Vector3d min, max;
};
struct AnalyticPit {  // a rectangular hole in the floor, depth_m deep: drop-off
  double x0, x1, z0, z1, depth_m;
};

struct AnalyticScene {
  std::vector<AnalyticBox> boxes;
  std::vector<AnalyticPit> pits;
  bool has_wall = false;
  double wall_z_m = 0;  // a vertical wall facing the robot at world z = wall_z_m: obstacle
  std::vector<cv::Rect> invalid_patches;  // image rectangles with no reading (absorbing surfaces)
  double min_range_m = 0.5, max_range_m = 4.5;  // z-depth outside gives no reading
};

struct AnalyticFrame {
  DepthImage depth;   // z-depth in metres, 0 = no reading
  LabelImage labels;  // exact: 1 ground, 2 obstacle, 3 drop-off, 0 no surface
};

AnalyticFrame RenderAnalytic(const AnalyticScene& scene, const CameraPose& pose,
                             const CameraIntrinsics& intrinsics);

// Kinect-like noise in the disparity domain: d = f b / z, Gaussian disparity noise, rounding to
// 1/8 pixel. sigma 0.07 px matches Nguyen et al.'s sigma_z = 0.0012 + 0.0019 (z - 0.4)^2 over 1-4
// m.
struct KinectNoiseOptions {
  double sigma_disparity_px = 0.07;
  bool quantize = true;
  std::uint32_t seed = 7;
  KinectGeometry sensor;
};
void AddKinectNoise(const KinectNoiseOptions& options, const CameraIntrinsics& intrinsics,
                    DepthImage* depth);

// A demo room: boxes of several sizes, a pit and a far wall, and a few invalid patches.
AnalyticScene DemoScene();

}  // namespace floorbench
