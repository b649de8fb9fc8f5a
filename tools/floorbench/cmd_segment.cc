// floorbench segment: one frame or a folder of frames through one detector; floorbench
// calibrate: a detector's calibration (A1's reference curve) from a ground-only frame.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include "core/depth_io.h"
#include "core/overlay.h"
#include "tools/floorbench/cli_options.h"
#include "tools/floorbench/commands.h"
#include "tools/floorbench/detector_flags.h"
#include "tools/floorbench/frames.h"
#include "tools/floorbench/progress.h"
#include "tools/floorbench/staged_folder.h"

namespace floorbench::cli {
namespace {

using detectors::Calibration;
using detectors::Detection;
using detectors::DetectorInfo;

struct SegmentArgs {
  std::string method, depth, labels, overlay, intrinsics, reference, options;
  ThresholdFlags threshold;
  std::vector<std::string> set;
  std::optional<double> depth_scale;  // default 1000 (mm), 5000 for TUM folders
};

struct CalibrateArgs {
  std::string method = "a1", depth, out, intrinsics;
  double depth_scale = 1000.0;
  std::optional<double> loss_scale_m;
  std::vector<std::string> set;
};

using Configured = ConfiguredDetector;

Configured Configure(const SegmentArgs& args, const DepthImage& first_frame) {
  return ConfigureDetector(args.method, FlagOverrides(args.options, args.threshold, args.set),
                           args.reference, first_frame.rows);
}

// Refuses outputs that would overwrite the input or each other.
void CheckDistinctPaths(const SegmentArgs& args) {
  if (SamePath(args.labels, args.depth))
    throw InputError(args.labels + ": --labels names the input");
  if (SamePath(args.overlay, args.depth)) {
    throw InputError(args.overlay + ": --overlay names the input");
  }
  if (SamePath(args.overlay, args.labels)) {
    throw InputError(args.overlay + ": --overlay and --labels name the same path");
  }
}

int SegmentFile(const SegmentArgs& args, CameraIntrinsics k) {
  const DepthImage depth =
      LoadFrame(args.depth, &k, args.depth_scale.value_or(1000.0), !args.intrinsics.empty());
  const Configured c = Configure(args, depth);
  const Detection run = c.detector->Run(depth, k);
  const LabelImage& labels = run.result().labels;
  std::vector<std::pair<cv::Mat, std::string>> outputs = {{labels, args.labels}};
  if (!args.overlay.empty()) outputs.emplace_back(RenderOverlay(depth, labels), args.overlay);
  WriteImagesAtomic(outputs);
  nlohmann::json report = c.Report(run);
  report["file"] = args.depth;
  std::cout << report.dump() << std::endl;
  return run.result().ok() ? 0 : 1;
}

int SegmentFolder(const SegmentArgs& args, CameraIntrinsics k) {
  const std::vector<std::string> frames = ListDepthFrames(args.depth);
  // TUM RGB-D folders store 5000 counts per metre unless the user says otherwise.
  const double scale = args.depth_scale.value_or(IsTumFolder(args.depth) ? 5000.0 : 1000.0);
  if (frames.empty())
    throw InputError(args.depth + ": no .png or .exr depth frames in this folder");
  StagedFolder labels(args.labels);
  std::optional<StagedFolder> overlays;
  if (!args.overlay.empty()) overlays.emplace(args.overlay);
  std::optional<Configured> c;
  ProgressBar progress("segment " + args.method, static_cast<int>(frames.size()));
  std::vector<std::string> lines;
  int failed = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const DepthImage depth = LoadFrame(frames[i], &k, scale, !args.intrinsics.empty());
    if (!c) c = Configure(args, depth);
    const Detection run = c->detector->Run(depth, k);
    const std::string name = std::filesystem::path(frames[i]).stem().string() + ".png";
    WriteImageAtomic(run.result().labels, labels.Path(name));
    if (overlays) WriteImageAtomic(RenderOverlay(depth, run.result().labels), overlays->Path(name));
    nlohmann::json report = c->Report(run);
    report["file"] = frames[i];
    lines.push_back(report.dump());
    failed += !run.result().ok();
    progress.Update(static_cast<int>(i + 1));
  }
  progress.Finish();
  labels.Commit();
  if (overlays) overlays->Commit();
  for (const std::string& line : lines) std::cout << line << '\n';
  std::cout.flush();
  // Frames the detector could not segment have all-invalid labels and their status in the JSON.
  if (failed > 0) {
    std::fprintf(stderr, "floorbench: %d of %zu frames without a ground model (see status)\n",
                 failed, frames.size());
  }
  return failed > 0 ? 1 : 0;
}

void CheckDepthScale(std::optional<double> depth_scale) {
  try {
    DepthReadOptions{depth_scale.value_or(1000.0)}.Check();
  } catch (const OptionError& e) {  // name the flag that set the field
    throw InputError("--depth-scale " + e.problem());
  }
}

int RunSegment(const SegmentArgs& args) {
  const CameraIntrinsics k = LoadIntrinsics(args.intrinsics);
  CheckDepthScale(args.depth_scale);
  CheckDistinctPaths(args);
  if (std::filesystem::is_directory(args.depth)) return SegmentFolder(args, k);
  return SegmentFile(args, k);
}

int RunCalibrate(const CalibrateArgs& args) {
  const DetectorInfo& info =
      detectors::FindDetector(args.method, detectors::InputKind::kDepthFrame);
  if (!info.calibration) throw InputError("method " + info.name + " needs no calibration");
  std::vector<detectors::Override> overrides;
  if (args.loss_scale_m) {
    overrides.push_back({"calibration.loss_scale_m", *args.loss_scale_m,
                         "--loss " + NumberText(*args.loss_scale_m)});
  }
  for (const detectors::Override& o : detectors::ParseSetFlags(args.set)) overrides.push_back(o);
  const auto options = detectors::ConfiguredOptions(info, overrides);
  CameraIntrinsics k = LoadIntrinsics(args.intrinsics);
  CheckDepthScale(args.depth_scale);
  const DepthImage depth = LoadFrame(args.depth, &k, args.depth_scale, !args.intrinsics.empty());
  const Calibration calibration = info.calibration->make(depth, k, *options, args.depth);
  info.calibration->write(calibration, args.out);
  nlohmann::json report = calibration.report;
  report["status"] = "ok";
  report["method"] = info.name;
  report["reference"] = args.out;
  report["options"] = options->ToJson();
  std::cout << report.dump() << std::endl;
  return 0;
}

}  // namespace

void AddSegmentCommand(CLI::App* app, CommandRunner* runner) {
  CLI::App* cmd = app->add_subcommand("segment",
                                      "Label a depth frame (or a folder of them) as ground, "
                                      "obstacle and drop-off");
  SegmentArgs& args = runner->Add(cmd, RunSegment);
  AddMethodOption(cmd, &args.method);
  cmd->add_option("--depth", args.depth, "Depth frame (PNG/EXR) or folder of frames")->required();
  cmd->add_option("--labels", args.labels, "Label PNG to write (a folder when --depth is a folder)")
      ->required();
  cmd->add_option("--overlay", args.overlay,
                  "Colour overlay PNG to write (a folder when --depth is a folder)");
  cmd->add_option("--reference", args.reference, "A1 reference curve (calibrate)");
  AddThresholdOptions(cmd, &args.threshold);
  AddSetOption(cmd, &args.set);
  AddOptionsFileOption(cmd, &args.options);
  AddDepthReadingOptions(
      cmd, &args.intrinsics, &args.depth_scale, kIntrinsicsHelp,
      "PNG counts per metre (default 1000 = mm; 5000 for a TUM folder with depth.txt)");
}

void AddCalibrateCommand(CLI::App* app, CommandRunner* runner) {
  CLI::App* cmd = app->add_subcommand(
      "calibrate", "Fit A1's reference ground curve to a ground-only depth frame");
  CalibrateArgs& args = runner->Add(cmd, RunCalibrate);
  cmd->add_option("--method", args.method, "A method that needs a calibration")
      ->capture_default_str();
  cmd->add_option("--depth", args.depth, "Ground-only depth frame (PNG or EXR)")->required();
  cmd->add_option("--out", args.out, "Reference curve to write (.json)")->required();
  AddDepthReadingOptions(cmd, &args.intrinsics, &args.depth_scale, kIntrinsicsHelp,
                         "PNG counts per metre (1000 = mm, 5000 = TUM)");
  args.loss_scale_m = 0.05;  // robust: the far rows, where eq. 1 fits a floor worst, pull less
  cmd->add_option("--loss", args.loss_scale_m,
                  "Cauchy loss scale in metres (calibration.loss_scale_m); 0 = plain least squares")
      ->capture_default_str();
  AddSetOption(cmd, &args.set);
}

}  // namespace floorbench::cli
