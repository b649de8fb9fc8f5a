#include "sim/dataset.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/depth_io.h"
#include "core/plane_detector.h"
#include "sim/raycaster.h"
#include "sim/rgb_camera.h"

namespace floorbench::sim {
namespace {

using Json = nlohmann::json;

std::string FrameName(int i, const char* extension) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d.%s", i, extension);
  return name;
}

Json IntrinsicsJson(const CameraIntrinsics& k) {
  return {{"fx", k.fx}, {"fy", k.fy},       {"cx", k.cx},
          {"cy", k.cy}, {"width", k.width}, {"height", k.height}};
}

Json SensorJson(const DepthSensorModel& m) {
  return {{"name", m.name},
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
}

Json MatrixJson(const Eigen::Isometry3d& transform) {
  Json matrix = Json::array();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) matrix.push_back(transform.matrix()(r, c));
  }
  return matrix;
}

Json FrameJson(int i, const FramePose& f, double floor_y, const RenderJob& job) {
  const Eigen::Isometry3d world_from_camera = f.camera.WorldFromCamera();
  const CameraIntrinsics& k = job.depth_intrinsics;
  // The floor in the camera frame: n . p = -h, n the world's up seen from the camera.
  const double h = world_from_camera.translation().y() - floor_y;
  const GroundPlane plane = GroundPlane::FromPose(h, f.pitch_deg, f.roll_deg, k);
  Json frame = {
      {"index", i},
      {"robot", {{"x_m", f.robot.x_m}, {"z_m", f.robot.z_m}, {"yaw_deg", f.robot.yaw_deg}}},
      {"pitch_deg", f.pitch_deg},
      {"roll_deg", f.roll_deg},
      {"world_from_camera", MatrixJson(world_from_camera)},
      {"ground_plane_in_camera",
       {{"up", {plane.up_in_camera.x(), plane.up_in_camera.y(), plane.up_in_camera.z()}},
        {"height_m", h},
        {"inverse_depth", {plane.alpha, plane.beta, plane.gamma}}}}};
  if (job.render_rgb) {
    frame["world_from_rgb"] = MatrixJson(world_from_camera * job.rig.rgb.DepthFromRgb());
  }
  return frame;
}

// Colour frame i; the first frame fixes an automatic exposure for the whole sequence.
void WriteRgbFrame(const RayCaster& caster, const Scene& scene, const RenderJob& job,
                   const FramePose& f, int i, const std::string& path, double* exposure) {
  const RgbCamera& camera = job.rig.rgb;
  const Eigen::Isometry3d world_from_rgb = f.camera.WorldFromCamera() * camera.DepthFromRgb();
  const cv::Mat3f radiance = RenderRadiance(caster, camera, world_from_rgb, scene.lights);
  if (*exposure == 0) *exposure = camera.exposure > 0 ? camera.exposure : AutoExposure(radiance);
  WriteImageAtomic(
      ExposeRgb(radiance, *exposure, camera.noise_sigma, (job.seed * 1000003u + i) ^ 0x5bd1e995u),
      path);
}

}  // namespace

int RenderSequence(const Scene& scene, const RenderJob& job, const std::string& folder,
                   const std::function<void(int, int)>& progress) {
  job.depth_intrinsics.Check("depth intrinsics");
  job.sensor.Check();
  ::setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0);  // OpenCV writes EXR only when asked to
  const std::vector<FramePose> poses = PlanFrames(job.rig, job.trajectory, job.frames);
  const RayCaster caster(scene);
  namespace fs = std::filesystem;
  for (const char* sub : {"depth", "depth_gt", "labels"})
    fs::create_directories(fs::path(folder) / sub);
  if (job.render_rgb) fs::create_directories(fs::path(folder) / "rgb");
  double exposure = 0;
  Json frames = Json::array();
  const int total = static_cast<int>(poses.size());
  for (int i = 0; i < total; ++i) {
    const FramePose& f = poses[i];
    const CastResult exact =
        caster.Cast(job.depth_intrinsics, f.camera.WorldFromCamera(), job.sensor.Cast());
    // One seed per frame, derived from the job's: frames can be re-rendered alone.
    const DepthImage sensed =
        ApplySensorModel(exact, job.sensor, job.depth_intrinsics, job.seed * 1000003u + i);
    WriteDepthPng(sensed, (fs::path(folder) / "depth" / FrameName(i, "png")).string());
    WriteImageAtomic(exact.depth, (fs::path(folder) / "depth_gt" / FrameName(i, "exr")).string());
    WriteImageAtomic(exact.labels, (fs::path(folder) / "labels" / FrameName(i, "png")).string());
    if (job.render_rgb) {
      WriteRgbFrame(caster, scene, job, f, i,
                    (fs::path(folder) / "rgb" / FrameName(i, "png")).string(), &exposure);
    }
    frames.push_back(FrameJson(i, f, scene.floor_y, job));
    if (progress) progress(i + 1, total);
  }
  Json sequence = {
      {"format", "floorbench-sequence/1"},
      {"scene", job.scene_path},
      {"seed", job.seed},
      {"depth_camera", IntrinsicsJson(job.depth_intrinsics)},
      {"rig",
       {{"height_m", job.rig.height_m},
        {"pitch_deg", job.rig.pitch_deg},
        {"roll_deg", job.rig.roll_deg},
        {"yaw_offset_deg", job.rig.yaw_offset_deg}}},
      {"sensor", SensorJson(job.sensor)},
      {"floor_y", scene.floor_y},
      {"labels", {{"0", "no surface"}, {"1", "ground"}, {"2", "obstacle"}, {"3", "drop-off"}}},
      {"frames", frames}};
  if (job.render_rgb) {
    Json rgb = RgbCameraJson(job.rig.rgb);
    rgb["exposure_used"] = exposure;
    rgb["depth_from_rgb"] = MatrixJson(job.rig.rgb.DepthFromRgb());
    rgb["lights"] = scene.lights.empty() ? "default" : "scene";
    sequence["rgb_camera"] = rgb;
  }
  WriteTextAtomic(sequence.dump(2) + "\n", (fs::path(folder) / "sequence.json").string());
  return total;
}

}  // namespace floorbench::sim
