// Flag groups that several floorbench subcommands share, declared once.
#pragma once

#include <optional>
#include <string>

namespace CLI {
class App;
}  // namespace CLI
namespace floorbench::sim {
struct Rig;
}  // namespace floorbench::sim

namespace floorbench::cli {

// --rig FILE and --height, --pitch, --roll overriding its values: the rig of render and preview.
struct RigFlags {
  std::string file;
  std::optional<double> height, pitch, roll;
  void Add(CLI::App* cmd);
  // The file's rig (without --rig, the default one) with the overrides, checked after them:
  // InputError naming the file (or --height/--pitch/--roll) and the key.
  sim::Rig Resolve() const;
};

// --frames, --scale, --scenes: how much of a recipe to render and where its scenes are (dataset
// make and experiment).
void AddRecipeOptions(CLI::App* cmd, int* frames, double* scale, std::string* scenes);

// --intrinsics FILE and --depth-scale COUNTS_PER_METRE, the depth-reading flags of calibrate,
// segment and eval. Each command's help texts say what it does without them.
inline constexpr char kIntrinsicsHelp[] = "Camera intrinsics (OpenCV YAML/JSON); default Kinect v1";
void AddDepthReadingOptions(CLI::App* cmd, std::string* intrinsics,
                            std::optional<double>* depth_scale, const std::string& intrinsics_help,
                            const std::string& depth_scale_help);
// A depth scale with a fixed default, which the help shows (calibrate).
void AddDepthReadingOptions(CLI::App* cmd, std::string* intrinsics, double* depth_scale,
                            const std::string& intrinsics_help,
                            const std::string& depth_scale_help);

// --sensor: a depth sensor model preset or file (render, preview, noise-profile).
void AddSensorOption(CLI::App* cmd, std::string* sensor);

}  // namespace floorbench::cli
