// floorbench experiment paper: the depth paper's experiments on our datasets. Renders (or
// reuses) the recipe datasets, evaluates every method on each, and draws the report.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/depth_io.h"
#include "core/image_io.h"
#include "core/overlay.h"
#include "core/sequence.h"
#include "core/types.h"
#include "sim/recipe.h"
#include "tools/floorbench/cli_options.h"
#include "tools/floorbench/commands.h"
#include "tools/floorbench/detector_flags.h"
#include "tools/floorbench/evaluate_dataset.h"
#include "tools/floorbench/experiment_homography.h"
#include "tools/floorbench/frames.h"
#include "tools/floorbench/progress.h"
#include "tools/floorbench/recipes.h"
#include "tools/floorbench/staged_folder.h"

namespace floorbench::cli {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

struct ExperimentArgs {
  std::string name, out, data, scenes;  // out: "" = NAME_report
  std::vector<std::string> set;         // METHOD.KEY=VALUE
  int frames = 0;                       // > 0: at most this many frames per shot
  double scale = 1.0;                   // image size factor
  int stride = 3;                       // homography: pairs (i, i + stride)
};

const std::vector<std::string> kDatasets = {"dataset1", "dataset2", "dataset3", "dataset4"};

// Dataset 2 with one effect of a real sensor or floor each (docs/datasets.md): what it costs
// every method is measured against dataset 2 itself.
struct Effect {
  std::string dataset, effect;
};
const std::vector<Effect> kEffects = {{"dataset2_distortion", "Kinect depth distortion"},
                                      {"dataset2_uneven", "uneven floor (1 cm RMS)"},
                                      {"dataset2_both", "distortion and uneven floor"}};

// Which version of a method a run is: floorbench's defaults, or the paper's as published.
enum class Variant { kFloorbench, kPaper };

// The overrides of one run: the user's --set for the method, then (the paper's variant) the
// registry's as-published options, which win so that the variant stays the paper's method.
std::vector<detectors::Override> RunOverrides(const detectors::DetectorInfo& info,
                                              const ExperimentArgs& args, Variant variant) {
  std::vector<detectors::Override> overrides = MethodOverrides(args.set, info.name);
  if (variant == Variant::kPaper) {
    for (detectors::Override& o :
         detectors::OverridesFromJson(info.as_published, "as_published of " + info.name)) {
      overrides.push_back(std::move(o));
    }
  }
  return overrides;
}

// The variants of a method the experiment runs: floorbench's, and the paper's where it differs.
std::vector<Variant> Variants(const detectors::DetectorInfo& info) {
  if (info.as_published.is_null()) return {Variant::kFloorbench};
  return {Variant::kFloorbench, Variant::kPaper};
}

// The colour camera of frame i's shot, and where it sits relative to the depth camera.
CameraIntrinsics RgbCamera(const Sequence& sequence, std::size_t i, const std::string& where,
                           Eigen::Isometry3d* rgb_from_depth) {
  if (i >= sequence.frames.size()) {
    throw InputError(where + ": lists no frame " + std::to_string(i) + ", the depth folder does");
  }
  const int shot = sequence.frames[i].shot;
  const std::optional<SequenceRgbCamera>& camera =
      sequence.shots[static_cast<std::size_t>(shot)].rgb_camera;
  if (!camera) throw InputError(where + ": shot " + std::to_string(shot) + " has no rgb_camera");
  *rgb_from_depth = camera->depth_from_rgb.inverse();
  return camera->intrinsics;
}

// Fig. 3 of the paper: each dataset 4 frame's RGB with the truth and three methods painted on,
// each with every option it was evaluated with at its best threshold.
void DrawOverlays(const fs::path& folder, const std::vector<EvaluationSummary>& evaluations,
                  const fs::path& out) {
  const std::string where = (folder / "sequence.json").string();
  const Sequence sequence = ReadSequence(where);
  const CameraIntrinsics& depth_k = sequence.depth_camera;
  std::vector<std::unique_ptr<detectors::Detector>> methods;
  for (const char* name : {"a2", "vdisp", "plane"}) {
    const detectors::DetectorInfo& info =
        detectors::FindDetector(name, detectors::InputKind::kDepthFrame);
    for (const EvaluationSummary& e : evaluations) {
      if (e.method != name) continue;
      const auto options = detectors::ConfiguredOptions(
          info, detectors::OverridesFromJson(e.options, "dataset4 evaluation of " + e.method));
      methods.push_back(info.build(*options, nullptr));
    }
  }
  if (methods.size() != 3) throw std::logic_error("dataset4 overlays: an evaluation is missing");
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
    const cv::Mat3b rgb = ReadColourImage(rgb_path);
    if (rgb.cols != rgb_k.width || rgb.rows != rgb_k.height) {
      throw InputError(rgb_path + ": not the RGB camera's size");
    }
    std::vector<cv::Mat> row;
    auto add = [&](const LabelImage& labels) {
      cv::Mat3b small;
      cv::resize(PaintLabelsOnRgb(rgb, rgb_k, labels, depth, k, rgb_from_depth), small, tile, 0, 0,
                 cv::INTER_AREA);
      row.push_back(small);
    };
    add(truth);
    for (const auto& method : methods) add(method->Run(depth, k).result().labels);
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

void DrawDataset4Overlays(const fs::path& folder, const std::vector<EvaluationSummary>& evaluations,
                          const fs::path& out) {
  try {
    DrawOverlays(folder, evaluations, out);
  } catch (const Json::exception& e) {
    throw InputError((folder / "sequence.json").string() + ": cannot draw the overlays (" +
                     e.what() + ")");
  }
}

// One method on one dataset: the typed summary and its files in OUT/eval/RUN.
EvaluationSummary Evaluate(const std::string& run, const fs::path& folder,
                           const detectors::DetectorInfo& info,
                           std::vector<detectors::Override> overrides, const fs::path& report) {
  if (fs::exists(report)) fs::remove_all(report);
  EvaluationOptions o;
  o.dataset = folder.string();
  o.method = info.name;
  o.overrides = std::move(overrides);
  ProgressBar bar("eval " + run, 0);
  o.progress = [&bar](int done, int total) { bar.Update(done, total); };
  const EvaluationSummary e = EvaluateDataset(o);
  bar.Finish();
  StagedFolder staged(report.string());
  WriteEvaluation(e, staged.Dir());
  staged.Commit();
  PrintEvaluation(e, folder.string(), report.string());
  return e;
}

int RunExperiment(const ExperimentArgs& args) {
  if (args.name == "homography") {
    return RunHomographyExperiment({args.out.empty() ? "homography_report" : args.out, args.data,
                                    args.scenes, args.frames, args.set, args.stride});
  }
  const std::string out_folder = args.out.empty() ? "paper_report" : args.out;
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // our lines and the report script's, in order
  const fs::path out(out_folder);
  if (fs::exists(out) && !fs::is_directory(out)) throw InputError(out_folder + ": not a folder");
  // experiment.json is written first (complete: false), so an interrupted run can resume.
  if (fs::exists(out) && !fs::is_empty(out) && !fs::is_regular_file(out / "experiment.json")) {
    throw InputError(out_folder + ": exists and holds something else (choose a new folder)");
  }
  // Every override and recipe checked before anything is rendered.
  for (const detectors::DetectorInfo& info : detectors::Detectors()) {
    for (Variant variant : Variants(info)) {
      detectors::ConfiguredOptions(info, RunOverrides(info, args, variant));
    }
  }
  std::vector<std::string> datasets = kDatasets;
  Json effects = Json::array();
  for (const Effect& effect : kEffects) {
    datasets.push_back(effect.dataset);
    const sim::Recipe recipe =
        sim::ReadRecipe(sim::RecipePath(effect.dataset, ScenesDir(args.scenes)));
    effects.push_back({{"dataset", effect.dataset},
                       {"base", "dataset2"},
                       {"effect", effect.effect},
                       {"description", recipe.description}});
  }
  const fs::path data = args.data.empty() ? out / "data" : fs::path(args.data);
  fs::create_directories(out / "eval");
  WriteTextAtomic(Json{{"experiment", "paper"}, {"complete", false}}.dump(2) + "\n",
                  (out / "experiment.json").string());
  const auto start = std::chrono::steady_clock::now();
  Json runs = Json::array();
  std::vector<EvaluationSummary> dataset4;
  for (const std::string& name : datasets) {
    const fs::path folder = data / name;
    MakeRecipeIfMissing({name, folder.string(), args.scenes, args.frames, args.scale, true});
    for (const detectors::DetectorInfo& info : detectors::Detectors()) {
      if (info.input != detectors::InputKind::kDepthFrame) continue;
      // dataset4 mixes rigs: one calibration (A1's reference) cannot serve it, as in the paper.
      if (info.calibration && name == "dataset4") continue;
      for (Variant variant : Variants(info)) {
        const bool paper = variant == Variant::kPaper;
        const std::string run = name + "_" + info.name + (paper ? "_paper" : "");
        EvaluationSummary e =
            Evaluate(run, folder, info, RunOverrides(info, args, variant), out / "eval" / run);
        // Relative to the report folder, so the report can be redrawn from anywhere.
        runs.push_back({{"dataset", name},
                        {"method", info.name},
                        {"variant", paper ? "paper" : "floorbench"},
                        {"title", info.title + (paper ? " (paper)" : "")},
                        {"options", e.options},
                        {"as_published", paper ? info.as_published : Json()},
                        {"report", (fs::path("eval") / run).string()}});
        if (name == "dataset4" && !paper) dataset4.push_back(std::move(e));
      }
    }
  }
  DrawDataset4Overlays(data / "dataset4", dataset4, out);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Json experiment = {
      {"experiment", "paper"},     {"complete", true},    {"data", fs::absolute(data).string()},
      {"frames_cap", args.frames}, {"scale", args.scale}, {"seconds", seconds},
      {"effects", effects},        {"runs", runs}};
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

}  // namespace

void AddExperimentCommand(CLI::App* app, CommandRunner* runner) {
  CLI::App* cmd = app->add_subcommand(
      "experiment", "Reproduce a paper's experiments on the recipe datasets, with a report");
  ExperimentArgs& args = runner->Add(cmd, RunExperiment);
  cmd->add_option(
         "name", args.name,
         "paper (the depth paper's section 3) or homography (the monocular paper's Fig. 3)")
      ->required()
      ->check(CLI::IsMember({"paper", "homography"}));
  cmd->add_option("--out", args.out, "Report folder (default NAME_report)");
  cmd->add_option("--data", args.data,
                  "Where the datasets are rendered or reused (default OUT/data)");
  AddRecipeOptions(cmd, &args.frames, &args.scale, &args.scenes);
  cmd->add_option("--stride", args.stride,
                  "homography: pairs (i, i + N) of each drive; 3 = 5 pairs a second at 15 fps")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  AddSetOption(cmd, &args.set,
               "Option METHOD.KEY=VALUE of one method, repeatable (e.g. a2.refit_on_ground=false; "
               "floorbench methods NAME lists the keys)");
}

}  // namespace floorbench::cli
