// floorbench demo: every method on analytic Kinect-like frames with exact labels.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/analytic_scene.h"
#include "core/depth_io.h"
#include "core/metrics.h"
#include "core/overlay.h"
#include "tools/floorbench/commands.h"
#include "tools/floorbench/detector_flags.h"
#include "tools/floorbench/progress.h"
#include "tools/floorbench/staged_folder.h"

namespace floorbench::cli {
namespace {

struct DemoArgs {
  std::vector<std::string> set;  // METHOD.KEY=VALUE
  std::string out = "demo_out";
  int repeats = 20;
  unsigned seed = 7;
};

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

// The frame a detector's calibration (A1's reference curve) is made on: floor only, at the level
// pose, with noise of its own.
DepthImage GroundOnlyFrame(const CameraPose& pose, unsigned seed, const CameraIntrinsics& k) {
  AnalyticScene floor_only;
  floor_only.max_range_m = DemoScene().max_range_m;
  AnalyticFrame ground = RenderAnalytic(floor_only, pose, k);
  KinectNoiseOptions noise;
  noise.seed = seed;
  AddKinectNoise(noise, k, &ground.depth);
  return ground.depth;
}

// A detector of the registry, built once for the demo.
struct DemoDetector {
  const detectors::DetectorInfo* info;
  std::unique_ptr<detectors::Options> options;
  std::unique_ptr<detectors::Detector> detector;
};

// A1's reference curve is fitted robustly here, as floorbench calibrate fits it by default.
const std::vector<std::string> kDemoSettings = {"a1.calibration.loss_scale_m=0.05"};

std::vector<DemoDetector> BuildDetectors(const DepthImage& ground, const CameraIntrinsics& k,
                                         const std::vector<std::string>& user_set) {
  std::vector<std::string> set = kDemoSettings;
  set.insert(set.end(), user_set.begin(), user_set.end());
  std::vector<DemoDetector> built;
  for (const detectors::DetectorInfo& info : detectors::Detectors()) {
    if (info.input != detectors::InputKind::kDepthFrame) continue;
    DemoDetector d{&info, detectors::ConfiguredOptions(info, MethodOverrides(set, info.name)),
                   nullptr};
    std::optional<detectors::Calibration> calibration;
    if (info.calibration)
      calibration = info.calibration->make(ground, k, *d.options, "demo ground-only");
    d.detector = info.build(*d.options, calibration ? &*calibration : nullptr);
    built.push_back(std::move(d));
  }
  return built;
}

// Runs a detector `repeats` times; returns the last run and the median time.
detectors::Detection MedianRun(const detectors::Detector& detector, const DemoFrame& f,
                               const CameraIntrinsics& k, int repeats, double* median_ms) {
  std::vector<double> times;
  detectors::Detection run;
  for (int i = 0; i < repeats; ++i) {
    run = detector.Run(f.frame.depth, k);
    times.push_back(run.milliseconds());
  }
  std::nth_element(times.begin(), times.begin() + times.size() / 2, times.end());
  *median_ms = times[times.size() / 2];
  return run;
}

// The table's last column: what the detector adds (the roll A3 found, the plane's pose), or a
// failure's status.
std::string Notes(const DemoDetector& d, const detectors::Detection& run) {
  const SegmentationResult& r = run.result();
  const std::string notes =
      r.ok() ? d.detector->Summary(run) : "status " + std::string(StatusName(r.status));
  return notes + (r.reliable ? "" : " (unreliable)");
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

int RunDemo(const DemoArgs& args) {
  const CameraIntrinsics k = KinectV1DepthIntrinsics();
  const std::vector<DemoFrame> frames = MakeFrames(args.seed, k);
  const std::vector<DemoDetector> methods =
      BuildDetectors(GroundOnlyFrame(frames[0].pose, args.seed + 100, k), k, args.set);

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
  ProgressBar progress("demo", static_cast<int>(frames.size() * methods.size()));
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
    for (const DemoDetector& d : methods) {
      const std::string& name = d.info->name;
      double ms = 0;
      const detectors::Detection run = MedianRun(*d.detector, f, k, args.repeats, &ms);
      const SegmentationResult& result = run.result();
      const LabelScore score = ScoreLabels(result.labels, f.frame.labels);
      std::printf("\r%-7s %-8s %8.2f%% %9.2f%% %9.3f %7.3f%-2s  %s\n", name.c_str(), f.name.c_str(),
                  100 * score.Accuracy(), 100 * score.LabelAccuracy(), ms, result.fit_rms,
                  d.info->fit_rms_unit.c_str(), Notes(d, run).c_str());
      std::fflush(stdout);
      const cv::Mat3b overlay = RenderOverlay(f.frame.depth, result.labels);
      WriteImageAtomic(overlay, out.Path(f.name + "_" + name + ".png"));
      char caption[96];
      std::snprintf(caption, sizeof caption, "%s %s: %.2f%%", f.name.c_str(), name.c_str(),
                    100 * score.Accuracy());
      tiles.push_back(Captioned(overlay, caption));
      nlohmann::json entry = detectors::Report(*d.info, *d.options, *d.detector, run);
      entry["frame"] = f.name;
      entry["accuracy"] = score.Accuracy();
      entry["label_accuracy"] = score.LabelAccuracy();
      entry["median_milliseconds"] = ms;
      summary["results"].push_back(entry);
      progress.Update(++done);
    }
  }
  progress.Finish();
  WriteImageAtomic(Montage(tiles, static_cast<int>(methods.size()) + 1), out.Path("montage.png"));
  WriteTextAtomic(summary.dump(2) + "\n", out.Path("summary.json"));
  out.Commit();
  std::printf(
      "\naccuracy: ground vs not-ground over pixels with depth; labels ok: ground, obstacle\n"
      "and drop-off all right. Overlays, montage.png and summary.json are in %s\n",
      std::filesystem::absolute(args.out).string().c_str());
  return 0;
}

}  // namespace

void AddDemoCommand(CLI::App* app, CommandRunner* runner) {
  CLI::App* cmd = app->add_subcommand(
      "demo", "Synthesise analytic depth frames, run every method, print accuracy and speed");
  DemoArgs& args = runner->Add(cmd, RunDemo);
  cmd->add_option("--out", args.out, "Folder for overlays and summary.json")->capture_default_str();
  cmd->add_option("--repeats", args.repeats, "Timed runs per method")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--seed", args.seed, "Noise seed")->capture_default_str();
  AddSetOption(cmd, &args.set,
               "Option METHOD.KEY=VALUE of one method, repeatable (e.g. a2.refit_on_ground=false)");
}

}  // namespace floorbench::cli
