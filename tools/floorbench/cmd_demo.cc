// floorbench demo: every method on analytic Kinect-like frames with exact labels.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <opencv2/imgproc.hpp>

#include "core/analytic_scene.h"
#include "core/curve_detectors.h"
#include "core/depth_io.h"
#include "core/metrics.h"
#include "core/overlay.h"
#include "tools/floorbench/commands.h"
#include "tools/floorbench/methods.h"
#include "tools/floorbench/progress.h"
#include "tools/floorbench/staged_folder.h"

namespace floorbench::cli {
namespace {

struct DemoFrame {
  std::string name, description;
  CameraPose pose;
  AnalyticFrame frame;
};

cv::Mat3b Captioned(const cv::Mat3b& image, const std::string& caption) {
  cv::Mat3b out;
  cv::copyMakeBorder(image, out, 28, 0, 0, 0, cv::BORDER_CONSTANT, cv::Scalar(255, 255, 255));
  cv::putText(out, caption, {8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  return out;
}

cv::Mat3b Legend(int width) {
  cv::Mat3b legend(28, width, cv::Vec3b(255, 255, 255));
  const std::pair<Label, const char*> items[] = {{Label::kGround, "ground"},
                                                 {Label::kObstacle, "obstacle"},
                                                 {Label::kDropOff, "drop-off"},
                                                 {Label::kInvalid, "no depth"}};
  int x = 8;
  for (const auto& [label, text] : items) {
    const cv::Vec3b c = LabelColor(label);
    cv::rectangle(legend, {x, 6, 16, 16}, cv::Scalar(c[0], c[1], c[2]), cv::FILLED);
    cv::putText(legend, text, {x + 22, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    x += 150;
  }
  return legend;
}

std::vector<DemoFrame> MakeFrames(unsigned seed, const CameraIntrinsics& k) {
  std::vector<DemoFrame> frames(2);
  frames[0].name = "level";
  frames[0].description = "0.60 m high, pitch 25 deg, no roll";
  frames[0].pose.height_m = 0.6;
  frames[0].pose.pitch_deg = 25;
  frames[1] = frames[0];
  frames[1].name = "rolled";
  frames[1].description = "0.60 m high, pitch 25 deg, roll 12 deg";
  frames[1].pose.roll_deg = 12;
  KinectNoiseOptions noise;
  for (DemoFrame& f : frames) {
    f.frame = RenderAnalytic(DemoScene(), f.pose, k);
    noise.seed = seed++;
    AddKinectNoise(noise, k, &f.frame.depth);
  }
  return frames;
}

// A1's reference: a ground-only frame at the level pose, with its own noise.
ReferenceCurve DemoReference(const CameraPose& pose, unsigned seed, const CameraIntrinsics& k) {
  AnalyticScene floor_only;
  floor_only.max_range_m = DemoScene().max_range_m;
  AnalyticFrame ground = RenderAnalytic(floor_only, pose, k);
  KinectNoiseOptions noise;
  noise.seed = seed;
  AddKinectNoise(noise, k, &ground.depth);
  const CurveFitSummary fit = CalibrateReferenceCurve(ground.depth);
  if (!fit.ok()) throw std::runtime_error("demo calibration failed: " + fit.message);
  return ReferenceCurve{fit.curve, fit.rms_m, k.width, k.height, "demo ground-only"};
}

// Runs a method `repeats` times; returns the last run and the median time.
MethodRun MedianRun(Method method, const DemoFrame& f, const CameraIntrinsics& k,
                    const MethodParameters& parameters, int repeats, double* median_ms) {
  std::vector<double> times;
  MethodRun run;
  for (int i = 0; i < repeats; ++i) {
    run = RunMethod(method, f.frame.depth, k, parameters);
    times.push_back(run.milliseconds);
  }
  std::nth_element(times.begin(), times.begin() + times.size() / 2, times.end());
  *median_ms = times[times.size() / 2];
  return run;
}

// The table's last column: the roll A3 found, the pose the plane found, or a failure's status.
std::string Notes(Method method, const MethodRun& run) {
  char buf[96] = "";
  if (!run.result.ok()) {
    std::snprintf(buf, sizeof buf, "status %s", run.report["status"].get<std::string>().c_str());
  } else if (method == Method::kA3) {
    std::snprintf(buf, sizeof buf, "roll found %.1f deg", run.report["roll_deg"].get<double>());
  } else if (method == Method::kPlane) {
    std::snprintf(buf, sizeof buf, "h %.3f m, pitch %.2f, roll %.2f",
                  run.report["model"]["height_m"].get<double>(),
                  run.report["model"]["pitch_deg"].get<double>(),
                  run.report["model"]["roll_deg"].get<double>());
  }
  return std::string(buf) + (run.result.reliable ? "" : " (unreliable)");
}

// One row per frame (exact labels, then each method) at half size, and a legend.
cv::Mat Montage(const std::vector<cv::Mat3b>& tiles, int columns) {
  std::vector<cv::Mat> rows;
  for (size_t first = 0; first + columns <= tiles.size(); first += columns) {
    std::vector<cv::Mat> row;
    for (int c = 0; c < columns; ++c) {
      cv::Mat small;
      cv::resize(tiles[first + c], small, {}, 0.5, 0.5, cv::INTER_AREA);
      row.push_back(small);
    }
    cv::Mat joined;
    cv::hconcat(row, joined);
    rows.push_back(joined);
  }
  rows.push_back(Legend(rows[0].cols));
  cv::Mat montage;
  cv::vconcat(rows, montage);
  return montage;
}

}  // namespace

int RunDemo(const DemoArgs& args) {
  const CameraIntrinsics k = KinectV1DepthIntrinsics();
  const std::vector<DemoFrame> frames = MakeFrames(args.seed, k);
  MethodParameters parameters;
  parameters.reference = DemoReference(frames[0].pose, args.seed + 100, k);

  StagedFolder out(args.out);
  nlohmann::json summary = {{"frames", nlohmann::json::array()},
                            {"results", nlohmann::json::array()}};
  std::vector<cv::Mat3b> tiles;
  std::printf(
      "floorbench demo: %dx%d analytic frames (boxes, a pit, a far wall, no-depth patches),\n"
      "Kinect v1 noise (disparity sigma 0.07 px, 1/8 px steps); %d timed runs each\n\n",
      k.width, k.height, args.repeats);
  std::printf("%-7s %-8s %9s %10s %9s %9s  %s\n", "method", "frame", "accuracy", "labels ok",
              "ms/frame", "fit rms", "notes");
  ProgressBar progress("demo", static_cast<int>(frames.size() * MethodNames().size()));
  int done = 0;
  for (const DemoFrame& f : frames) {
    summary["frames"].push_back({{"name", f.name},
                                 {"description", f.description},
                                 {"height_m", f.pose.height_m},
                                 {"pitch_deg", f.pose.pitch_deg},
                                 {"roll_deg", f.pose.roll_deg}});
    WriteImageAtomic(ColorizeDepth(f.frame.depth), out.Path(f.name + "_depth.png"));
    const cv::Mat3b truth = RenderOverlay(f.frame.depth, f.frame.labels);
    WriteImageAtomic(truth, out.Path(f.name + "_truth.png"));
    tiles.push_back(Captioned(truth, f.name + ": exact labels"));
    for (const std::string& name : MethodNames()) {
      const Method method = ParseMethod(name);
      double ms = 0;
      const MethodRun run = MedianRun(method, f, k, parameters, args.repeats, &ms);
      const LabelScore score = ScoreLabels(run.result.labels, f.frame.labels);
      const char* unit = (method == Method::kVDisparity || method == Method::kPlane) ? "px" : "m";
      std::printf("\r%-7s %-8s %8.2f%% %9.2f%% %9.3f %7.3f%-2s  %s\n", name.c_str(), f.name.c_str(),
                  100 * score.Accuracy(), 100 * score.LabelAccuracy(), ms, run.result.fit_rms, unit,
                  Notes(method, run).c_str());
      std::fflush(stdout);
      const cv::Mat3b overlay = RenderOverlay(f.frame.depth, run.result.labels);
      WriteImageAtomic(overlay, out.Path(f.name + "_" + name + ".png"));
      char caption[96];
      std::snprintf(caption, sizeof caption, "%s %s: %.2f%%", f.name.c_str(), name.c_str(),
                    100 * score.Accuracy());
      tiles.push_back(Captioned(overlay, caption));
      nlohmann::json entry = run.report;
      entry["frame"] = f.name;
      entry["accuracy"] = score.Accuracy();
      entry["label_accuracy"] = score.LabelAccuracy();
      entry["median_milliseconds"] = ms;
      summary["results"].push_back(entry);
      progress.Update(++done);
    }
  }
  progress.Finish();
  WriteImageAtomic(Montage(tiles, static_cast<int>(MethodNames().size()) + 1),
                   out.Path("montage.png"));
  WriteTextAtomic(summary.dump(2) + "\n", out.Path("summary.json"));
  out.Commit();
  std::printf(
      "\naccuracy: ground vs not-ground over pixels with depth; labels ok: ground, obstacle\n"
      "and drop-off all right. Overlays, montage.png and summary.json are in %s\n",
      std::filesystem::absolute(args.out).string().c_str());
  return 0;
}

}  // namespace floorbench::cli
