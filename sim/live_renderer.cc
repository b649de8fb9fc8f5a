#include "sim/live_renderer.h"

#include <filesystem>
#include <map>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "sim/frame_render.h"

namespace floorbench::sim {

struct LiveRenderer::Impl {
  std::unique_ptr<PreparedRecipe> prepared;
  std::map<const Scene*, Casters> casters;  // one BVH per scene
  struct Planned {
    int shot = 0;
    FramePose pose;
  };
  std::vector<Planned> frames;
  std::vector<double> times;
  std::vector<double> exposure;  // per shot; 0 until its first lit frame
};

LiveRenderer::LiveRenderer(const Recipe& recipe, const MakeOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->prepared = PrepareRecipe(recipe, options);
  const std::vector<Shot>& shots = impl_->prepared->shots;
  const std::vector<std::vector<FramePose>> planned = PlanShots(shots);
  for (std::size_t k = 0; k < shots.size(); ++k) {
    Casters& built = impl_->casters[shots[k].scene];
    if (!built.sensor) built = MakeCasters(*shots[k].scene, impl_->prepared->job.render_rgb);
    for (const FramePose& pose : planned[k]) impl_->frames.push_back({static_cast<int>(k), pose});
  }
  impl_->exposure.assign(shots.size(), 0.0);
  impl_->times = FrameTimes(shots, planned);
}

LiveRenderer::~LiveRenderer() = default;

int LiveRenderer::frames() const { return static_cast<int>(impl_->frames.size()); }

double LiveRenderer::fps() const { return impl_->prepared->shots[0].trajectory.fps; }

const CameraIntrinsics& LiveRenderer::depth_intrinsics() const {
  return impl_->prepared->job.depth_intrinsics;
}

std::optional<CameraIntrinsics> LiveRenderer::rgb_intrinsics() const {
  if (!impl_->prepared->job.render_rgb) return std::nullopt;
  return impl_->prepared->shots[0].rig.rgb.intrinsics;
}

LiveFrame LiveRenderer::Render(int i) {
  if (i < 0 || i >= frames())
    throw std::out_of_range("LiveRenderer::Render: no frame " + std::to_string(i));
  const Impl::Planned& planned = impl_->frames[static_cast<std::size_t>(i)];
  const Shot& shot = impl_->prepared->shots[static_cast<std::size_t>(planned.shot)];
  const RenderJob& job = impl_->prepared->job;
  const Casters& casters = impl_->casters.at(shot.scene);
  LiveFrame frame;
  frame.index = i;
  frame.time_s = impl_->times[static_cast<std::size_t>(i)];
  frame.world_from_camera = planned.pose.camera.WorldFromCamera();
  const CastResult exact =
      casters.sensor->Cast(job.depth_intrinsics, frame.world_from_camera, job.sensor.Cast());
  frame.depth = SensedDepth(exact, job, i);
  frame.exact_depth = exact.depth;
  frame.labels = exact.labels;
  if (job.render_rgb) {
    cv::Mat image = RenderRgbImage(casters, shot, job, planned.pose, i,
                                   &impl_->exposure[static_cast<std::size_t>(planned.shot)]);
    if (image.channels() == 1) cv::cvtColor(image, image, cv::COLOR_GRAY2BGR);
    frame.rgb = image;
  }
  return frame;
}

Recipe LiveRecipe(const std::string& name_or_path, const std::string& scenes_dir) {
  namespace fs = std::filesystem;
  const fs::path as_path(name_or_path);
  const std::string extension = as_path.extension().string();
  const bool scene_file = extension == ".glb" || extension == ".gltf";
  const bool bundled_scene = !scene_file && as_path.parent_path().empty() &&
                             PathExists(fs::path(scenes_dir) / (name_or_path + ".glb"));
  if (!scene_file && !bundled_scene) return ReadRecipe(RecipePath(name_or_path, scenes_dir));
  Recipe recipe;
  recipe.name = as_path.stem().string();
  recipe.description = "live: " + name_or_path + ", driving straight ahead";
  recipe.ground_only = false;
  RecipeShot shot;
  // A scene file resolves from where the user is; a bundled name from scenes_dir.
  shot.scene = scene_file ? fs::absolute(as_path).string() : name_or_path;
  shot.trajectory.fps = 30;
  constexpr double kSpeedMps = 0.3;
  constexpr int kFrames = 300;
  shot.trajectory.robot = DriveWaypoints({{0, 0}, {0, kSpeedMps * kFrames / 30.0}}, kSpeedMps, 30);
  shot.frames = kFrames;
  recipe.shots.push_back(shot);
  recipe.folder = scenes_dir;
  return recipe;
}

}  // namespace floorbench::sim
