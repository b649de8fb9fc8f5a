#include "sim/recipe.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/types.h"
#include "sim/frame_render.h"
#include "sim/gltf_loader.h"
#include "sim/json_fields.h"

namespace floorbench::sim {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

bool Flag(const Json& j, const char* key, bool fallback, const std::string& where) {
  if (!j.contains(key)) return fallback;
  if (!j[key].is_boolean()) throw InputError(where + ": '" + key + "' must be true or false");
  return j[key].get<bool>();
}

std::string Text(const Json& j, const char* key, const std::string& fallback,
                 const std::string& where) {
  if (!j.contains(key)) return fallback;
  if (!j[key].is_string()) throw InputError(where + ": '" + key + "' must be a string");
  return j[key].get<std::string>();
}

RecipeShot ReadShot(const Json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where + ": a shot is a JSON object");
  JsonOnlyKeys(j, {"scene", "rig", "trajectory", "frames"}, where);
  RecipeShot shot;
  shot.scene = Text(j, "scene", "", where);
  if (shot.scene.empty()) throw InputError(where + ": 'scene' names a bundled scene or a file");
  if (j.contains("rig")) shot.rig = RigFromJson(j["rig"], where + ".rig");
  if (j.contains("trajectory")) {
    shot.trajectory = TrajectoryFromJson(j["trajectory"], where + ".trajectory");
  }
  shot.frames = JsonWholeNumber(j, "frames", 0, 0, 100000, where);
  return shot;
}

FloorReliefOptions ReadFloorRelief(const Json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where + ": 'floor_relief' must be a JSON object");
  JsonOnlyKeys(j, {"rms_m", "wavelength_m", "seed", "cell_m", "edge_taper_m"}, where);
  if (!j.contains("rms_m")) throw InputError(where + ": 'rms_m' is required (metres, e.g. 0.01)");
  FloorReliefOptions relief;
  relief.rms_m = JsonNumber(j, "rms_m", relief.rms_m, where);
  relief.wavelength_m = JsonNumber(j, "wavelength_m", relief.wavelength_m, where);
  relief.seed = static_cast<std::uint32_t>(
      JsonWholeNumber(j, "seed", static_cast<int>(relief.seed), 0, 1 << 30, where));
  relief.cell_m = JsonNumber(j, "cell_m", relief.cell_m, where);
  relief.edge_taper_m = JsonNumber(j, "edge_taper_m", relief.edge_taper_m, where);
  CheckAt(relief, where);
  if (!relief.enabled()) throw InputError(where + ": 'rms_m' must be above 0 (omit floor_relief)");
  return relief;
}

// A bundled name means FOLDER/NAME.glb; anything that looks like a file is relative to the recipe.
std::string ScenePath(const std::string& scene, const Recipe& recipe, const std::string& scenes) {
  const fs::path p(scene);
  if (p.has_extension() || p.has_parent_path()) return (fs::path(recipe.folder) / p).string();
  return (fs::path(scenes) / (scene + ".glb")).string();
}

}  // namespace

Scene GroundOnlyScene(double floor_y) {
  Scene scene;
  Mesh floor;
  const auto y = static_cast<float>(floor_y);
  floor.name = "ground only";
  floor.vertices = {{-20, y, -20}, {-20, y, 20}, {20, y, 20}, {20, y, -20}};
  floor.triangles = {{0, 1, 2}, {0, 2, 3}};
  floor.labels = {Label::kGround, Label::kGround};
  scene.meshes = {floor};
  scene.floor_y = floor_y;
  return scene;
}

int ShotFrames(const RecipeShot& shot, int max_frames) {
  const int own = shot.frames > 0
                      ? shot.frames
                      : std::max<int>(1, static_cast<int>(shot.trajectory.robot.size()));
  return max_frames > 0 ? std::min(own, max_frames) : own;
}

int RecipeFrames(const Recipe& recipe, int max_frames) {
  int frames = 0;
  for (const RecipeShot& shot : recipe.shots) frames += ShotFrames(shot, max_frames);
  return frames;
}

Recipe ReadRecipe(const std::string& path) {
  const Json j = ReadJsonFile(path, "no such recipe file");
  if (!j.is_object()) throw InputError(path + ": a recipe is a JSON object");
  JsonOnlyKeys(j,
               {"name", "description", "sensor", "seed", "ground_only", "rgb", "rgb_grey",
                "floor_relief", "shots"},
               path);
  Recipe r;
  r.folder = fs::path(path).parent_path().string();
  r.name = Text(j, "name", fs::path(path).stem().string(), path);
  r.description = Text(j, "description", "", path);
  r.sensor = Text(j, "sensor", r.sensor, path);
  r.seed = static_cast<std::uint32_t>(JsonWholeNumber(j, "seed", 1, 0, 1 << 30, path));
  r.ground_only = Flag(j, "ground_only", r.ground_only, path);
  r.rgb = Flag(j, "rgb", r.rgb, path);
  r.rgb_grey = Flag(j, "rgb_grey", r.rgb_grey, path);
  if (r.rgb_grey && !r.rgb) throw InputError(path + ": 'rgb_grey' needs 'rgb': true");
  if (j.contains("floor_relief")) {
    r.floor_relief = ReadFloorRelief(j["floor_relief"], path + ": floor_relief");
  }
  if (!j.contains("shots") || !j["shots"].is_array() || j["shots"].empty()) {
    throw InputError(path + ": 'shots' must be a non-empty array");
  }
  for (std::size_t i = 0; i < j["shots"].size(); ++i) {
    r.shots.push_back(ReadShot(j["shots"][i], path + ": shots[" + std::to_string(i) + "]"));
  }
  return r;
}

std::vector<std::string> ListRecipes(const std::string& scenes_dir) {
  const fs::path folder = fs::path(scenes_dir) / "recipes";
  if (!IsFolder(folder)) throw InputError(folder.string() + ": no recipes folder");
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (entry.is_regular_file() && entry.path().extension() == ".json") {
      names.push_back(entry.path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string RecipePath(const std::string& name_or_path, const std::string& scenes_dir) {
  if (fs::path(name_or_path).extension() == ".json") return name_or_path;
  const fs::path path = fs::path(scenes_dir) / "recipes" / (name_or_path + ".json");
  if (!IsRegularFile(path)) {
    throw InputError(name_or_path + ": no such recipe in " +
                     (fs::path(scenes_dir) / "recipes").string() +
                     " (floorbench dataset list shows them)");
  }
  return path.string();
}

void MakeOptions::Check() const {
  if (max_frames < 0) throw OptionError("max_frames", "must be >= 0");
  if (!(scale > 0.05 && scale <= 4)) throw OptionError("scale", "must be in (0.05, 4]");
}

std::unique_ptr<PreparedRecipe> PrepareRecipe(const Recipe& recipe, const MakeOptions& options) {
  options.Check();
  auto prepared = std::make_unique<PreparedRecipe>();
  RenderJob& job = prepared->job;
  job.depth_intrinsics = ScaledIntrinsics(KinectV1DepthIntrinsics(), options.scale);
  job.sensor = ReadSensorModel(IsSensorPreset(recipe.sensor)
                                   ? recipe.sensor
                                   : (fs::path(recipe.folder) / recipe.sensor).string());
  CheckDistortionFits(job.sensor, job.depth_intrinsics);
  job.seed = recipe.seed;
  job.render_rgb = recipe.rgb && options.rgb;
  job.rgb_grey = recipe.rgb_grey;
  // Scenes load once each, before anything renders, so a bad one fails early.
  std::vector<std::string> paths;
  for (const RecipeShot& r : recipe.shots)
    paths.push_back(ScenePath(r.scene, recipe, options.scenes_dir));
  std::vector<std::string> unique = paths;
  std::sort(unique.begin(), unique.end());
  unique.erase(std::unique(unique.begin(), unique.end()), unique.end());
  prepared->scenes.reserve(unique.size());
  for (const std::string& p : unique) {
    prepared->scenes.push_back(LoadGltfScene(p));
    // The floor's unevenness is the scene's own geometry, so every caster sees the same floor.
    prepared->relief.push_back(ApplyFloorRelief(&prepared->scenes.back(), recipe.floor_relief, p));
  }
  for (std::size_t i = 0; i < recipe.shots.size(); ++i) {
    const RecipeShot& r = recipe.shots[i];
    Shot shot;
    const auto at = std::lower_bound(unique.begin(), unique.end(), paths[i]) - unique.begin();
    shot.scene = &prepared->scenes[static_cast<std::size_t>(at)];
    shot.scene_path = r.scene;
    shot.rig = r.rig;
    shot.rig.rgb.intrinsics = ScaledIntrinsics(r.rig.rgb.intrinsics, options.scale);
    CheckAt(shot.rig.rgb, r.scene + ": rgb_camera at scale " + std::to_string(options.scale));
    shot.trajectory = r.trajectory;
    shot.frames = options.max_frames > 0 ? ShotFrames(r, options.max_frames) : r.frames;
    shot.floor_relief = recipe.floor_relief;
    shot.floor_relief_stats = prepared->relief[static_cast<std::size_t>(at)];
    prepared->shots.push_back(shot);
  }
  return prepared;
}

MakeSummary MakeDataset(const Recipe& recipe, const MakeOptions& options, const std::string& folder,
                        const std::function<void(int, int)>& progress) {
  const std::unique_ptr<PreparedRecipe> prepared = PrepareRecipe(recipe, options);
  const RenderJob& job = prepared->job;
  const std::vector<Shot>& shots = prepared->shots;
  MakeSummary summary;
  summary.shots = static_cast<int>(shots.size());
  summary.frames = RenderSequence(shots, job, folder, progress);
  if (recipe.ground_only) {
    const Scene ground = GroundOnlyScene(shots[0].scene->floor_y);
    Shot reference;
    reference.scene = &ground;
    reference.scene_path = "ground only (floorbench)";
    reference.rig = shots[0].rig;
    const fs::path sub = fs::path(folder) / "ground_only";
    fs::create_directories(sub);
    // Its own noise: A1 must not be calibrated on the very noise of frame 0 it is scored on.
    RenderJob reference_job = job;
    reference_job.seed = job.seed ^ 0xA1A1A1A1u;
    RenderSequence({reference}, reference_job, sub.string());
    summary.ground_only = true;
  }
  return summary;
}

}  // namespace floorbench::sim
