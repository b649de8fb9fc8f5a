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
#include "sim/recipe.h"
#include "tools/floorbench/commands.h"
#include "tools/floorbench/frames.h"
#include "tools/floorbench/methods.h"

namespace floorbench::cli {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

const std::vector<std::string> kDatasets = {"dataset1", "dataset2", "dataset3", "dataset4"};

// What a dataset folder holds: nothing, a complete dataset made with these settings, one made
// with others, or something that is not ours.
enum class Found { kNothing, kMatching, kStale, kForeign };

Found Inspect(const std::string& name, const fs::path& folder, const ExperimentArgs& args) {
  if (!fs::exists(folder) || (fs::is_directory(folder) && fs::is_empty(folder))) {
    return Found::kNothing;
  }
  const fs::path file = folder / "sequence.json";
  if (!fs::is_regular_file(file)) return Found::kForeign;
  Json sequence;
  try {
    std::ifstream in(file);
    sequence = Json::parse(in);
    if (sequence.value("format", "") != "floorbench-sequence/1") return Found::kForeign;
    // The frame count and image width the recipe gives under these --frames and --scale.
    const sim::Recipe recipe = sim::ReadRecipe(sim::RecipePath(name, ScenesDir(args.scenes)));
    const auto frames = static_cast<std::size_t>(sim::RecipeFrames(recipe, args.frames));
    const int width = ScaledIntrinsics(KinectV1DepthIntrinsics(), args.scale).width;
    const bool same = sequence.at("frames").size() == frames &&
                      sequence.at("depth_camera").at("width").get<int>() == width;
    return same ? Found::kMatching : Found::kStale;
  } catch (const Json::exception&) {
    return Found::kForeign;
  }
}

void MakeIfMissing(const std::string& name, const fs::path& folder, const ExperimentArgs& args) {
  switch (Inspect(name, folder, args)) {
    case Found::kMatching:
      std::printf("reusing %s\n", folder.string().c_str());
      return;
    case Found::kForeign:
      throw InputError(folder.string() +
                       ": exists and is not a floorbench dataset (move it, or "
                       "give --data another folder)");
    case Found::kStale:
      std::printf("re-rendering %s (made with other --frames or --scale)\n",
                  folder.string().c_str());
      fs::remove_all(folder);
      break;
    case Found::kNothing:
      if (fs::exists(folder)) fs::remove(folder);
      break;
  }
  DatasetArgs make;
  make.name = name;
  make.out = folder.string();
  make.scenes = args.scenes;
  make.frames = args.frames;
  make.scale = args.scale;
  RunDatasetMake(make);
}

// One shell word, whatever the path holds.
std::string Quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The colour camera of frame i's shot, and where it sits relative to the depth camera.
CameraIntrinsics RgbCamera(const Json& sequence, std::size_t i, const std::string& where,
                           Eigen::Isometry3d* rgb_from_depth) {
  const std::size_t shot = sequence.at("frames").at(i).value("shot", std::size_t{0});
  const Json& c = sequence.contains("shots") ? sequence.at("shots").at(shot).at("rgb_camera")
                                             : sequence.at("rgb_camera");
  Eigen::Matrix4d m;
  for (int e = 0; e < 16; ++e) m(e / 4, e % 4) = c.at("depth_from_rgb").at(e).get<double>();
  *rgb_from_depth = Eigen::Isometry3d(m).inverse();
  const CameraIntrinsics k{c.at("fx"), c.at("fy"),    c.at("cx"),
                           c.at("cy"), c.at("width"), c.at("height")};
  k.Check(where + ": rgb_camera");
  return k;
}

// Fig. 3 of the paper: each dataset 4 frame's RGB with the truth and three methods painted on.
void DrawOverlays(const fs::path& folder, const fs::path& eval, const fs::path& out) {
  const std::string where = (folder / "sequence.json").string();
  std::ifstream in(where);
  const Json sequence = Json::parse(in);
  const Json& d = sequence.at("depth_camera");
  const CameraIntrinsics depth_k{d.at("fx"), d.at("fy"),    d.at("cx"),
                                 d.at("cy"), d.at("width"), d.at("height")};
  depth_k.Check(where + ": depth_camera");
  const std::vector<std::string> methods = {"a2", "vdisp", "plane"};
  std::vector<double> best;
  for (const std::string& method : methods) {
    std::ifstream metrics(eval / ("dataset4_" + method) / "metrics.json");
    best.push_back(Json::parse(metrics).at("best_threshold"));
  }
  std::vector<cv::Mat> rows;
  cv::Size tile;
  const std::vector<std::string> frames = ListDepthFrames((folder / "depth").string());
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const std::string stem = fs::path(frames[f]).stem().string();
    Eigen::Isometry3d rgb_from_depth;
    const CameraIntrinsics rgb_k = RgbCamera(sequence, f, where, &rgb_from_depth);
    tile = cv::Size(rgb_k.width / 2, rgb_k.height / 2);
    CameraIntrinsics k = depth_k;
    const DepthImage depth = LoadFrame(frames[f], &k, 1000, true);
    const std::string label_path = (folder / "labels" / (stem + ".png")).string();
    const LabelImage truth = ReadLabels(label_path);
    if (truth.size() != depth.size()) throw InputError(label_path + ": size differs from depth");
    const std::string rgb_path = (folder / "rgb" / (stem + ".png")).string();
    const cv::Mat3b rgb = cv::imread(rgb_path);
    if (rgb.empty() || rgb.cols != rgb_k.width || rgb.rows != rgb_k.height) {
      throw InputError(rgb_path + ": missing, unreadable or not the RGB camera's size");
    }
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
    if (!rows.empty() && joined.cols != rows.back().cols) {
      cv::resize(joined, joined, rows.back().size());  // shots with other RGB sizes
    }
    rows.push_back(joined);
  }
  if (rows.empty()) return;
  cv::Mat3b header(28, rows[0].cols, cv::Vec3b(32, 32, 32));
  const char* titles[] = {"truth", "A2", "V-disparity", "plane (ours)"};
  for (int i = 0; i < 4; ++i) {
    cv::putText(header, titles[i], {i * rows[0].cols / 4 + 8, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.6,
                cv::Scalar(235, 235, 235), 1, cv::LINE_AA);
  }
  rows.insert(rows.begin(), header);
  cv::Mat montage;
  cv::vconcat(rows, montage);
  WriteImageAtomic(montage, (out / "fig3_dataset4_overlays.jpg").string());
}

void DrawDataset4Overlays(const fs::path& folder, const fs::path& eval, const fs::path& out) {
  try {
    DrawOverlays(folder, eval, out);
  } catch (const Json::exception& e) {
    throw InputError((folder / "sequence.json").string() + ": cannot draw the overlays (" +
                     e.what() + ")");
  }
}

std::string Python() { return fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3"; }

}  // namespace

int RunExperiment(const ExperimentArgs& args) {
  if (args.name != "paper") throw InputError("experiment: only 'paper' is defined");
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // our lines and the report script's, in order
  const fs::path out(args.out);
  if (fs::exists(out) && !fs::is_directory(out)) throw InputError(args.out + ": not a folder");
  // experiment.json is written first (complete: false), so an interrupted run can resume.
  if (fs::exists(out) && !fs::is_empty(out) && !fs::is_regular_file(out / "experiment.json")) {
    throw InputError(args.out + ": exists and holds something else (choose a new folder)");
  }
  const fs::path data = args.data.empty() ? out / "data" : fs::path(args.data);
  fs::create_directories(out / "eval");
  WriteTextAtomic(Json{{"experiment", "paper"}, {"complete", false}}.dump(2) + "\n",
                  (out / "experiment.json").string());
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
      // Relative to the report folder, so the report can be redrawn from anywhere.
      runs.push_back({{"dataset", name},
                      {"method", method},
                      {"report", (fs::path("eval") / (name + "_" + method)).string()}});
    }
  }
  DrawDataset4Overlays(data / "dataset4", out / "eval", out);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Json experiment = {{"experiment", "paper"},
                           {"complete", true},
                           {"data", fs::absolute(data).string()},
                           {"frames_cap", args.frames},
                           {"scale", args.scale},
                           {"seconds", seconds},
                           {"runs", runs}};
  WriteTextAtomic(experiment.dump(2) + "\n", (out / "experiment.json").string());
  const std::string script = std::string(FLOORBENCH_TOOLS_DIR) + "/report.py";
  const std::string command = Python() + " " + Quoted(script) + " " + Quoted(out.string());
  if (std::system(command.c_str()) != 0) {
    throw InputError(out.string() + ": the evaluation is done, but drawing the report failed (" +
                     command + "; needs python3-matplotlib)");
  }
  std::printf("experiment paper: %.0f s; report in %s\n", seconds,
              fs::absolute(out / "report.md").string().c_str());
  return 0;
}

}  // namespace floorbench::cli
