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

// Lambert shading for the RGB camera.
struct ShadeOptions {
  double ambient_lux = 0.0;  // uniform irradiance reaching every surface
  bool shadows = true;       // occlusion ray to each light
  void Check() const;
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

  // Linear RGB radiance (R, G, B) of a Lambert world: albedo / pi times the irradiance of the
  // ambient term and of every light that reaches the point (hard shadows); 0 where no surface.
  cv::Mat3f Shade(const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& world_from_camera,
                  const std::vector<Light>& lights, const ShadeOptions& options = {}) const;

  int PacketWidth() const { return packet_width_; }
  const Scene& scene() const { return scene_; }

 private:
  struct Impl;
  template <int N>
  void CastTile(const CameraIntrinsics& k, const Eigen::Isometry3d& world_from_camera,
                const CastOptions& options, int x0, int y0, int x1, int y1, CastResult* out) const;
  template <int N>
  void ShadeTile(const CameraIntrinsics& k, const Eigen::Isometry3d& world_from_camera,
                 const std::vector<Light>& lights, const ShadeOptions& options, int x0, int y0,
                 int x1, int y1, cv::Mat3f* out) const;
  template <typename Tile>
  void ForEachTile(const CameraIntrinsics& k, const Tile& tile) const;

  const Scene& scene_;
  std::unique_ptr<Impl> impl_;
  int packet_width_ = 4;
};

}  // namespace floorbench::sim
