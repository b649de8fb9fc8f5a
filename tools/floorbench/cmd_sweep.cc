// floorbench sweep SPEC.json: a grid over rig, noise, scene or obstacle density, method and
// threshold. Each cell renders its frames, segments and scores them; rows go to SQLite.
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/curve_detectors.h"
#include "core/evaluation.h"
#include "core/metrics.h"
#include "core/types.h"
#include "sim/json_fields.h"
#include "sim/raycaster.h"
#include "sim/scene.h"
#include "sim/scenegen.h"
#include "sim/sensor_model.h"
#include "sim/trajectory.h"
#include "tools/floorbench/commands.h"
#include "tools/floorbench/methods.h"
#include "tools/floorbench/progress.h"
#include "tools/floorbench/sweep_db.h"

namespace floorbench::cli {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

struct SweepSpec {
  std::vector<std::string> scenes = {"office"};
  std::vector<int> obstacles;  // non-empty: generated rooms with this many scattered objects
  std::vector<double> heights = {0.6}, pitches = {20}, rolls = {0}, noise = {1};
  std::vector<std::string> methods = {"a2", "plane"};
  std::vector<std::optional<double>> thresholds = {std::nullopt};
  int frames = 3;
  double scale = 0.5;
  std::uint32_t seed = 1;
  std::string sensor = "kinect";
};

std::vector<double> Numbers(const Json& j, const char* key, std::vector<double> fallback,
                            const std::string& where) {
  if (!j.contains(key)) return fallback;
  const Json& v = j[key];
  if (!v.is_array() || v.empty()) throw InputError(where + ": '" + key + "' must be a list");
  std::vector<double> out;
  for (const Json& x : v) {
    if (!x.is_number() || !std::isfinite(x.get<double>())) {
      throw InputError(where + ": '" + key + "' must hold numbers");
    }
    out.push_back(x.get<double>());
  }
  return out;
}

const Json& List(const Json& a, const char* key, const std::string& where) {
  if (!a[key].is_array() || a[key].empty()) {
    throw InputError(where + ": '" + key + "' must be a non-empty list");
  }
  return a[key];
}

SweepSpec ParseSpec(const Json& j, const std::string& path) {
  if (!j.is_object() || !j.contains("axes") || !j["axes"].is_object()) {
    throw InputError(path + ": a sweep spec is an object with \"axes\" (docs/experiments.md)");
  }
  for (const auto& [key, value] : j.items()) {
    if (key != "axes" && key != "frames" && key != "scale" && key != "seed" && key != "sensor" &&
        key != "name" && key != "description") {
      throw InputError(path + ": unknown key '" + key + "'");
    }
  }
  SweepSpec s;
  const Json& a = j["axes"];
  const std::string where = path + ": axes";
  for (const auto& [key, value] : a.items()) {
    static const std::set<std::string> known = {"scene",    "obstacles",   "height_m", "pitch_deg",
                                                "roll_deg", "noise_scale", "method",   "threshold"};
    if (!known.count(key)) throw InputError(where + ": unknown axis '" + key + "'");
  }
  if (a.contains("scene")) {
    s.scenes.clear();
    for (const Json& x : List(a, "scene", where)) {
      if (!x.is_string()) throw InputError(where + ": 'scene' holds names or .glb paths");
      s.scenes.push_back(x.get<std::string>());
    }
  }
  for (double n :
       a.contains("obstacles") ? Numbers(a, "obstacles", {}, where) : std::vector<double>{}) {
    if (n < 0 || n > 200 || n != std::floor(n)) throw InputError(where + ": obstacles 0..200");
    s.obstacles.push_back(static_cast<int>(n));
  }
  s.heights = Numbers(a, "height_m", s.heights, where);
  s.pitches = Numbers(a, "pitch_deg", s.pitches, where);
  s.rolls = Numbers(a, "roll_deg", s.rolls, where);
  s.noise = Numbers(a, "noise_scale", s.noise, where);
  for (double n : s.noise) {
    if (n < 0 || n > 20) throw InputError(where + ": noise_scale in [0, 20]");
  }
  if (a.contains("method")) {
    s.methods.clear();
    for (const Json& x : List(a, "method", where)) {
      if (!x.is_string()) throw InputError(where + ": 'method' holds method names");
      ParseMethod(x.get<std::string>());
      s.methods.push_back(x.get<std::string>());
    }
  }
  if (a.contains("threshold")) {
    s.thresholds.clear();
    for (const Json& x : List(a, "threshold", where)) {
      if (!x.is_null() && !(x.is_number() && x.get<double>() > 0)) {
        throw InputError(where + ": thresholds are numbers > 0 or null (the method's default)");
      }
      s.thresholds.push_back(x.is_null() ? std::nullopt : std::optional<double>(x.get<double>()));
    }
  }
  s.frames = sim::JsonWholeNumber(j, "frames", s.frames, 1, 1000, path);
  s.seed = static_cast<std::uint32_t>(sim::JsonWholeNumber(j, "seed", 1, 0, 1 << 30, path));
  if (j.contains("scale")) {
    if (!j["scale"].is_number()) throw InputError(path + ": 'scale' must be a number");
    s.scale = j["scale"].get<double>();
  }
  if (j.contains("sensor")) {
    if (!j["sensor"].is_string()) throw InputError(path + ": 'sensor' must be a string");
    s.sensor = j["sensor"].get<std::string>();
  }
  if (!(s.scale > 0.05 && s.scale <= 2)) throw InputError(path + ": scale in (0.05, 2]");
  // Every rig up front: a bad value must not fail the sweep halfway, its database half full.
  for (double h : s.heights) {
    for (double p : s.pitches) {
      for (double r : s.rolls) {
        sim::Rig rig;
        rig.height_m = h;
        rig.pitch_deg = p;
        rig.roll_deg = r;
        rig.Check(where);
      }
    }
  }
  return s;
}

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
  sim::WriteGlbAtomic(sim::GenerateGlb(sim::ParseSceneSpec(spec, "sweep"), seed), file.string());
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

}  // namespace

int RunSweep(const SweepArgs& args) {
  if (!fs::is_regular_file(args.spec)) throw InputError(args.spec + ": no such sweep spec");
  Json spec_json;
  try {
    std::ifstream in(args.spec);
    spec_json = Json::parse(in);
  } catch (const Json::exception& e) {
    throw InputError(args.spec + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  SweepSpec spec;
  try {
    spec = ParseSpec(spec_json, args.spec);
  } catch (const Json::exception& e) {  // a value of the wrong type somewhere we did not check
    throw InputError(args.spec + ": wrong type (" + std::string(e.what()) + ")");
  }
  const std::string db_path =
      args.db.empty() ? (fs::path(args.spec).replace_extension(".sqlite")).string() : args.db;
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
  sim::Scene floor_only;
  floor_only.meshes.push_back(sim::Mesh{"floor",
                                        {{-20, 0, -20}, {-20, 0, 20}, {20, 0, 20}, {20, 0, -20}},
                                        {},
                                        {{0, 1, 2}, {0, 2, 3}},
                                        {Label::kGround, Label::kGround},
                                        -1});
  const sim::RayCaster floor_caster(floor_only);

  const std::vector<RenderCell> cells = RenderCells(spec, static_cast<int>(scenes.size()));
  const int detect = static_cast<int>(spec.methods.size() * spec.thresholds.size());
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
    rig.Check("sweep cell " + std::to_string(r));
    // Frames: the robot at the origin turning from -15 to +15 degrees.
    sim::Trajectory turn;
    for (int f = 0; f < spec.frames; ++f) {
      turn.robot.push_back({0, 0, spec.frames == 1 ? 0.0 : -15.0 + 30.0 * f / (spec.frames - 1)});
    }
    const std::vector<sim::FramePose> poses = sim::PlanFrames(rig, turn, spec.frames);
    std::optional<ReferenceCurve> reference;
    bool reference_ok = true;
    const sim::Scene& scene = scenes[static_cast<std::size_t>(c.scene)];
    std::vector<SweepRow> rows;
    for (int f = 0; f < spec.frames; ++f) {
      sim::FramePose pose = poses[static_cast<std::size_t>(f)];
      pose.camera.height_m += scene.floor_y;
      const std::uint32_t seed = spec.seed * 1000003u + static_cast<std::uint32_t>(r * 1009 + f);
      const sim::CastResult exact = casters[static_cast<std::size_t>(c.scene)]->Cast(
          k, pose.camera.WorldFromCamera(), model.Cast());
      const DepthImage depth = sim::ApplySensorModel(exact, model, k, seed);
      for (std::size_t m = 0; m < spec.methods.size(); ++m) {
        const Method method = ParseMethod(spec.methods[m]);
        if (method == Method::kA1 && !reference) {
          // A1's reference: the floor alone at this cell's rig.
          const sim::CastResult ground = floor_caster.Cast(
              k, sim::PlanFrames(rig, {}, 1)[0].camera.WorldFromCamera(), model.Cast());
          const CurveFitSummary fit =
              CalibrateReferenceCurve(sim::ApplySensorModel(ground, model, k, seed ^ 7u), {});
          reference_ok = fit.ok();
          reference = ReferenceCurve{fit.curve, fit.rms_m, k.width, k.height, "sweep"};
        }
        for (std::size_t th = 0; th < spec.thresholds.size(); ++th) {
          MethodParameters p;
          p.reference = reference;
          p.threshold = spec.thresholds[th];
          if (p.threshold) p.threshold_mode = "constant";
          MethodRun run;
          if (method == Method::kA1 && !reference_ok) {
            // No reference curve at this rig (no floor in view): A1 cannot run.
            MarkFailed(depth, Status::kFitFailed, "A1 reference fit failed", &run.result);
          } else {
            run = RunMethod(method, depth, k, p);
          }
          const LabelScore s = ScoreLabels(LabelsForScoring(run.result, depth), exact.labels);
          SweepRow row;
          row.cell = r * detect + static_cast<int>(m * spec.thresholds.size() + th);
          row.frame = f;
          row.scene = scene_names[static_cast<std::size_t>(c.scene)];
          row.obstacles = spec.obstacles.empty() ? -1 : spec.obstacles[c.scene];
          row.height_m = c.height;
          row.pitch_deg = c.pitch;
          row.roll_deg = c.roll;
          row.noise_scale = c.noise;
          row.method = spec.methods[m];
          row.default_threshold = !spec.thresholds[th];
          row.threshold = spec.thresholds[th].value_or(0);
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
          row.fit_rms = run.result.ok() ? run.result.fit_rms : std::nan("");
          row.reliable = run.result.reliable;
          row.status = std::string(StatusName(run.result.status));
          row.ms = run.milliseconds;
          rows.push_back(row);
        }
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

}  // namespace floorbench::cli
