#include "sim/raycaster.h"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>

#include "sim/parallel.h"
#include "sim/shading.h"

namespace floorbench::sim {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Packet types and calls of one width, so the tile loop is written once.
template <int N>
struct Packet;
template <>
struct Packet<16> {
  using RayHit = RTCRayHit16;
  using Ray = RTCRay16;
  static constexpr int kWidth = 4, kHeight = 4;
  static void Intersect(const int* valid, RTCScene s, RTCIntersectContext* c, RayHit* r) {
    rtcIntersect16(valid, s, c, r);
  }
  static void Occluded(const int* valid, RTCScene s, RTCIntersectContext* c, Ray* r) {
    rtcOccluded16(valid, s, c, r);
  }
};
template <>
struct Packet<8> {
  using RayHit = RTCRayHit8;
  using Ray = RTCRay8;
  static constexpr int kWidth = 4, kHeight = 2;
  static void Intersect(const int* valid, RTCScene s, RTCIntersectContext* c, RayHit* r) {
    rtcIntersect8(valid, s, c, r);
  }
  static void Occluded(const int* valid, RTCScene s, RTCIntersectContext* c, Ray* r) {
    rtcOccluded8(valid, s, c, r);
  }
};
template <>
struct Packet<4> {
  using RayHit = RTCRayHit4;
  using Ray = RTCRay4;
  static constexpr int kWidth = 2, kHeight = 2;
  static void Intersect(const int* valid, RTCScene s, RTCIntersectContext* c, RayHit* r) {
    rtcIntersect4(valid, s, c, r);
  }
  static void Occluded(const int* valid, RTCScene s, RTCIntersectContext* c, Ray* r) {
    rtcOccluded4(valid, s, c, r);
  }
};

// Camera rays of one packet: lanes past the tile's edge are invalid. A camera ray with z = 1
// makes the hit distance the z-depth.
template <typename P>
void SetPrimaryRays(const CameraIntrinsics& k, const Eigen::Matrix3d& rotation,
                    const Eigen::Vector3d& origin, int bx, int by, int x1, int y1, int* valid,
                    typename P::RayHit* rh) {
  constexpr int n = P::kWidth * P::kHeight;
  for (int i = 0; i < n; ++i) {
    const int u = bx + i % P::kWidth, v = by + i / P::kWidth;
    valid[i] = (u < x1 && v < y1) ? -1 : 0;
    const Eigen::Vector3d d = rotation * k.Ray(u, v);
    rh->ray.org_x[i] = static_cast<float>(origin.x());
    rh->ray.org_y[i] = static_cast<float>(origin.y());
    rh->ray.org_z[i] = static_cast<float>(origin.z());
    rh->ray.dir_x[i] = static_cast<float>(d.x());
    rh->ray.dir_y[i] = static_cast<float>(d.y());
    rh->ray.dir_z[i] = static_cast<float>(d.z());
    rh->ray.tnear[i] = 0.f;
    rh->ray.tfar[i] = kInf;
    rh->ray.time[i] = 0.f;
    rh->ray.mask[i] = 0xFFFFFFFFu;
    rh->ray.id[i] = i;
    rh->ray.flags[i] = 0;
    rh->hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh->hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
}

// One lane of an occlusion ray packet.
template <typename Ray>
void SetRay(const Eigen::Vector3d& from, const Eigen::Vector3d& dir, float tfar, int i, Ray* r) {
  r->org_x[i] = static_cast<float>(from.x());
  r->org_y[i] = static_cast<float>(from.y());
  r->org_z[i] = static_cast<float>(from.z());
  r->dir_x[i] = static_cast<float>(dir.x());
  r->dir_y[i] = static_cast<float>(dir.y());
  r->dir_z[i] = static_cast<float>(dir.z());
  r->tnear[i] = 1e-4f;
  r->tfar[i] = tfar;
  r->time[i] = 0.f;
  r->mask[i] = 0xFFFFFFFFu;
  r->id[i] = i;
  r->flags[i] = 0;
}

// Flush-to-zero for one tile, the thread's own mode restored after, so no thread keeps it
// whatever the task scheduler does with floating-point settings.
class FlushDenormals {
 public:
  FlushDenormals() : saved_(_mm_getcsr()) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  }
  ~FlushDenormals() { _mm_setcsr(saved_); }
  FlushDenormals(const FlushDenormals&) = delete;
  FlushDenormals& operator=(const FlushDenormals&) = delete;

 private:
  unsigned saved_;
};

void OnEmbreeError(void* message, RTCError code, const char* text) {
  if (code != RTC_ERROR_NONE && message != nullptr) {
    *static_cast<std::string*>(message) = text != nullptr ? text : "unknown Embree error";
  }
}

}  // namespace

struct RayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<int> mesh_of_geometry;  // Embree geometry ID -> Scene::meshes index
  std::string error;
  // The scene's textures mip-mapped, made on first use: only filtered shading needs them.
  std::once_flag mips_once;
  std::vector<MipTexture> mips;
  std::vector<std::vector<float>> texel_density;  // per mesh, per triangle (empty: untextured)
  ~Impl() {
    if (scene != nullptr) rtcReleaseScene(scene);
    if (device != nullptr) rtcReleaseDevice(device);
  }
};

void CastOptions::Check() const {
  if (!(min_range_m >= 0)) throw OptionError("min_range_m", "must be >= 0");
  if (!(max_range_m > min_range_m)) throw OptionError("max_range_m", "must be above min_range_m");
  if (!std::isfinite(projector_offset_m)) throw OptionError("projector_offset_m", "must be finite");
}

void ShadeOptions::Check() const {
  if (!(ambient_lux >= 0) || !std::isfinite(ambient_lux)) {
    throw OptionError("ambient_lux", "must be finite and >= 0");
  }
}

RayCaster::RayCaster(const Scene& scene) : scene_(scene), impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(nullptr);
  if (impl_->device == nullptr) throw std::runtime_error("Embree: cannot create a device");
  rtcSetDeviceErrorFunction(impl_->device, OnEmbreeError, &impl_->error);
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  for (size_t m = 0; m < scene.meshes.size(); ++m) {
    const Mesh& mesh = scene.meshes[m];
    if (mesh.triangles.empty()) continue;
    const bool bad_material =
        mesh.material >= static_cast<int>(scene.materials.size()) || mesh.material < -1;
    if (mesh.labels.size() != mesh.triangles.size() || bad_material) {
      throw std::invalid_argument("RayCaster: mesh '" + mesh.name +
                                  "' needs one label per triangle and a valid material");
    }
    for (const Eigen::Vector3i& t : mesh.triangles) {
      if (t.minCoeff() < 0 || t.maxCoeff() >= static_cast<int>(mesh.vertices.size())) {
        throw std::invalid_argument("RayCaster: mesh '" + mesh.name +
                                    "' indexes past its vertices");
      }
    }
    RTCGeometry geometry = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vertices = static_cast<float*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                3 * sizeof(float), mesh.vertices.size()));
    auto* indices = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                3 * sizeof(unsigned), mesh.triangles.size()));
    if (vertices == nullptr || indices == nullptr) {
      rtcReleaseGeometry(geometry);
      throw std::runtime_error("Embree: cannot allocate geometry: " + impl_->error);
    }
    for (size_t i = 0; i < mesh.vertices.size(); ++i) {
      for (int a = 0; a < 3; ++a) vertices[3 * i + a] = mesh.vertices[i][a];
    }
    for (size_t i = 0; i < mesh.triangles.size(); ++i) {
      for (int a = 0; a < 3; ++a) indices[3 * i + a] = static_cast<unsigned>(mesh.triangles[i][a]);
    }
    rtcCommitGeometry(geometry);
    const unsigned id = rtcAttachGeometry(impl_->scene, geometry);
    rtcReleaseGeometry(geometry);
    if (impl_->mesh_of_geometry.size() <= id) impl_->mesh_of_geometry.resize(id + 1, -1);
    impl_->mesh_of_geometry[id] = static_cast<int>(m);
  }
  rtcCommitScene(impl_->scene);
  if (!impl_->error.empty()) throw std::runtime_error("Embree: " + impl_->error);
  // The widest packet this CPU runs natively (16 needs AVX-512).
  if (rtcGetDeviceProperty(impl_->device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED)) {
    packet_width_ = 16;
  } else if (rtcGetDeviceProperty(impl_->device, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED)) {
    packet_width_ = 8;
  }
}

RayCaster::~RayCaster() = default;

template <int N>
void RayCaster::CastTile(const CameraIntrinsics& k, const Eigen::Isometry3d& world_from_camera,
                         const CastOptions& options, int x0, int y0, int x1, int y1,
                         CastResult* out) const {
  using P = Packet<N>;
  // Embree's advice: denormals slow traversal and never matter for rendering.
  const FlushDenormals flush;
  const Eigen::Matrix3d rotation = world_from_camera.linear();
  const Eigen::Vector3d origin = world_from_camera.translation();
  const Eigen::Vector3d projector = origin + options.projector_offset_m * rotation.col(0);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) int valid[N];
  alignas(64) typename P::RayHit rh;
  alignas(64) typename P::Ray shadow;
  for (int by = y0; by < y1; by += P::kHeight) {
    for (int bx = x0; bx < x1; bx += P::kWidth) {
      SetPrimaryRays<P>(k, rotation, origin, bx, by, x1, y1, valid, &rh);
      P::Intersect(valid, impl_->scene, &context, &rh);
      alignas(64) int shadow_valid[N];  // Embree reads masks as aligned vectors
      for (int i = 0; i < N; ++i) {
        shadow_valid[i] = 0;
        if (valid[i] == 0 || rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) continue;
        const int u = bx + i % P::kWidth, v = by + i / P::kWidth;
        const int mesh_index = impl_->mesh_of_geometry[rh.hit.geomID[i]];
        const Mesh& mesh = scene_.meshes[mesh_index];
        const float t = rh.ray.tfar[i];
        out->labels(v, u) = ToByte(mesh.labels[rh.hit.primID[i]]);
        const Eigen::Vector3f n(rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]);
        const Eigen::Vector3f d(rh.ray.dir_x[i], rh.ray.dir_y[i], rh.ray.dir_z[i]);
        const float nn = n.norm() * d.norm();
        out->cos_incidence(v, u) = nn > 0 ? std::abs(n.dot(d)) / nn : 0.f;
        const bool no_return = mesh.material >= 0 && scene_.materials[mesh.material].no_return;
        if (no_return) out->no_return(v, u) = 255;
        if (!no_return && t >= options.min_range_m && t <= options.max_range_m) {
          out->depth(v, u) = t;
        }
        if (options.projector_offset_m != 0 && out->depth(v, u) > 0) {
          // From the projector towards the hit point, stopping just short of it.
          const Eigen::Vector3d hit = origin + static_cast<double>(t) * d.cast<double>();
          const Eigen::Vector3d to = hit - projector;
          shadow_valid[i] = -1;
          SetRay(projector, to, 1.f - 1e-4f, i, &shadow);
        }
      }
      if (options.projector_offset_m == 0) continue;
      P::Occluded(shadow_valid, impl_->scene, &context, &shadow);
      for (int i = 0; i < N; ++i) {
        // Embree marks an occluded ray by setting its tfar to -inf.
        if (shadow_valid[i] == 0 || shadow.tfar[i] >= 0.f) continue;
        const int u = bx + i % P::kWidth, v = by + i / P::kWidth;
        out->shadow(v, u) = 255;
        out->depth(v, u) = 0.f;
      }
    }
  }
}

template <typename Tile>
void RayCaster::ForEachTile(const CameraIntrinsics& k, const Tile& tile) const {
  constexpr int kTile = 16;
  const int columns = (k.width + kTile - 1) / kTile, rows = (k.height + kTile - 1) / kTile;
  ParallelFor(0, columns * rows, [&](int t) {
    const int x0 = t % columns * kTile, y0 = t / columns * kTile;
    tile(x0, y0, std::min(x0 + kTile, k.width), std::min(y0 + kTile, k.height));
  });
}

// What one call of Shade, ShadeSamples or ShadePoints shades with: the camera in float, as its rays
// are, and each light that is the same at every point (directional) sampled once.
struct RayCaster::ShadeJob {
  struct ConstantLight {
    bool constant = false;
    float to_light[3] = {0, 0, 0};
    float irradiance[3] = {0, 0, 0};
  };
  CameraIntrinsics k;
  float rotation[9];  // world_from_camera's, row-major
  float origin[3];
  float cx, cy, inv_fx, inv_fy, focal;
  const std::vector<Light>* lights = nullptr;
  ShadeOptions options;
  float footprint_px = 0;                                          // 0: textures point-sampled
  const std::vector<MipTexture>* mips = nullptr;                   // set when footprint_px > 0
  const std::vector<std::vector<float>>* texel_density = nullptr;  // likewise
  std::vector<ConstantLight> constant;
};

// One packet's samples, lane by lane: ShadedSamples' fields for at most 16 rays.
struct RayCaster::Lanes {
  alignas(64) float radiance[3][16];
  alignas(64) std::uint32_t surface[16];
  alignas(64) std::uint32_t lit[16];
  alignas(64) float normal[3][16];
  alignas(64) float plane_m[16];
  alignas(64) float depth_m[16];
  alignas(64) float texels[16];
};

ShadedSamples::ShadedSamples(std::size_t n)
    : size(n), storage_(std::make_unique_for_overwrite<std::byte[]>(11 * n * sizeof(float))) {
  static_assert(sizeof(float) == sizeof(std::uint32_t));
  std::byte* next = storage_.get();
  const auto take = [&]<typename T>(T*& field) {
    field = reinterpret_cast<T*>(next);  // a byte array provides storage for implicit objects
    next += n * sizeof(T);
  };
  for (int c = 0; c < 3; ++c) take(radiance[c]);
  take(surface);
  take(lit);
  for (int c = 0; c < 3; ++c) take(normal[c]);
  take(plane_m);
  take(depth_m);
  take(texels);
}

namespace {

// Lanes [lane, lane + n) of a packet into samples [index, index + n). Element by element: a call
// to memmove for four floats cost more than the copy.
template <typename T>
void CopyRun(const T* from, int n, T* to) {
  if (n == 4) {  // a row of a 4 x 4 packet: one vector move
    for (int i = 0; i < 4; ++i) to[i] = from[i];
  } else {
    for (int i = 0; i < n; ++i) to[i] = from[i];
  }
}

template <typename Lanes>
void CopyLanes(const Lanes& from, int lane, int n, ShadedSamples* to, std::size_t index) {
  for (int c = 0; c < 3; ++c) {
    CopyRun(from.radiance[c] + lane, n, to->radiance[c] + index);
    CopyRun(from.normal[c] + lane, n, to->normal[c] + index);
  }
  CopyRun(from.surface + lane, n, to->surface + index);
  CopyRun(from.lit + lane, n, to->lit + index);
  CopyRun(from.plane_m + lane, n, to->plane_m + index);
  CopyRun(from.depth_m + lane, n, to->depth_m + index);
  CopyRun(from.texels + lane, n, to->texels + index);
}

}  // namespace

// Lanes are structures of arrays and the per-lane arithmetic is written as loops over all N lanes,
// which compile to vector operations; only the texture lookup and non-directional lights go lane
// by lane.
template <int N>
void RayCaster::ShadePacket(const ShadeJob& job, const float* xs, const float* ys, int count,
                            Lanes* out) const {
  using P = Packet<N>;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) int valid[N];
  alignas(64) int shadow_valid[N];
  alignas(64) typename P::RayHit rh;
  alignas(64) typename P::Ray shadow;
  alignas(64) float x[N], y[N];
  for (int i = 0; i < N; ++i) {
    const int p = i < count ? i : 0;  // lanes past `count` repeat the first point, masked off
    x[i] = xs[p];
    y[i] = ys[p];
    valid[i] = i < count ? -1 : 0;
  }
  const float* r = job.rotation;
  for (int i = 0; i < N; ++i) {
    const float cu = (x[i] - job.cx) * job.inv_fx, cv = (y[i] - job.cy) * job.inv_fy;
    rh.ray.org_x[i] = job.origin[0];
    rh.ray.org_y[i] = job.origin[1];
    rh.ray.org_z[i] = job.origin[2];
    rh.ray.dir_x[i] = r[0] * cu + r[1] * cv + r[2];
    rh.ray.dir_y[i] = r[3] * cu + r[4] * cv + r[5];
    rh.ray.dir_z[i] = r[6] * cu + r[7] * cv + r[8];
    rh.ray.tnear[i] = 0.f;
    rh.ray.tfar[i] = kInf;
    rh.ray.time[i] = 0.f;
    rh.ray.mask[i] = 0xFFFFFFFFu;
    rh.ray.id[i] = static_cast<unsigned>(i);
    rh.ray.flags[i] = 0;
    rh.hit.Ng_x[i] = rh.hit.Ng_y[i] = rh.hit.Ng_z[i] = 0.f;  // misses leave them unwritten
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  P::Intersect(valid, impl_->scene, &context, &rh);
  alignas(64) float nx[N], ny[N], nz[N], px[N], py[N], pz[N], plane[N], footprint[N];
  for (int i = 0; i < N; ++i) {
    const bool hit = valid[i] != 0 && rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID;
    valid[i] = hit ? -1 : 0;
    const float dx = rh.ray.dir_x[i], dy = rh.ray.dir_y[i], dz = rh.ray.dir_z[i];
    const float gx = rh.hit.Ng_x[i], gy = rh.hit.Ng_y[i], gz = rh.hit.Ng_z[i];
    const float g2 = gx * gx + gy * gy + gz * gz;
    const float inverse = g2 > 0.f ? 1.f / std::sqrt(g2) : 0.f;
    const float scale = gx * dx + gy * dy + gz * dz > 0.f ? -inverse : inverse;  // camera's side
    nx[i] = gx * scale;
    ny[i] = gy * scale;
    nz[i] = gz * scale;
    const float t = hit ? rh.ray.tfar[i] : 0.f;
    const float hx = job.origin[0] + t * dx, hy = job.origin[1] + t * dy,
                hz = job.origin[2] + t * dz;
    // Off the surface along its normal, so occlusion rays do not hit their own triangle;
    // a few float ULPs of the position, so it holds far from the origin too.
    const float lift = 1e-4f + 5e-7f * std::max(std::max(std::abs(hx), std::abs(hy)), std::abs(hz));
    px[i] = hx + lift * nx[i];
    py[i] = hy + lift * ny[i];
    pz[i] = hz + lift * nz[i];
    plane[i] = nx[i] * hx + ny[i] * hy + nz[i] * hz;
    // The patch a sample stands for: footprint_px pixels at its depth, its long side stretched
    // by the incidence; filtered over that side, as GPUs pick a mip level.
    const float cosine = std::max(
        std::abs(nx[i] * dx + ny[i] * dy + nz[i] * dz) / std::sqrt(dx * dx + dy * dy + dz * dz),
        1e-3f);
    footprint[i] = job.footprint_px * t / (job.focal * cosine);
  }
  alignas(64) float albedo[3][N] = {}, irradiance[3][N];
  alignas(64) std::uint32_t lit[N] = {};
  for (int i = 0; i < N; ++i) {
    out->surface[i] = valid[i] != 0 ? rh.hit.geomID[i] : ShadedSamples::kNoSurface;
    out->normal[0][i] = valid[i] != 0 ? nx[i] : 0.f;
    out->normal[1][i] = valid[i] != 0 ? ny[i] : 0.f;
    out->normal[2][i] = valid[i] != 0 ? nz[i] : 0.f;
    out->plane_m[i] = valid[i] != 0 ? plane[i] : 0.f;
    out->depth_m[i] = valid[i] != 0 ? rh.ray.tfar[i] : 0.f;
    out->texels[i] = 0.f;
  }
  for (int i = 0; i < count; ++i) {
    if (valid[i] == 0) continue;
    const int m = impl_->mesh_of_geometry[rh.hit.geomID[i]];
    const auto triangle = static_cast<int>(rh.hit.primID[i]);
    const std::vector<float>* density =
        job.texel_density != nullptr ? &(*job.texel_density)[m] : nullptr;
    const Eigen::Vector3f a = SurfaceAlbedo(
        scene_, scene_.meshes[m], triangle, rh.hit.u[i], rh.hit.v[i], job.mips, footprint[i],
        &out->texels[i], density != nullptr && !density->empty() ? (*density)[triangle] : -1.f);
    for (int c = 0; c < 3; ++c) albedo[c][i] = a[c];
  }
  const auto ambient = static_cast<float>(job.options.ambient_lux);
  for (int c = 0; c < 3; ++c) std::fill_n(irradiance[c], N, ambient);
  const std::vector<Light>& lights = *job.lights;
  for (std::size_t l = 0; l < lights.size(); ++l) {
    alignas(64) float lx[N], ly[N], lz[N], far[N], e[3][N];
    const ShadeJob::ConstantLight& constant = job.constant[l];
    for (int i = 0; i < N; ++i) {
      if (constant.constant || valid[i] == 0) {
        lx[i] = constant.to_light[0], ly[i] = constant.to_light[1], lz[i] = constant.to_light[2];
        for (int c = 0; c < 3; ++c) e[c][i] = constant.irradiance[c];
        far[i] = kInf;
        continue;
      }
      const LightSample s = SampleLight(lights[l], Eigen::Vector3d(px[i], py[i], pz[i]));
      lx[i] = static_cast<float>(s.to_light.x());
      ly[i] = static_cast<float>(s.to_light.y());
      lz[i] = static_cast<float>(s.to_light.z());
      for (int c = 0; c < 3; ++c) e[c][i] = static_cast<float>(s.irradiance[c]);
      far[i] = std::isinf(s.distance_m) ? kInf : static_cast<float>(s.distance_m) * (1.f - 1e-5f);
    }
    int rays = 0;
    for (int i = 0; i < N; ++i) {
      // Branch-free, with & for &&, so that the loop is one vector pass.
      const float cosine = nx[i] * lx[i] + ny[i] * ly[i] + nz[i] * lz[i];
      const float facing = cosine > 0.f ? cosine : 0.f;
      for (int c = 0; c < 3; ++c) e[c][i] *= facing;
      const float rg = e[0][i] > e[1][i] ? e[0][i] : e[1][i];
      const float brightest = rg > e[2][i] ? rg : e[2][i];
      const int reaches = (valid[i] != 0) & (cosine > 0.f) & (brightest > 0.f);
      shadow_valid[i] = -reaches;
      rays += reaches;
      shadow.org_x[i] = px[i];
      shadow.org_y[i] = py[i];
      shadow.org_z[i] = pz[i];
      shadow.dir_x[i] = lx[i];
      shadow.dir_y[i] = ly[i];
      shadow.dir_z[i] = lz[i];
      shadow.tnear[i] = 1e-4f;
      shadow.tfar[i] = far[i];
      shadow.time[i] = 0.f;
      shadow.mask[i] = 0xFFFFFFFFu;
      shadow.id[i] = static_cast<unsigned>(i);
      shadow.flags[i] = 0;
    }
    if (rays == 0) continue;
    if (job.options.shadows) P::Occluded(shadow_valid, impl_->scene, &context, &shadow);
    const std::uint32_t bit = l < 32 ? 1u << l : 0u;
    const int shadows = job.options.shadows ? 1 : 0;
    for (int i = 0; i < N; ++i) {
      // Embree marks an occluded ray by setting its tfar to -inf.
      const int reached = (shadow_valid[i] != 0) & !(shadows & (shadow.tfar[i] < 0.f));
      for (int c = 0; c < 3; ++c) irradiance[c][i] += reached ? e[c][i] : 0.f;
      lit[i] |= reached ? bit : 0u;
    }
  }
  for (int i = 0; i < N; ++i) {
    for (int c = 0; c < 3; ++c) {
      out->radiance[c][i] =
          valid[i] != 0 ? albedo[c][i] * irradiance[c][i] / std::numbers::pi_v<float> : 0.f;
    }
    out->lit[i] = valid[i] != 0 ? lit[i] : 0u;
  }
}

void RayCaster::ShadeLanes(const ShadeJob& job, const float* xs, const float* ys, int count,
                           Lanes* out) const {
  if (packet_width_ == 16) {
    ShadePacket<16>(job, xs, ys, count, out);
  } else if (packet_width_ == 8) {
    ShadePacket<8>(job, xs, ys, count, out);
  } else {
    ShadePacket<4>(job, xs, ys, count, out);
  }
}

void RayCaster::ShadeRun(const ShadeJob& job, const float* xs, const float* ys, int count,
                         cv::Vec3f* out) const {
  const int n = packet_width_;
  Lanes lanes;
  for (int i = 0; i < count; i += n) {
    const int m = std::min(n, count - i);
    ShadeLanes(job, xs + i, ys + i, m, &lanes);
    for (int j = 0; j < m; ++j) {
      out[i + j] = cv::Vec3f(lanes.radiance[0][j], lanes.radiance[1][j], lanes.radiance[2][j]);
    }
  }
}

template <typename Store>
void RayCaster::ShadeGrid(const ShadeJob& job, const Store& store) const {
  // Packets are blocks of the image (4 x 4 for 16 rays), the most coherent rays.
  const int w = packet_width_ == 4 ? 2 : 4, h = packet_width_ / w;
  ForEachTile(job.k, [&](int x0, int y0, int x1, int y1) {
    const FlushDenormals flush;
    float xs[16], ys[16];
    Lanes lanes;
    for (int by = y0; by < y1; by += h) {
      for (int bx = x0; bx < x1; bx += w) {
        const int across = std::min(bx + w, x1) - bx, down = std::min(by + h, y1) - by;
        int m = 0;
        for (int v = by; v < by + down; ++v) {
          for (int u = bx; u < bx + across; ++u, ++m) {
            xs[m] = static_cast<float>(u);
            ys[m] = static_cast<float>(v);
          }
        }
        ShadeLanes(job, xs, ys, m, &lanes);
        for (int r = 0; r < down; ++r) {
          store(lanes, r * across, across, static_cast<std::size_t>(by + r) * job.k.width + bx);
        }
      }
    }
  });
}

ShadedSamples RayCaster::ShadeSamples(const CameraIntrinsics& k,
                                      const Eigen::Isometry3d& world_from_camera,
                                      const std::vector<Light>& lights, float footprint_px,
                                      const ShadeOptions& options) const {
  k.Check();
  options.Check();
  const ShadeJob job = MakeJob(k, world_from_camera, lights, footprint_px, options);
  ShadedSamples out(static_cast<std::size_t>(k.width) * k.height);
  ShadeGrid(job, [&](const Lanes& lanes, int lane, int n, std::size_t index) {
    CopyLanes(lanes, lane, n, &out, index);
  });
  return out;
}

std::vector<cv::Vec3f> RayCaster::ShadePoints(const CameraIntrinsics& k,
                                              const Eigen::Isometry3d& world_from_camera,
                                              const std::vector<Light>& lights,
                                              const std::vector<Eigen::Vector2f>& points,
                                              float footprint_px,
                                              const ShadeOptions& options) const {
  k.Check();
  options.Check();
  const ShadeJob job = MakeJob(k, world_from_camera, lights, footprint_px, options);
  std::vector<cv::Vec3f> out(points.size());
  constexpr int kChunk = 256;  // points per task: a multiple of every packet width
  const int chunks = static_cast<int>((points.size() + kChunk - 1) / kChunk);
  ParallelFor(0, chunks, [&](int c) {
    float xs[kChunk], ys[kChunk];
    const int first = c * kChunk;
    const int m = std::min<int>(kChunk, static_cast<int>(points.size()) - first);
    for (int i = 0; i < m; ++i) {
      xs[i] = points[first + i].x();
      ys[i] = points[first + i].y();
    }
    const FlushDenormals flush;
    ShadeRun(job, xs, ys, m, out.data() + first);
  });
  return out;
}

cv::Mat3f RayCaster::Shade(const CameraIntrinsics& k, const Eigen::Isometry3d& world_from_camera,
                           const std::vector<Light>& lights, const ShadeOptions& options) const {
  k.Check();
  options.Check();
  cv::Mat3f out(k.height, k.width);
  auto* rgb = reinterpret_cast<float*>(out.data);  // continuous: R, G, B per pixel
  ShadeGrid(MakeJob(k, world_from_camera, lights, 0.f, options),
            [&](const Lanes& lanes, int lane, int n, std::size_t index) {
              for (int i = 0; i < n; ++i) {
                for (int c = 0; c < 3; ++c) rgb[3 * (index + i) + c] = lanes.radiance[c][lane + i];
              }
            });
  return out;
}

RayCaster::ShadeJob RayCaster::MakeJob(const CameraIntrinsics& k,
                                       const Eigen::Isometry3d& world_from_camera,
                                       const std::vector<Light>& lights, float footprint_px,
                                       const ShadeOptions& options) const {
  if (!(footprint_px >= 0) || !std::isfinite(footprint_px)) {
    throw std::invalid_argument("RayCaster: footprint_px must be finite and >= 0");
  }
  ShadeJob job;
  job.k = k;
  const Eigen::Matrix3d rotation = world_from_camera.linear();
  for (int i = 0; i < 9; ++i) job.rotation[i] = static_cast<float>(rotation(i / 3, i % 3));
  for (int i = 0; i < 3; ++i)
    job.origin[i] = static_cast<float>(world_from_camera.translation()[i]);
  job.cx = static_cast<float>(k.cx);
  job.cy = static_cast<float>(k.cy);
  job.inv_fx = static_cast<float>(1.0 / k.fx);
  job.inv_fy = static_cast<float>(1.0 / k.fy);
  job.focal = static_cast<float>(0.5 * (k.fx + k.fy));
  job.lights = &lights;
  job.options = options;
  job.footprint_px = footprint_px;
  for (const Light& light : lights) {
    ShadeJob::ConstantLight& c = job.constant.emplace_back();
    if (light.type != Light::Type::kDirectional) continue;
    const LightSample s = SampleLight(light, Eigen::Vector3d::Zero());
    c.constant = true;
    for (int a = 0; a < 3; ++a) {
      c.to_light[a] = static_cast<float>(s.to_light[a]);
      c.irradiance[a] = static_cast<float>(s.irradiance[a]);
    }
  }
  if (footprint_px > 0) {
    std::call_once(impl_->mips_once, [&] {
      for (const cv::Mat3b& texture : scene_.textures)
        impl_->mips.push_back(BuildMipTexture(texture));
      for (const Mesh& mesh : scene_.meshes) {
        std::vector<float>& density = impl_->texel_density.emplace_back();
        if (mesh.material < 0 || mesh.uvs.empty() ||
            scene_.materials[static_cast<std::size_t>(mesh.material)].texture < 0) {
          continue;
        }
        density.resize(mesh.triangles.size());
        for (std::size_t t = 0; t < density.size(); ++t) {
          density[t] = TexelDensity(scene_, mesh, static_cast<int>(t));
        }
      }
    });
    job.mips = &impl_->mips;
    job.texel_density = &impl_->texel_density;
  }
  return job;
}

CastResult RayCaster::Cast(const CameraIntrinsics& k, const Eigen::Isometry3d& world_from_camera,
                           const CastOptions& options) const {
  k.Check();
  options.Check();
  CastResult out;
  out.depth = DepthImage(k.height, k.width, 0.f);
  out.labels = LabelImage(k.height, k.width, ToByte(Label::kInvalid));
  out.cos_incidence = cv::Mat1f(k.height, k.width, 0.f);
  out.shadow = cv::Mat1b(k.height, k.width, std::uint8_t{0});
  out.no_return = cv::Mat1b(k.height, k.width, std::uint8_t{0});
  ForEachTile(k, [&](int x0, int y0, int x1, int y1) {
    if (packet_width_ == 16) {
      CastTile<16>(k, world_from_camera, options, x0, y0, x1, y1, &out);
    } else if (packet_width_ == 8) {
      CastTile<8>(k, world_from_camera, options, x0, y0, x1, y1, &out);
    } else {
      CastTile<4>(k, world_from_camera, options, x0, y0, x1, y1, &out);
    }
  });
  return out;
}

}  // namespace floorbench::sim
