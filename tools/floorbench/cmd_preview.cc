// floorbench preview: one frame of a scene as a picture (RGB, sensor depth, exact labels).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/depth_io.h"
#include "core/image_io.h"
#include "core/overlay.h"
#include "core/types.h"
#include "sim/gltf_loader.h"
#include "sim/raycaster.h"
#include "sim/rgb_camera.h"
#include "sim/sensor_model.h"
#include "sim/trajectory.h"
#include "tools/floorbench/cli_options.h"
#include "tools/floorbench/commands.h"

namespace floorbench::cli {
namespace {

struct PreviewArgs {
  std::string scene, sensor = "kinect", out;
  RigFlags rig;
  double x = 0, z = 0, yaw = 0;
};

// A caption strip above a panel.
cv::Mat3b CaptionedPanel(const cv::Mat3b& panel, const std::string& text) {
  constexpr int kStrip = 26;
  cv::Mat3b out(panel.rows + kStrip, panel.cols, cv::Vec3b(32, 32, 32));
  panel.copyTo(out.rowRange(kStrip, out.rows));
  cv::putText(out, text, {8, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(235, 235, 235), 1,
              cv::LINE_AA);
  return out;
}

std::string Format(const char* pattern, double a, double b) {
  char text[96];
  std::snprintf(text, sizeof text, pattern, a, b);
  return text;
}

int RunPreview(const PreviewArgs& args) {
  if (ImageFormatOf(args.out).value_or(ImageFormat::kExr) == ImageFormat::kExr) {
    throw InputError(args.out + ": not a picture's file name (.png, .jpg)");
  }
  const sim::Rig rig = args.rig.Resolve();
  const sim::DepthSensorModel sensor = sim::ReadSensorModel(args.sensor);
  const sim::Scene scene = sim::LoadGltfScene(args.scene);
  sim::Trajectory one;
  one.robot = {{args.x, args.z, args.yaw}};
  sim::FramePose pose = sim::PlanFrames(rig, one, 1).front();
  pose.camera.height_m += scene.floor_y;
  const Eigen::Isometry3d world_from_camera = pose.camera.WorldFromCamera();
  const CameraIntrinsics k = KinectV1DepthIntrinsics();
  const sim::RayCaster caster(scene);
  const sim::CastResult exact = caster.Cast(k, world_from_camera, sensor.Cast());
  const DepthImage sensed = sim::ApplySensorModel(exact, sensor, k, 1);
  const cv::Mat3f radiance = sim::RenderRadiance(
      caster, rig.rgb, world_from_camera * rig.rgb.DepthFromRgb(), scene.lights);
  cv::Mat3b rgb =
      sim::ExposeRgb(radiance, sim::FrameExposure(rig.rgb, radiance), rig.rgb.noise_sigma, 1);
  cv::resize(rgb, rgb, cv::Size(k.width, k.height), 0, 0, cv::INTER_AREA);
  const double far = std::max(sensor.max_range_m < 100 ? sensor.max_range_m : 0.0, 0.0);
  cv::Mat3b panels;
  cv::hconcat(
      std::vector<cv::Mat>{
          CaptionedPanel(rgb, Format("RGB (f %.0f, %.1f cm right)", rig.rgb.intrinsics.fx,
                                     100 * rig.rgb.offset_in_depth_m.x())),
          CaptionedPanel(ColorizeDepth(sensed, 0, far), "depth: " + sensor.name),
          CaptionedPanel(RenderOverlay(exact.depth, exact.labels),
                         "labels: ground / obstacle / drop-off")},
      panels);
  WriteImageAtomic(panels, args.out);
  std::printf(
      "wrote %s (%s from x %.2f z %.2f yaw %.1f, camera %.2f m up, pitch %.1f, roll %.1f)\n",
      args.out.c_str(), args.scene.c_str(), args.x, args.z, args.yaw, rig.height_m, rig.pitch_deg,
      rig.roll_deg);
  return 0;
}

}  // namespace

void AddPreviewCommand(CLI::App* app, CommandRunner* runner) {
  CLI::App* cmd = app->add_subcommand(
      "preview", "Render one frame of a scene as a picture: RGB, sensor depth, exact labels");
  PreviewArgs& args = runner->Add(cmd, RunPreview);
  cmd->add_option("--scene", args.scene, "glTF 2.0 scene (.gltf or .glb)")->required();
  args.rig.Add(cmd);
  cmd->add_option("--x", args.x, "Robot x on the floor (m)")->capture_default_str();
  cmd->add_option("--z", args.z, "Robot z on the floor (m)")->capture_default_str();
  cmd->add_option("--yaw", args.yaw, "Robot heading (deg; 0 faces +z)")->capture_default_str();
  AddSensorOption(cmd, &args.sensor);
  cmd->add_option("--out", args.out, "Picture to write (.png)")->required();
}

}  // namespace floorbench::cli
