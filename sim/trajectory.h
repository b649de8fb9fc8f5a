// Where the robot is and how its camera sits on it, frame by frame.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "core/camera.h"
#include "sim/rgb_camera.h"

namespace floorbench::sim {

// The camera on the robot: height above the floor, pitch (down positive), roll (right side down
// positive), yaw offset from the robot's heading; documented in docs/formats.md.
struct Rig {
  double height_m = 0.6;
  double pitch_deg = 20.0;
  double roll_deg = 0.0;
  double yaw_offset_deg = 0.0;
  RgbCamera rgb;       // the colour camera, relative to the depth camera
  void Check() const;  // throws OptionError naming the key (rgb_camera.fx for the RGB camera's)
};
// JSON: height_m, pitch_deg, roll_deg, yaw_offset_deg and an optional "rgb_camera" object.
// With check = false the values are only read, for callers that override some and Check() after.
Rig ReadRig(const std::string& path, bool check = true);
Rig RigFromJson(const nlohmann::json& j, const std::string& source, bool check = true);

// The robot on the floor: position (x, z) and heading (yaw; 0 faces world +z).
struct RobotPose {
  double x_m = 0, z_m = 0, yaw_deg = 0;
};

struct FramePose {
  RobotPose robot;
  double pitch_deg = 0, roll_deg = 0;  // the camera's, disturbances included
  CameraPose camera;                   // world_from_camera via camera.WorldFromCamera()
};

// Pitch and roll disturbances on top of the rig, to mimic a shaking platform.
struct Disturbance {
  double pitch_amplitude_deg = 0, roll_amplitude_deg = 0, frequency_hz = 0;  // sinusoid
  double pitch_walk_deg = 0, roll_walk_deg = 0;  // random-walk step sigma per frame
  double max_walk_deg = 30;                      // the walk is clamped to +-this
  std::uint32_t seed = 1;
};

// A trajectory file (JSON):
//   {"type": "static", "poses": [{"x": 0, "z": 0, "yaw": 0}, ...]}
//   {"type": "waypoints", "waypoints": [[x, z], ...], "speed_mps": 0.5, "fps": 30}
// either with an optional "disturbance": {"pitch_amplitude_deg", "roll_amplitude_deg",
// "frequency_hz", "pitch_walk_deg", "roll_walk_deg", "max_walk_deg", "seed"}.
struct Trajectory {
  std::vector<RobotPose> robot;  // one per frame
  double fps = 30;
  Disturbance disturbance;
};
Trajectory ReadTrajectory(const std::string& path);  // throws InputError
Trajectory TrajectoryFromJson(const nlohmann::json& j, const std::string& source);

// The robot drives the polyline at constant speed, facing along each segment.
std::vector<RobotPose> DriveWaypoints(const std::vector<Eigen::Vector2d>& waypoints,
                                      double speed_mps, double fps);

// Frame poses for `frames` frames (the trajectory's own count when 0; a single pose at the
// origin without a trajectory). Same seed, same poses.
std::vector<FramePose> PlanFrames(const Rig& rig, const Trajectory& trajectory, int frames);

}  // namespace floorbench::sim
