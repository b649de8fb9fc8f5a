#include "sim/trajectory.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>

#include "core/types.h"
#include "sim/json_fields.h"

namespace floorbench::sim {
namespace {

using Json = nlohmann::json;

}  // namespace

void Rig::Check() const {
  if (!(height_m > 0 && height_m < 10)) throw OptionError("height_m", "must be in (0, 10)");
  if (!(std::abs(pitch_deg) < 90)) throw OptionError("pitch_deg", "must be in (-90, 90)");
  if (!(std::abs(roll_deg) <= 90)) throw OptionError("roll_deg", "must be in [-90, 90]");
  if (!std::isfinite(yaw_offset_deg)) throw OptionError("yaw_offset_deg", "must be finite");
  try {
    rgb.Check();
  } catch (const OptionError& e) {  // the key as a rig file nests it
    throw OptionError("rgb_camera." + e.key(), e.problem());
  }
}

Rig ReadRig(const std::string& path, bool check) {
  return RigFromJson(ReadJsonFile(path), path, check);
}

Rig RigFromJson(const Json& j, const std::string& path, bool check) {
  if (!j.is_object()) throw InputError(path + ": a rig is a JSON object");
  JsonOnlyKeys(j, {"height_m", "pitch_deg", "roll_deg", "yaw_offset_deg", "rgb_camera"}, path);
  Rig rig;
  rig.height_m = JsonNumber(j, "height_m", rig.height_m, path);
  rig.pitch_deg = JsonNumber(j, "pitch_deg", rig.pitch_deg, path);
  rig.roll_deg = JsonNumber(j, "roll_deg", rig.roll_deg, path);
  rig.yaw_offset_deg = JsonNumber(j, "yaw_offset_deg", rig.yaw_offset_deg, path);
  if (j.contains("rgb_camera")) rig.rgb = ReadRgbCamera(j["rgb_camera"], path + ": rgb_camera");
  if (check) CheckAt(rig, path);
  return rig;
}

std::vector<RobotPose> DriveWaypoints(const std::vector<Eigen::Vector2d>& waypoints,
                                      double speed_mps, double fps) {
  std::vector<RobotPose> poses;
  if (waypoints.size() < 2 || !(speed_mps > 0) || !(fps > 0)) return poses;
  const double step = speed_mps / fps;
  double carried = 0;  // distance already travelled into the current segment
  for (size_t i = 0; i + 1 < waypoints.size(); ++i) {
    const Eigen::Vector2d a = waypoints[i], b = waypoints[i + 1];
    const double length = (b - a).norm();
    if (length <= 0) continue;
    // Heading: yaw 0 faces +z, positive yaw turns towards +x (rotation about world +y).
    const double yaw = std::atan2(b.x() - a.x(), b.y() - a.y()) * kDegPerRad;
    // Integer steps, so rounding never adds a pose a hair before the segment's end.
    int k = 0;
    for (; carried + k * step < length - 1e-9; ++k) {
      const Eigen::Vector2d p = a + (b - a) * ((carried + k * step) / length);
      poses.push_back({p.x(), p.y(), yaw});
    }
    carried = carried + k * step - length;
  }
  const Eigen::Vector2d last = waypoints.back(), before = waypoints[waypoints.size() - 2];
  poses.push_back(
      {last.x(), last.y(), std::atan2(last.x() - before.x(), last.y() - before.y()) * kDegPerRad});
  return poses;
}

Trajectory ReadTrajectory(const std::string& path) {
  return TrajectoryFromJson(ReadJsonFile(path), path);
}

Trajectory TrajectoryFromJson(const Json& j, const std::string& path) {
  if (!j.is_object() || !j.contains("type") || !j["type"].is_string()) {
    throw InputError(path + ": a trajectory needs \"type\": \"static\" or \"waypoints\"");
  }
  Trajectory t;
  const std::string type = j["type"];
  JsonOnlyKeys(j,
               type == "static"
                   ? std::initializer_list<const char*>{"type", "poses", "disturbance"}
                   : std::initializer_list<const char*>{"type", "waypoints", "speed_mps", "fps",
                                                        "disturbance"},
               path);
  if (type == "static") {
    if (!j.contains("poses") || !j["poses"].is_array() || j["poses"].empty()) {
      throw InputError(path + ": a static trajectory needs a non-empty \"poses\" array");
    }
    for (const Json& p : j["poses"]) {
      if (!p.is_object()) throw InputError(path + ": each pose is an object {x, z, yaw}");
      JsonOnlyKeys(p, {"x", "z", "yaw"}, path + ": pose");
      t.robot.push_back({JsonNumber(p, "x", 0, path), JsonNumber(p, "z", 0, path),
                         JsonNumber(p, "yaw", 0, path)});
    }
  } else if (type == "waypoints") {
    std::vector<Eigen::Vector2d> points;
    if (j.contains("waypoints") && j["waypoints"].is_array()) {
      for (const Json& w : j["waypoints"]) {
        if (!w.is_array() || w.size() != 2 || !w[0].is_number() || !w[1].is_number()) {
          throw InputError(path + ": each waypoint is [x, z]");
        }
        points.emplace_back(w[0].get<double>(), w[1].get<double>());
        if (!points.back().allFinite()) throw InputError(path + ": waypoints must be finite");
      }
    }
    if (points.size() < 2) throw InputError(path + ": a drive needs at least two waypoints");
    const double speed = JsonNumber(j, "speed_mps", 0.5, path);
    t.fps = JsonNumber(j, "fps", 30, path);
    if (!(speed > 0) || !(t.fps > 0)) throw InputError(path + ": speed_mps and fps must be > 0");
    // Poses are made up front: bound them before allocating (the frame limit is 100000).
    double length = 0;
    for (std::size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
    if (!(length / speed * t.fps < 100000)) {
      throw InputError(path + ": the drive would take more than 100000 frames");
    }
    t.robot = DriveWaypoints(points, speed, t.fps);
  } else {
    throw InputError(path + ": unknown trajectory type '" + type + "'");
  }
  if (j.contains("disturbance")) {
    const Json& d = j["disturbance"];
    if (!d.is_object()) throw InputError(path + ": \"disturbance\" must be an object");
    JsonOnlyKeys(d,
                 {"pitch_amplitude_deg", "roll_amplitude_deg", "frequency_hz", "pitch_walk_deg",
                  "roll_walk_deg", "max_walk_deg", "seed"},
                 path + ": disturbance");
    Disturbance& s = t.disturbance;
    s.pitch_amplitude_deg = JsonNumber(d, "pitch_amplitude_deg", 0, path);
    s.roll_amplitude_deg = JsonNumber(d, "roll_amplitude_deg", 0, path);
    s.frequency_hz = JsonNumber(d, "frequency_hz", 0, path);
    s.pitch_walk_deg = JsonNumber(d, "pitch_walk_deg", 0, path);
    s.roll_walk_deg = JsonNumber(d, "roll_walk_deg", 0, path);
    s.max_walk_deg = JsonNumber(d, "max_walk_deg", 30, path);
    s.seed = static_cast<std::uint32_t>(
        JsonWholeNumber(d, "seed", 1, 0, 1 << 30, path + ": disturbance"));
    if (s.pitch_walk_deg < 0 || s.roll_walk_deg < 0 || s.max_walk_deg < 0) {
      throw InputError(path + ": random-walk sizes must be >= 0");
    }
  }
  return t;
}

std::vector<FramePose> PlanFrames(const Rig& rig, const Trajectory& trajectory, int frames) {
  rig.Check();
  std::vector<RobotPose> robot = trajectory.robot;
  if (robot.empty()) robot.push_back({});
  const int count = frames > 0 ? frames : static_cast<int>(robot.size());
  const Disturbance& d = trajectory.disturbance;
  std::mt19937 rng(d.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  double walk_pitch = 0, walk_roll = 0;
  std::vector<FramePose> out;
  for (int i = 0; i < count; ++i) {
    // Past the trajectory's end the robot stays at its last pose.
    const RobotPose& r = robot[std::min<size_t>(i, robot.size() - 1)];
    const double t = i / trajectory.fps;
    const double wave = std::sin(2 * std::numbers::pi * d.frequency_hz * t);
    walk_pitch =
        std::clamp(walk_pitch + d.pitch_walk_deg * gauss(rng), -d.max_walk_deg, d.max_walk_deg);
    walk_roll =
        std::clamp(walk_roll + d.roll_walk_deg * gauss(rng), -d.max_walk_deg, d.max_walk_deg);
    FramePose f;
    f.robot = r;
    f.pitch_deg = rig.pitch_deg + d.pitch_amplitude_deg * wave + walk_pitch;
    f.roll_deg = rig.roll_deg + d.roll_amplitude_deg * wave + walk_roll;
    f.camera.height_m = rig.height_m;
    f.camera.pitch_deg = f.pitch_deg;
    f.camera.roll_deg = f.roll_deg;
    f.camera.x_m = r.x_m;
    f.camera.z_m = r.z_m;
    f.camera.yaw_deg = r.yaw_deg + rig.yaw_offset_deg;
    out.push_back(f);
  }
  return out;
}

}  // namespace floorbench::sim
