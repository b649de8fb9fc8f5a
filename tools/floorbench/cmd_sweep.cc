// floorbench sweep SPEC.json: a grid over rig, noise, scene or obstacle density, method and
// threshold. Each cell renders its frames, segments and scores them; rows go to SQLite.
#include <tbb/parallel_for.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/depth_io.h"
#include "core/evaluation.h"
#include "core/metrics.h"
#include "core/types.h"
#include "sim/gltf_loader.h"
#include "sim/json_fields.h"
#include "sim/raycaster.h"
#include "sim/recipe.h"
#include "sim/scenegen/scenegen.h"
#include "sim/sensor_model.h"
#include "sim/trajectory.h"
#include "tools/floorbench/commands.h"
#include "tools/floorbench/progress.h"
#include "tools/floorbench/recipes.h"
#include "tools/floorbench/sweep_db.h"
#include "tools/floorbench/sweep_spec.h"

namespace floorbench::cli {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

struct SweepArgs {
  std::string spec, db, scenes;
  int max_cells = 0;  // > 0: stop after this many rendering cells (the rest resume later)
};

// A room with `count` objects scattered in front of the robot (obstacle-density axis).
sim::Scene DensityScene(int count, std::uint32_t seed, const fs::path& cache) {
  Json objects = Json::array({{{"type", "room"}, {"center", {0, 2.5}}, {"size", {7, 9}}}});
  if (count > 0) {
    objects.push_back({{"type", "scatter"},
                       {"count", count},
                       {"area", {-2.8, 1.0, 2.8, 6.0}},
                       {"keep_clear_m", 0.8}});
  }
  const Json spec = {{"name", "density_" + std::to_string(count)}, {"objects", objects}};
  const fs::path file = cache / ("density_" + std::to_string(count) + ".glb");
  WriteTextAtomic(sim::GenerateGlb(sim::ParseSceneSpec(spec, "sweep"), seed), file.string());
  return sim::LoadGltfScene(file.string());
}

// The axes' cartesian product, rendering axes outermost: cell = render * |detect| + detect.
struct RenderCell {
  int scene = 0;  // index into the scene list (or obstacle list)
  double height, pitch, roll, noise;
};

std::vector<RenderCell> RenderCells(const SweepSpec& s, int scenes) {
  std::vector<RenderCell> cells;
  for (int sc = 0; sc < scenes; ++sc) {
    for (double h : s.heights) {
      for (double p : s.pitches) {
        for (double r : s.rolls) {
          for (double n : s.noise) cells.push_back({sc, h, p, r, n});
        }
      }
    }
  }
  return cells;
}

// One configuration's detector at one rendering cell, or why it cannot run there.
struct CellDetector {
  std::unique_ptr<detectors::Detector> detector;
  std::string failure;  // non-empty: the calibration failed (no floor in view at this rig)
};

std::vector<CellDetector> BuildCellDetectors(const std::vector<DetectConfig>& configs,
                                             const DepthImage& ground_only,
                                             const CameraIntrinsics& k) {
  std::vector<CellDetector> built;
  for (const DetectConfig& config : configs) {
    const detectors::DetectorInfo& info =
        detectors::FindDetector(config.method, detectors::InputKind::kDepthFrame);
    const auto options = detectors::ConfiguredOptions(info, config.overrides);
    CellDetector d;
    std::optional<detectors::Calibration> calibration;
    if (info.calibration) {
      try {
        calibration = info.calibration->make(ground_only, k, *options, "sweep");
      } catch (const InputError&) {
        d.failure = info.name + " " + info.calibration->what + " fit failed";
      }
    }
    if (d.failure.empty()) d.detector = info.build(*options, calibration ? &*calibration : nullptr);
    built.push_back(std::move(d));
  }
  return built;
}

// A frame's scores, fit and timing under one detector; a detector that cannot run scores as no
// ground wherever there is depth.
SweepRow ScoreFrame(const CellDetector& d, const DepthImage& depth, const CameraIntrinsics& k,
                    const LabelImage& truth) {
  std::optional<detectors::Detection> run;
  SegmentationResult failed;
  if (d.detector) {
    run = d.detector->Run(depth, k);
  } else {
    MarkFailed(depth, Status::kFitFailed, d.failure, &failed);
  }
  const SegmentationResult& result = run ? run->result() : failed;
  const LabelScore s = ScoreLabels(LabelsForScoring(result, depth), truth);
  SweepRow row;
  const bool scored = s.scored > 0;
  const double nan = std::nan("");
  row.accuracy = scored ? s.Accuracy() : nan;
  row.precision = scored ? s.Precision() : nan;
  row.recall = scored ? s.Recall() : nan;
  row.f1 = scored ? s.F1() : nan;
  row.iou = scored ? s.IoU() : nan;
  row.tp = s.TruePositives();
  row.fp = s.FalsePositives();
  row.fn = s.FalseNegatives();
  row.tn = s.TrueNegatives();
  row.fit_rms = result.ok() ? result.fit_rms : nan;
  row.reliable = result.reliable;
  row.status = std::string(StatusName(result.status));
  row.ms = run ? run->milliseconds() : 0;
  return row;
}

int RunSweep(const SweepArgs& args) {
  const Json spec_json = sim::ReadJsonFile(args.spec, "no such sweep spec");
  SweepSpec spec;
  try {
    spec = ParseSweepSpec(spec_json, args.spec);
  } catch (const Json::exception& e) {  // a value of the wrong type somewhere we did not check
    throw InputError(args.spec + ": wrong type (" + std::string(e.what()) + ")");
  }
  const std::string db_path =
      args.db.empty() ? (fs::path(args.spec).replace_extension(".sqlite")).string() : args.db;
  const std::vector<DetectConfig> configs = DetectConfigs(spec);  // every value checked first
  SweepDatabase db(db_path, spec_json.dump());
  sim::DepthSensorModel sensor = sim::ReadSensorModel(spec.sensor);
  const CameraIntrinsics k = ScaledIntrinsics(KinectV1DepthIntrinsics(), spec.scale);

  // Scenes once each, before any cell: a bad one fails early.
  std::vector<sim::Scene> scenes;
  std::vector<std::string> scene_names;
  const fs::path cache = fs::path(db_path).parent_path() / ".sweep_scenes";
  if (!spec.obstacles.empty()) {
    fs::create_directories(cache);
    for (int n : spec.obstacles) {
      scenes.push_back(DensityScene(n, spec.seed, cache));
      scene_names.push_back("density_" + std::to_string(n));
    }
  } else {
    for (const std::string& name : spec.scenes) {
      const bool bundled = !fs::path(name).has_extension();
      scenes.push_back(sim::LoadGltfScene(
          bundled ? (fs::path(ScenesDir(args.scenes)) / (name + ".glb")).string() : name));
      scene_names.push_back(name);
    }
  }
  std::vector<std::unique_ptr<sim::RayCaster>> casters;
  for (const sim::Scene& s : scenes) casters.push_back(std::make_unique<sim::RayCaster>(s));
  const sim::Scene floor_only = sim::GroundOnlyScene(0.0);
  const sim::RayCaster floor_caster(floor_only);

  const std::vector<RenderCell> cells = RenderCells(spec, static_cast<int>(scenes.size()));
  const int detect = static_cast<int>(configs.size());
  const std::set<int> done = db.DoneCells();
  std::vector<int> todo;
  for (int r = 0; r < static_cast<int>(cells.size()); ++r) {
    if (!done.count(r * detect)) todo.push_back(r);
  }
  if (args.max_cells > 0 && static_cast<int>(todo.size()) > args.max_cells) {
    todo.resize(static_cast<std::size_t>(args.max_cells));
  }
  std::printf("sweep %s: %zu cells x %d frames, %zu done, %zu to run, into %s\n", args.spec.c_str(),
              cells.size() * detect, spec.frames, done.size(), todo.size() * detect,
              db_path.c_str());
  std::fflush(stdout);
  ProgressBar bar("sweep", static_cast<int>(todo.size()));
  std::atomic<int> finished{0};
  std::mutex db_mutex;
  const auto start = std::chrono::steady_clock::now();
  tbb::parallel_for(std::size_t{0}, todo.size(), [&](std::size_t t) {
    const int r = todo[t];
    const RenderCell& c = cells[static_cast<std::size_t>(r)];
    sim::DepthSensorModel model = sensor;
    model.sigma_disparity_px *= c.noise;
    model.lateral_jitter_px *= c.noise;
    sim::Rig rig;
    rig.height_m = c.height;
    rig.pitch_deg = c.pitch;
    rig.roll_deg = c.roll;
    CheckAt(rig, "sweep cell " + std::to_string(r));
    CheckAt(model, "sweep cell " + std::to_string(r) + ": sensor");
    // Frames: the robot at the origin turning from -15 to +15 degrees.
    sim::Trajectory turn;
    for (int f = 0; f < spec.frames; ++f) {
      turn.robot.push_back({0, 0, spec.frames == 1 ? 0.0 : -15.0 + 30.0 * f / (spec.frames - 1)});
    }
    const std::vector<sim::FramePose> poses = sim::PlanFrames(rig, turn, spec.frames);
    const sim::Scene& scene = scenes[static_cast<std::size_t>(c.scene)];
    std::vector<SweepRow> rows;
    std::vector<CellDetector> detectors;
    for (int f = 0; f < spec.frames; ++f) {
      sim::FramePose pose = poses[static_cast<std::size_t>(f)];
      pose.camera.height_m += scene.floor_y;
      const std::uint32_t seed = spec.seed * 1000003u + static_cast<std::uint32_t>(r * 1009 + f);
      const sim::CastResult exact = casters[static_cast<std::size_t>(c.scene)]->Cast(
          k, pose.camera.WorldFromCamera(), model.Cast());
      const DepthImage depth = sim::ApplySensorModel(exact, model, k, seed);
      if (detectors.empty()) {
        // A calibration (A1's reference) is of the floor alone at this cell's rig.
        const sim::CastResult ground = floor_caster.Cast(
            k, sim::PlanFrames(rig, {}, 1)[0].camera.WorldFromCamera(), model.Cast());
        detectors =
            BuildCellDetectors(configs, sim::ApplySensorModel(ground, model, k, seed ^ 7u), k);
      }
      for (std::size_t d = 0; d < configs.size(); ++d) {
        SweepRow row = ScoreFrame(detectors[d], depth, k, exact.labels);
        row.cell = r * detect + static_cast<int>(d);
        row.frame = f;
        row.scene = scene_names[static_cast<std::size_t>(c.scene)];
        row.obstacles = spec.obstacles.empty() ? -1 : spec.obstacles[c.scene];
        row.height_m = c.height;
        row.pitch_deg = c.pitch;
        row.roll_deg = c.roll;
        row.noise_scale = c.noise;
        row.method = configs[d].method;
        row.default_threshold = !configs[d].threshold;
        row.threshold = configs[d].threshold.value_or(0);
        row.parameters = configs[d].parameters.dump();
        rows.push_back(std::move(row));
      }
    }
    std::vector<int> ids;
    for (int d = 0; d < detect; ++d) ids.push_back(r * detect + d);
    {
      const std::lock_guard<std::mutex> lock(db_mutex);
      db.Commit(ids, rows);
    }
    bar.Update(++finished);
  });
  bar.Finish();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "sweep: %zu cells in %.1f s; plot with /usr/bin/python3 tools/plot_sweep.py %s "
      "--x AXIS [--y AXIS] --out FIGURE.png\n",
      todo.size() * detect, seconds, db_path.c_str());
  return 0;
}

}  // namespace

void AddSweepCommand(CLI::App* app, CommandRunner* runner) {
  CLI::App* cmd = app->add_subcommand(
      "sweep", "Sensitivity sweep: render, segment and score a grid of cells into SQLite");
  SweepArgs& args = runner->Add(cmd, RunSweep);
  cmd->add_option("spec", args.spec, "Sweep spec JSON (docs/experiments.md)")->required();
  cmd->add_option("--db", args.db, "SQLite database (default: the spec's name .sqlite)");
  cmd->add_option("--max-cells", args.max_cells,
                  "Stop after this many rendering cells (a later run resumes)");
  cmd->add_option("--scenes", args.scenes, "Scenes folder (see dataset)");
}

}  // namespace floorbench::cli
