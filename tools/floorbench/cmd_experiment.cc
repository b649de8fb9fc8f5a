// floorbench experiment paper: the depth paper's experiments on our datasets. Renders (or
// reuses) the recipe datasets, evaluates every method on each, and draws the report.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/depth_io.h"
#include "core/overlay.h"
#include "core/types.h"
#include "tools/floorbench/commands.h"
#include "tools/floorbench/methods.h"

namespace floorbench::cli {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

const std::vector<std::string> kDatasets = {"dataset1", "dataset2", "dataset3", "dataset4"};

// A dataset folder that is complete: dataset make writes sequence.json last.
bool Complete(const fs::path& folder) { return fs::is_regular_file(folder / "sequence.json"); }

void MakeIfMissing(const std::string& name, const fs::path& folder, const ExperimentArgs& args) {
  if (Complete(folder)) {
    std::printf("reusing %s\n", folder.string().c_str());
    return;
  }
  if (fs::exists(folder)) fs::remove_all(folder);  // an interrupted run's leftovers
  DatasetArgs make;
  make.name = name;
  make.out = folder.string();
  make.scenes = args.scenes;
  make.frames = args.frames;
  make.scale = args.scale;
  RunDatasetMake(make);
}

// Fig. 3 of the paper: each dataset 4 frame's RGB with the truth and three methods painted on.
void DrawDataset4Overlays(const fs::path& folder, const fs::path& eval, const fs::path& out) {
  std::ifstream in(folder / "sequence.json");
  const Json sequence = Json::parse(in);
  const Json& c = sequence.at("rgb_camera");
  const CameraIntrinsics rgb_k{c.at("fx"), c.at("fy"),    c.at("cx"),
                               c.at("cy"), c.at("width"), c.at("height")};
  const Json& d = sequence.at("depth_camera");
  const CameraIntrinsics depth_k{d.at("fx"), d.at("fy"),    d.at("cx"),
                                 d.at("cy"), d.at("width"), d.at("height")};
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = c.at("depth_from_rgb")[i];
  const Eigen::Isometry3d rgb_from_depth(Eigen::Isometry3d(m).inverse());
  const std::vector<std::string> methods = {"a2", "vdisp", "plane"};
  std::vector<double> best;
  for (const std::string& method : methods) {
    std::ifstream metrics(eval / ("dataset4_" + method) / "metrics.json");
    best.push_back(Json::parse(metrics).at("best_threshold"));
  }
  const cv::Size tile(rgb_k.width / 2, rgb_k.height / 2);
  std::vector<cv::Mat> rows;
  const std::vector<std::string> frames = ListDepthFrames((folder / "depth").string());
  for (const std::string& frame : frames) {
    const std::string stem = fs::path(frame).stem().string();
    CameraIntrinsics k = depth_k;
    const DepthImage depth = ReadDepth(frame);
    const LabelImage truth = ReadLabels((folder / "labels" / (stem + ".png")).string());
    const cv::Mat3b rgb = cv::imread((folder / "rgb" / (stem + ".png")).string());
    if (rgb.empty()) throw InputError((folder / "rgb" / (stem + ".png")).string() + ": no RGB");
    std::vector<cv::Mat> row;
    auto add = [&](const LabelImage& labels) {
      cv::Mat3b small;
      cv::resize(PaintLabelsOnRgb(rgb, rgb_k, labels, depth, k, rgb_from_depth), small, tile, 0, 0,
                 cv::INTER_AREA);
      row.push_back(small);
    };
    add(truth);
    for (std::size_t i = 0; i < methods.size(); ++i) {
      MethodParameters p;
      p.threshold = best[i];
      p.threshold_mode = "constant";
      add(RunMethod(ParseMethod(methods[i]), depth, k, p).result.labels);
    }
    cv::Mat joined;
    cv::hconcat(row, joined);
    rows.push_back(joined);
  }
  cv::Mat3b header(28, tile.width * 4, cv::Vec3b(32, 32, 32));
  const char* titles[] = {"truth", "A2", "V-disparity", "plane (ours)"};
  for (int i = 0; i < 4; ++i) {
    cv::putText(header, titles[i], {i * tile.width + 8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.6,
                cv::Scalar(235, 235, 235), 1, cv::LINE_AA);
  }
  rows.insert(rows.begin(), header);
  cv::Mat montage;
  cv::vconcat(rows, montage);
  WriteImageAtomic(montage, (out / "fig3_dataset4_overlays.jpg").string());
}

std::string Python() { return fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3"; }

}  // namespace

int RunExperiment(const ExperimentArgs& args) {
  if (args.name != "paper") throw InputError("experiment: only 'paper' is defined");
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // our lines and the report script's, in order
  const fs::path out(args.out);
  if (fs::exists(out) && !fs::is_empty(out) && !fs::is_regular_file(out / "experiment.json")) {
    throw InputError(args.out + ": exists and holds something else (choose a new folder)");
  }
  const fs::path data = args.data.empty() ? out / "data" : fs::path(args.data);
  fs::create_directories(out / "eval");
  const auto start = std::chrono::steady_clock::now();
  Json runs = Json::array();
  for (const std::string& name : kDatasets) {
    const fs::path folder = data / name;
    MakeIfMissing(name, folder, args);
    for (const std::string& method : MethodNames()) {
      // dataset4 mixes rigs: one A1 reference cannot serve it, as in the paper.
      if (method == "a1" && name == "dataset4") continue;
      const fs::path report = out / "eval" / (name + "_" + method);
      if (fs::exists(report)) fs::remove_all(report);
      EvalArgs eval;
      eval.dataset = folder.string();
      eval.method = method;
      eval.out = report.string();
      RunEval(eval);
      runs.push_back({{"dataset", name}, {"method", method}, {"report", report.string()}});
    }
  }
  DrawDataset4Overlays(data / "dataset4", out / "eval", out);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Json experiment = {{"experiment", "paper"},     {"data", fs::absolute(data).string()},
                           {"frames_cap", args.frames}, {"scale", args.scale},
                           {"seconds", seconds},        {"runs", runs}};
  WriteTextAtomic(experiment.dump(2) + "\n", (out / "experiment.json").string());
  const std::string script = std::string(FLOORBENCH_TOOLS_DIR) + "/report.py";
  const std::string command = Python() + " " + script + " " + out.string();
  if (std::system(command.c_str()) != 0) {
    throw InputError(out.string() + ": the evaluation is done, but drawing the report failed (" +
                     command + "; needs python3-matplotlib)");
  }
  std::printf("experiment paper: %.0f s; report in %s\n", seconds,
              fs::absolute(out / "report.md").string().c_str());
  return 0;
}

}  // namespace floorbench::cli
