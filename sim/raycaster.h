// The Embree 3 ray caster behind every rendered frame. All Embree calls live in raycaster.cc, so
// a move to Embree 4 (new context API) touches one file.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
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

// Shaded camera samples, one array per field, so that neighbours compare in vector operations:
// each sample's radiance and what tells a surface's inside from an edge (the surface it hit, that
// surface's plane, the lights that reach the point). The arrays are allocated without being
// written twice; the caster sets every element.
struct ShadedSamples {
  static constexpr std::uint32_t kNoSurface = 0xFFFFFFFFu;
  explicit ShadedSamples(std::size_t n);
  std::size_t size = 0;
  float* radiance[3];      // linear R, G, B
  std::uint32_t* surface;  // the mesh (Embree geometry) hit, kNoSurface for none
  std::uint32_t* lit;      // bit l: light l (of the first 32) reaches the point
  float* normal[3];        // unit, towards the camera
  float* plane_m;          // normal . point: with the normal, the hit's plane
  float* depth_m;          // z-depth of the hit
  float* texels;           // the footprint's side in texels of the surface's texture (0: none)

 private:
  std::unique_ptr<std::byte[]> storage_;  // every field's array, in one allocation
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

  // Every pixel's sample, row-major (width x height): Shade's rays (one per pixel centre) with each
  // sample's texture filtered over footprint_px pixels (0: point-sampled, exactly Shade).
  ShadedSamples ShadeSamples(const CameraIntrinsics& intrinsics,
                             const Eigen::Isometry3d& world_from_camera,
                             const std::vector<Light>& lights, float footprint_px,
                             const ShadeOptions& options = {}) const;
  // Shades the camera rays through image points (x, y), in pixels of `intrinsics` (pixel centres
  // at whole numbers), in packets of the points' order, in parallel. Each sample's texture is
  // filtered over a patch footprint_px pixels wide (mip-mapped; 0 point-samples as Shade does).
  // Radiance only: what supersampling averages.
  std::vector<cv::Vec3f> ShadePoints(const CameraIntrinsics& intrinsics,
                                     const Eigen::Isometry3d& world_from_camera,
                                     const std::vector<Light>& lights,
                                     const std::vector<Eigen::Vector2f>& points, float footprint_px,
                                     const ShadeOptions& options = {}) const;

  int PacketWidth() const { return packet_width_; }
  const Scene& scene() const { return scene_; }

 private:
  struct Impl;
  template <int N>
  void CastTile(const CameraIntrinsics& k, const Eigen::Isometry3d& world_from_camera,
                const CastOptions& options, int x0, int y0, int x1, int y1, CastResult* out) const;
  struct ShadeJob;
  struct Lanes;
  ShadeJob MakeJob(const CameraIntrinsics& k, const Eigen::Isometry3d& world_from_camera,
                   const std::vector<Light>& lights, float footprint_px,
                   const ShadeOptions& options) const;
  template <int N>
  void ShadePacket(const ShadeJob& job, const float* xs, const float* ys, int count,
                   Lanes* out) const;
  // One packet of this caster's width (count <= PacketWidth()).
  void ShadeLanes(const ShadeJob& job, const float* xs, const float* ys, int count,
                  Lanes* out) const;
  // Every pixel's sample: store(lanes, lane, n, index) takes lanes [lane, lane + n) of a packet
  // as the pixels from row-major index `index` on.
  template <typename Store>
  void ShadeGrid(const ShadeJob& job, const Store& store) const;
  // The radiance of samples xs, ys into out[0, count).
  void ShadeRun(const ShadeJob& job, const float* xs, const float* ys, int count,
                cv::Vec3f* out) const;
  template <typename Tile>
  void ForEachTile(const CameraIntrinsics& k, const Tile& tile) const;

  const Scene& scene_;
  std::unique_ptr<Impl> impl_;
  int packet_width_ = 4;
};

}  // namespace floorbench::sim
