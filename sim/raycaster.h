// The Embree 3 ray caster behind every rendered frame. All Embree calls live in raycaster.cc, so
// a move to Embree 4 (new context API) touches one file.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "core/camera.h"
#include "core/types.h"
#include "sim/scene.h"

namespace floorbench::sim {

struct CastOptions {
  double min_range_m = 0.0;  // z-depth outside [min, max] gives no reading (label kept)
  double max_range_m = 1e9;
  // Projector shadows: a surface point the projector, offset along the camera's x axis, cannot
  // see returns no depth (Blensor, Bohg et al.'s render_kinect). 0 disables.
  double projector_offset_m = 0.0;
  void Check() const;
};

// Exact per-pixel result of one camera pose.
struct CastResult {
  DepthImage depth;         // z-depth (m) of the first hit, 0 where no reading
  LabelImage labels;        // label of the first hit surface, 0 where no surface
  cv::Mat1f cos_incidence;  // |cos| between the ray and the surface normal, 0 where no surface
  cv::Mat1b shadow;         // 255 where the projector cannot see the hit point
  cv::Mat1b no_return;      // 255 where the hit material returns no IR (absorbing, specular)
};

class RayCaster {
 public:
  // Builds the BVH. `scene` must outlive the caster. Throws std::invalid_argument for a mesh
  // whose labels or indices do not match its triangles, std::runtime_error when Embree fails.
  explicit RayCaster(const Scene& scene);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  // Renders every pixel of a pinhole camera; tiles run in parallel (TBB), rays in coherent
  // packets of PacketWidth().
  CastResult Cast(const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& world_from_camera,
                  const CastOptions& options = {}) const;

  int PacketWidth() const { return packet_width_; }
  const Scene& scene() const { return scene_; }

 private:
  struct Impl;
  template <int N>
  void CastTile(const CameraIntrinsics& k, const Eigen::Isometry3d& world_from_camera,
                const CastOptions& options, int x0, int y0, int x1, int y1, CastResult* out) const;

  const Scene& scene_;
  std::unique_ptr<Impl> impl_;
  int packet_width_ = 4;
};

}  // namespace floorbench::sim
