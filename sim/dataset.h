// Rendering a sequence to disk: sensor depth, exact depth, exact labels and sequence.json.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "core/camera.h"
#include "sim/scene.h"
#include "sim/sensor_model.h"
#include "sim/trajectory.h"

namespace floorbench::sim {

struct RenderJob {
  CameraIntrinsics depth_intrinsics;  // Kinect v1 depth camera by default
  Rig rig;
  Trajectory trajectory;  // empty: one frame at the origin
  int frames = 0;         // 0: the trajectory's own count
  DepthSensorModel sensor = DepthSensorModel::Kinect();
  std::uint32_t seed = 1;
  std::string scene_path;  // recorded in sequence.json
  bool render_rgb = true;  // the rig's RGB camera into DIR/rgb
};

// Writes DIR/sequence.json, DIR/depth/NNNNNN.png (uint16 mm, 0 = invalid), DIR/depth_gt/NNNNNN.exr
// (float32 metres, exact, 0 where no surface), DIR/labels/NNNNNN.png and, with render_rgb,
// DIR/rgb/NNNNNN.png (8-bit colour from the rig's RGB camera) into `folder`, which must exist.
// `progress` is called after each frame with the number done. Returns the frame count.
int RenderSequence(const Scene& scene, const RenderJob& job, const std::string& folder,
                   const std::function<void(int done, int total)>& progress = {});

}  // namespace floorbench::sim
