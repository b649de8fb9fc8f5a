// floorbench segment: one frame or a folder of frames through one detector.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "core/curve_detectors.h"
#include "core/depth_io.h"
#include "core/overlay.h"
#include "tools/floorbench/commands.h"
#include "tools/floorbench/frames.h"
#include "tools/floorbench/methods.h"
#include "tools/floorbench/progress.h"
#include "tools/floorbench/staged_folder.h"

namespace floorbench::cli {
namespace {

MethodParameters Parameters(const SegmentArgs& args, const DepthImage* first_frame) {
  MethodParameters p;
  p.threshold = args.threshold;
  if (!args.threshold_mode.empty()) p.threshold_mode = args.threshold_mode;
  if (!args.reference.empty()) {
    p.reference = ReadReferenceCurve(args.reference);
    if (first_frame != nullptr && p.reference->height > 0 &&
        p.reference->height != first_frame->rows) {
      throw InputError(args.reference + ": reference was fitted on " +
                       std::to_string(p.reference->height) + " rows, frames have " +
                       std::to_string(first_frame->rows));
    }
  }
  if (ParseMethod(args.method) == Method::kA1 && !p.reference) {
    throw InputError("method a1 needs --reference REF.json (make one with floorbench calibrate)");
  }
  return p;
}

// Refuses outputs that would overwrite the input or each other.
void CheckDistinctPaths(const SegmentArgs& args) {
  auto same = [](const std::string& a, const std::string& b) {
    std::error_code ec;
    return !a.empty() && !b.empty() &&
           std::filesystem::weakly_canonical(a, ec) == std::filesystem::weakly_canonical(b, ec);
  };
  if (same(args.labels, args.depth)) throw InputError(args.labels + ": --labels names the input");
  if (same(args.overlay, args.depth)) {
    throw InputError(args.overlay + ": --overlay names the input");
  }
  if (same(args.overlay, args.labels)) {
    throw InputError(args.overlay + ": --overlay and --labels name the same path");
  }
}

int SegmentFile(const SegmentArgs& args, CameraIntrinsics k) {
  const DepthImage depth =
      LoadFrame(args.depth, &k, args.depth_scale.value_or(1000.0), !args.intrinsics.empty());
  const MethodRun run = RunMethod(ParseMethod(args.method), depth, k, Parameters(args, &depth));
  std::vector<std::pair<cv::Mat, std::string>> outputs = {{run.result.labels, args.labels}};
  if (!args.overlay.empty()) {
    outputs.emplace_back(RenderOverlay(depth, run.result.labels), args.overlay);
  }
  WriteImagesAtomic(outputs);
  nlohmann::json report = run.report;
  report["file"] = args.depth;
  std::cout << report.dump() << std::endl;
  return run.result.ok() ? 0 : 1;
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
  std::optional<MethodParameters> parameters;
  const Method method = ParseMethod(args.method);
  ProgressBar progress("segment " + args.method, static_cast<int>(frames.size()));
  std::vector<std::string> lines;
  int failed = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const DepthImage depth = LoadFrame(frames[i], &k, scale, !args.intrinsics.empty());
    if (!parameters) parameters = Parameters(args, &depth);
    const MethodRun run = RunMethod(method, depth, k, *parameters);
    const std::string name = std::filesystem::path(frames[i]).stem().string() + ".png";
    WriteImageAtomic(run.result.labels, labels.Path(name));
    if (overlays) WriteImageAtomic(RenderOverlay(depth, run.result.labels), overlays->Path(name));
    nlohmann::json report = run.report;
    report["file"] = frames[i];
    lines.push_back(report.dump());
    failed += !run.result.ok();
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

}  // namespace

int RunSegment(const SegmentArgs& args) {
  const CameraIntrinsics k = LoadIntrinsics(args.intrinsics);
  DepthReadOptions{args.depth_scale.value_or(1000.0)}.Check();
  CheckDistinctPaths(args);
  if (std::filesystem::is_directory(args.depth)) return SegmentFolder(args, k);
  return SegmentFile(args, k);
}

int RunCalibrate(const CalibrateArgs& args) {
  CameraIntrinsics k = LoadIntrinsics(args.intrinsics);
  const DepthImage depth = LoadFrame(args.depth, &k, args.depth_scale, !args.intrinsics.empty());
  if (!(args.loss_scale_m >= 0) || !std::isfinite(args.loss_scale_m)) {
    throw InputError("--loss must be a finite number >= 0 (metres; 0 = least squares)");
  }
  CurveFitOptions options;
  options.loss_scale_m = args.loss_scale_m;
  const CurveFitSummary fit = CalibrateReferenceCurve(depth, options);
  if (!fit.ok()) {
    throw InputError(args.depth + ": reference curve fit failed (" +
                     std::string(StatusName(fit.status)) + "): " + fit.message);
  }
  ReferenceCurve ref{fit.curve, fit.rms_m, depth.cols, depth.rows, args.depth};
  WriteReferenceCurve(ref, args.out);
  const nlohmann::json report = {{"status", "ok"},
                                 {"reference", args.out},
                                 {"model",
                                  {{"formula", "a*exp(b*row) + c*exp(d*row)"},
                                   {"a", fit.curve.a},
                                   {"b", fit.curve.b},
                                   {"c", fit.curve.c},
                                   {"d", fit.curve.d}}},
                                 {"fit_rms_m", fit.rms_m},
                                 {"pixels", fit.num_points},
                                 {"iterations", fit.iterations}};
  std::cout << report.dump() << std::endl;
  return 0;
}

}  // namespace floorbench::cli
