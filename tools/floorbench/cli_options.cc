#include "tools/floorbench/cli_options.h"

#include <CLI/CLI.hpp>

#include "core/types.h"
#include "sim/trajectory.h"

namespace floorbench::cli {

void RigFlags::Add(CLI::App* cmd) {
  cmd->add_option("--rig", file, "Rig JSON: height_m, pitch_deg, roll_deg, rgb_camera, ...");
  cmd->add_option("--height", height, "Camera height above the floor (m)");
  cmd->add_option("--pitch", pitch, "Camera pitch, down positive (deg)");
  cmd->add_option("--roll", roll, "Camera roll, right side down positive (deg)");
}

sim::Rig RigFlags::Resolve() const {
  sim::Rig rig;
  if (!file.empty()) rig = sim::ReadRig(file, /*check=*/false);  // checked after the overrides
  if (height) rig.height_m = *height;
  if (pitch) rig.pitch_deg = *pitch;
  if (roll) rig.roll_deg = *roll;
  CheckAt(rig, file.empty() ? "--height/--pitch/--roll" : file);
  return rig;
}

void AddRecipeOptions(CLI::App* cmd, int* frames, double* scale, std::string* scenes) {
  cmd->add_option("--frames", *frames, "At most this many frames per shot (0 = all)")
      ->capture_default_str();
  cmd->add_option("--scale", *scale, "Image size factor (0.25 = 160x120)")->capture_default_str();
  cmd->add_option("--scenes", *scenes,
                  "Scenes folder (default: $FLOORBENCH_SCENES, else the source tree's scenes/)");
}

void AddDepthReadingOptions(CLI::App* cmd, std::string* intrinsics,
                            std::optional<double>* depth_scale, const std::string& intrinsics_help,
                            const std::string& depth_scale_help) {
  cmd->add_option("--intrinsics", *intrinsics, intrinsics_help);
  cmd->add_option("--depth-scale", *depth_scale, depth_scale_help);
}

void AddDepthReadingOptions(CLI::App* cmd, std::string* intrinsics, double* depth_scale,
                            const std::string& intrinsics_help,
                            const std::string& depth_scale_help) {
  cmd->add_option("--intrinsics", *intrinsics, intrinsics_help);
  cmd->add_option("--depth-scale", *depth_scale, depth_scale_help)->capture_default_str();
}

void AddSensorOption(CLI::App* cmd, std::string* sensor) {
  cmd->add_option("--sensor", *sensor, "kinect | kinect_near | none | FILE.json")
      ->capture_default_str();
}

}  // namespace floorbench::cli
