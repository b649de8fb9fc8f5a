// The floorbench subcommands.
#pragma once

#include <optional>
#include <string>

namespace floorbench::cli {

struct SegmentArgs {
  std::string method, depth, labels, overlay, intrinsics, reference, threshold_mode;
  std::optional<double> threshold;
  std::optional<double> depth_scale;  // default 1000 (mm), 5000 for TUM folders
};
int RunSegment(const SegmentArgs& args);

struct CalibrateArgs {
  std::string depth, out, intrinsics;
  double depth_scale = 1000.0;
  double loss_scale_m = 0.05;
};
int RunCalibrate(const CalibrateArgs& args);

struct RenderArgs {
  std::string scene, rig, trajectory, sensor = "kinect", out, intrinsics;
  std::optional<double> height, pitch, roll;
  int frames = 0;
  unsigned seed = 1;
  bool no_rgb = false;
};
int RunRender(const RenderArgs& args);

struct NoiseArgs {
  std::string sensor = "kinect", out;
  unsigned seed = 1;
};
int RunNoiseProfile(const NoiseArgs& args);

struct ScenegenArgs {
  std::string preset, spec, out, write_spec;
  unsigned seed = 1;
  bool list = false;
};
int RunScenegen(const ScenegenArgs& args);

struct DatasetArgs {
  std::string name, out, scenes;
  int frames = 0;      // > 0: at most this many frames per shot
  double scale = 1.0;  // image size factor
  bool no_rgb = false;
};
int RunDatasetList(const DatasetArgs& args);
int RunDatasetMake(const DatasetArgs& args);
// The scenes folder: --scenes, else $FLOORBENCH_SCENES, else the source tree's scenes/.
std::string ScenesDir(const std::string& flag);

struct PreviewArgs {
  std::string scene, rig, sensor = "kinect", out;
  std::optional<double> height, pitch, roll;
  double x = 0, z = 0, yaw = 0;
};
int RunPreview(const PreviewArgs& args);

struct EvalArgs {
  std::string dataset, method, reference, thresholds, out, intrinsics;
  std::optional<double> depth_scale;
};
int RunEval(const EvalArgs& args);

struct ExperimentArgs {
  std::string name, out = "paper_report", data, scenes;
  int frames = 0;      // > 0: at most this many frames per shot
  double scale = 1.0;  // image size factor
};
int RunExperiment(const ExperimentArgs& args);

struct SweepArgs {
  std::string spec, db, scenes;
  int max_cells = 0;  // > 0: stop after this many rendering cells (the rest resume later)
};
int RunSweep(const SweepArgs& args);

struct DemoArgs {
  std::string out = "demo_out";
  int repeats = 20;
  unsigned seed = 7;
};
int RunDemo(const DemoArgs& args);

}  // namespace floorbench::cli
