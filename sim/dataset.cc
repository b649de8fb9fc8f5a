#include "sim/dataset.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <future>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/depth_io.h"
#include "core/plane_detector.h"
#include "core/sequence.h"
#include "sim/frame_render.h"
#include "sim/json_fields.h"
#include "sim/raycaster.h"
#include "sim/rgb_camera.h"

namespace floorbench::sim {
namespace {

using Json = nlohmann::json;

Json SensorJson(const DepthSensorModel& m) {
  Json sensor = {{"name", m.name},
                 {"baseline_m", m.baseline_m},
                 {"min_range_m", m.min_range_m},
                 {"max_range_m", m.max_range_m},
                 {"sigma_disparity_px", m.sigma_disparity_px},
                 {"disparity_subpixel", m.disparity_subpixel},
                 {"lateral_jitter_px", m.lateral_jitter_px},
                 {"speckle_dropout", m.speckle_dropout},
                 {"max_incidence_deg", m.max_incidence_deg},
                 {"projector_shadows", m.projector_shadows},
                 {"validity_window_px", m.validity_window_px},
                 {"validity_fraction", m.validity_fraction}};
  // Only a distorted sensor says so: undistorted datasets stay byte for byte what they were.
  if (m.Distorted()) {
    sensor["distortion"] = m.distortion;
    sensor["distortion_scale"] = m.distortion_scale;
    sensor["distortion_alpha0"] = m.distortion_alpha0;
    sensor["distortion_alpha1"] = m.distortion_alpha1;
  }
  return sensor;
}

Json MatrixJson(const Eigen::Isometry3d& transform) {
  Json matrix = Json::array();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) matrix.push_back(transform.matrix()(r, c));
  }
  return matrix;
}

// Label values and their names, as the label images hold them.
Json LabelsJson() {
  Json legend = Json::object();
  for (const Label label : {Label::kInvalid, Label::kGround, Label::kObstacle, Label::kDropOff}) {
    legend[std::to_string(ToByte(label))] = std::string(LabelName(label));
  }
  return legend;
}

Json RigJson(const Rig& rig) {
  return {{"height_m", rig.height_m},
          {"pitch_deg", rig.pitch_deg},
          {"roll_deg", rig.roll_deg},
          {"yaw_offset_deg", rig.yaw_offset_deg}};
}

Json FrameJson(int i, int shot, double time_s, const FramePose& f, const Shot& s,
               const RenderJob& job) {
  const Eigen::Isometry3d world_from_camera = f.camera.WorldFromCamera();
  // The floor in the camera frame: n . p = -h, n the world's up seen from the camera.
  const double h = world_from_camera.translation().y() - s.scene->floor_y;
  const GroundPlane plane = GroundPlane::FromPose(h, f.pitch_deg, f.roll_deg, job.depth_intrinsics);
  Json frame = {
      {"index", i},
      {"shot", shot},
      {"time_s", time_s},
      {"robot", {{"x_m", f.robot.x_m}, {"z_m", f.robot.z_m}, {"yaw_deg", f.robot.yaw_deg}}},
      {"pitch_deg", f.pitch_deg},
      {"roll_deg", f.roll_deg},
      {"world_from_camera", MatrixJson(world_from_camera)},
      {"ground_plane_in_camera",
       {{"up", {plane.up_in_camera.x(), plane.up_in_camera.y(), plane.up_in_camera.z()}},
        {"height_m", h},
        {"inverse_depth", {plane.alpha, plane.beta, plane.gamma}}}}};
  if (job.render_rgb) {
    frame["world_from_rgb"] = MatrixJson(world_from_camera * s.rig.rgb.DepthFromRgb());
  }
  return frame;
}

// One frame's files, rendered: each image and where it goes.
using FrameFiles = std::vector<std::pair<cv::Mat, std::string>>;

// Colour frame i and the RGB camera's exact truth (one ray per pixel centre, no sensor model).
void RenderRgbFrame(const Casters& casters, const Shot& s, const RenderJob& job, const FramePose& f,
                    int i, const std::string& folder, double* exposure, FrameFiles* files) {
  namespace fs = std::filesystem;
  files->emplace_back(RenderRgbImage(casters, s, job, f, i, exposure),
                      (fs::path(folder) / "rgb" / FrameFileName(i)).string());
  const Eigen::Isometry3d world_from_rgb = f.camera.WorldFromCamera() * s.rig.rgb.DepthFromRgb();
  const CastResult truth = casters.truth().Cast(s.rig.rgb.intrinsics, world_from_rgb);
  files->emplace_back(truth.depth,
                      (fs::path(folder) / "rgb_depth_gt" / FrameFileName(i, "exr")).string());
  files->emplace_back(truth.labels, (fs::path(folder) / "rgb_labels" / FrameFileName(i)).string());
}

// Writes each frame's files on a thread of its own while the next frame renders (encoding PNG and
// EXR is a third of a frame's work); at most two frames wait. Errors surface at the next Add or
// at Finish.
class FrameWriter {
 public:
  void Add(FrameFiles files) {
    if (pending_.size() >= 2) Next();
    pending_.push_back(std::async(std::launch::async, [files = std::move(files)] {
      for (const auto& [image, path] : files) WriteImageAtomic(image, path);
    }));
  }
  void Finish() {
    while (!pending_.empty()) Next();
  }
  ~FrameWriter() {  // after an error elsewhere: let the writes end, report nothing more
    for (auto& f : pending_) f.wait();
  }

 private:
  void Next() {
    std::future<void> f = std::move(pending_.front());
    pending_.pop_front();
    f.get();
  }
  std::deque<std::future<void>> pending_;
};

Json ShotJson(const Shot& s, int first_frame, int frames, double exposure, const RenderJob& job) {
  Json shot = {{"scene", s.scene_path},
               {"floor_y", s.scene->floor_y},
               {"rig", RigJson(s.rig)},
               {"first_frame", first_frame},
               {"frames", frames}};
  if (s.floor_relief.enabled()) {
    // The truth's ground plane stays the nominal floor; this says how far the floor departs.
    const FloorReliefOptions& r = s.floor_relief;
    shot["floor_relief"] = {{"rms_m", r.rms_m},
                            {"wavelength_m", r.wavelength_m},
                            {"seed", r.seed},
                            {"cell_m", r.cell_m},
                            {"edge_taper_m", r.edge_taper_m},
                            {"applied_rms_m", s.floor_relief_stats.rms_m},
                            {"max_abs_m", s.floor_relief_stats.max_abs_m}};
  }
  if (job.render_rgb) {
    Json camera = RgbCameraJson(s.rig.rgb);
    camera["grey"] = job.rgb_grey;
    camera["exposure_used"] = exposure;
    camera["depth_from_rgb"] = MatrixJson(s.rig.rgb.DepthFromRgb());
    camera["lights"] = s.scene->lights.empty() ? "default" : "scene";
    shot["rgb_camera"] = camera;
  }
  return shot;
}

}  // namespace

Casters MakeCasters(const Scene& scene, bool rgb) {
  Casters c;
  c.sensor = std::make_unique<RayCaster>(scene);
  const bool any = std::any_of(scene.materials.begin(), scene.materials.end(),
                               [](const Material& m) { return m.no_return; });
  if (rgb && any) {
    c.visible = std::make_unique<Scene>(scene);
    for (Material& m : c.visible->materials) m.no_return = false;
    c.visible_caster = std::make_unique<RayCaster>(*c.visible);
  }
  return c;
}

std::vector<std::vector<FramePose>> PlanShots(const std::vector<Shot>& shots) {
  std::vector<std::vector<FramePose>> planned;
  for (const Shot& s : shots) {
    if (s.scene == nullptr) throw std::invalid_argument("RenderSequence: a shot without a scene");
    CheckAt(s.rig, s.scene_path.empty() ? "rig" : s.scene_path + ": rig");
    std::vector<FramePose> poses = PlanFrames(s.rig, s.trajectory, s.frames);
    for (FramePose& f : poses) f.camera.height_m += s.scene->floor_y;
    planned.push_back(std::move(poses));
  }
  return planned;
}

std::vector<double> FrameTimes(const std::vector<Shot>& shots,
                               const std::vector<std::vector<FramePose>>& planned) {
  std::vector<double> times;
  double start = 0;
  for (std::size_t k = 0; k < shots.size(); ++k) {
    const double step = 1.0 / shots[k].trajectory.fps;
    for (std::size_t j = 0; j < planned[k].size(); ++j) times.push_back(start + j * step);
    start += planned[k].size() * step;
  }
  return times;
}

DepthImage SensedDepth(const CastResult& exact, const RenderJob& job, int i) {
  // One seed per frame, derived from the job's: frames can be re-rendered alone.
  return ApplySensorModel(exact, job.sensor, job.depth_intrinsics, job.seed * 1000003u + i);
}

cv::Mat RenderRgbImage(const Casters& casters, const Shot& s, const RenderJob& job,
                       const FramePose& f, int i, double* exposure) {
  const RgbCamera& camera = s.rig.rgb;
  const Eigen::Isometry3d world_from_rgb = f.camera.WorldFromCamera() * camera.DepthFromRgb();
  const cv::Mat3f radiance =
      RenderRadiance(*casters.sensor, camera, world_from_rgb, s.scene->lights);
  const double used = FrameExposure(camera, radiance, exposure);
  cv::Mat image =
      ExposeRgb(radiance, used, camera.noise_sigma, (job.seed * 1000003u + i) ^ 0x5bd1e995u);
  // Grey is the colour frame's own grey, so a grey dataset is its colour twin read as grey.
  if (job.rgb_grey) cv::cvtColor(image, image, cv::COLOR_BGR2GRAY);
  return image;
}

int RenderSequence(const std::vector<Shot>& shots, const RenderJob& job, const std::string& folder,
                   const std::function<void(int, int)>& progress) {
  CheckAt(job.depth_intrinsics, "depth intrinsics");
  job.sensor.Check();
  CheckDistortionFits(job.sensor, job.depth_intrinsics);
  if (shots.empty()) throw std::invalid_argument("RenderSequence: no shots");
  const std::vector<std::vector<FramePose>> planned = PlanShots(shots);
  const std::vector<double> times = FrameTimes(shots, planned);
  int total = 0;
  for (const auto& poses : planned) total += static_cast<int>(poses.size());
  namespace fs = std::filesystem;
  for (const char* sub : {"depth", "depth_gt", "labels"})
    fs::create_directories(fs::path(folder) / sub);
  if (job.render_rgb) {
    for (const char* sub : {"rgb", "rgb_depth_gt", "rgb_labels"})
      fs::create_directories(fs::path(folder) / sub);
  }
  Json frames = Json::array(), shot_list = Json::array();
  int i = 0;
  // One BVH per scene, however many shots share it.
  std::map<const Scene*, Casters> casters;
  FrameWriter writer;
  for (std::size_t k = 0; k < shots.size(); ++k) {
    const Shot& s = shots[k];
    Casters& built = casters[s.scene];
    if (!built.sensor) built = MakeCasters(*s.scene, job.render_rgb);
    const RayCaster& caster = *built.sensor;
    double exposure = 0;
    const int first = i;
    for (const FramePose& f : planned[k]) {
      const CastResult exact =
          caster.Cast(job.depth_intrinsics, f.camera.WorldFromCamera(), job.sensor.Cast());
      FrameFiles files;
      files.emplace_back(DepthToCounts(SensedDepth(exact, job, i)),
                         (fs::path(folder) / "depth" / FrameFileName(i)).string());
      files.emplace_back(exact.depth,
                         (fs::path(folder) / "depth_gt" / FrameFileName(i, "exr")).string());
      files.emplace_back(exact.labels, (fs::path(folder) / "labels" / FrameFileName(i)).string());
      if (job.render_rgb) RenderRgbFrame(built, s, job, f, i, folder, &exposure, &files);
      writer.Add(std::move(files));
      frames.push_back(FrameJson(i, static_cast<int>(k), times[i], f, s, job));
      ++i;
      if (progress) progress(i, total);
    }
    shot_list.push_back(ShotJson(s, first, i - first, exposure, job));
  }
  writer.Finish();
  // Shot 0's scene, rig and camera at the top level: most datasets have one shot.
  Json sequence = {{"format", kSequenceFormat},
                   {"scene", shots[0].scene_path},
                   {"seed", job.seed},
                   {"depth_camera", IntrinsicsJson(job.depth_intrinsics)},
                   {"rig", shot_list[0]["rig"]},
                   {"sensor", SensorJson(job.sensor)},
                   {"floor_y", shots[0].scene->floor_y},
                   {"labels", LabelsJson()},
                   {"shots", shot_list},
                   {"frames", frames}};
  if (job.render_rgb) {
    sequence["rgb_camera"] = shot_list[0]["rgb_camera"];
    sequence["rgb_truth"] = true;  // rgb_labels/ and rgb_depth_gt/ are there
    // For the monocular commands' --intrinsics.
    WriteIntrinsics(shots[0].rig.rgb.intrinsics,
                    (fs::path(folder) / "rgb_intrinsics.yaml").string());
  }
  WriteTextAtomic(sequence.dump(2) + "\n", (fs::path(folder) / "sequence.json").string());
  return total;
}

}  // namespace floorbench::sim
