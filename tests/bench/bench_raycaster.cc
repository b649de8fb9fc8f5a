// Depth + labels + projector shadows, and RGB (textured Lambert, two lights, hard shadows), at
// 640x480 on a ~100k-triangle room, all cores (TBB); and what writing such a frame costs, on one
// core (a dataset writes each frame's files on a thread of its own).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/depth_io.h"
#include "core/image_io.h"
#include "sim/raycaster.h"
#include "sim/rgb_camera.h"
#include "sim/sensor_model.h"
#include "sim/shading.h"
#include "tests/bench/bench_common.h"
#include "tests/testing/meshes.h"

namespace floorbench::sim {
namespace {

// A 12 x 12 m room: a floor of 200 x 200 quads, walls, and 1500 boxes: about 100k triangles.
Scene Room() {
  Scene scene;
  Mesh floor;
  constexpr int kCells = 200;
  constexpr float kHalf = 6.f;
  for (int i = 0; i <= kCells; ++i) {
    for (int j = 0; j <= kCells; ++j) {
      const float x = -kHalf + 2 * kHalf * j / kCells, z = -kHalf + 2 * kHalf * i / kCells;
      floor.vertices.emplace_back(x, 0.f, z);
      floor.uvs.emplace_back(x, z);
    }
  }
  for (int i = 0; i < kCells; ++i) {
    for (int j = 0; j < kCells; ++j) {
      const int a = i * (kCells + 1) + j, b = a + 1, c = a + kCells + 1, d = c + 1;
      floor.triangles.emplace_back(a, c, b);
      floor.triangles.emplace_back(b, c, d);
    }
  }
  floor.labels.assign(floor.triangles.size(), Label::kGround);
  floor.material = 0;
  scene.meshes.push_back(floor);
  // A 256 x 256 noise texture, one repeat per metre.
  cv::Mat3b texture(256, 256);
  cv::randu(texture, cv::Scalar::all(0), cv::Scalar::all(255));
  scene.textures.push_back(texture);
  Material tiles;
  tiles.texture = 0;
  scene.materials.push_back(tiles);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> pos(-5.5f, 5.5f), size(0.05f, 0.4f);
  Mesh boxes;
  for (int n = 0; n < 1500; ++n) {
    const Eigen::Vector3f lo(pos(rng), 0.f, pos(rng));
    const Eigen::Vector3f hi = lo + Eigen::Vector3f(size(rng), 2 * size(rng), size(rng));
    test::AppendBox(lo, hi, Label::kObstacle, &boxes);
  }
  scene.meshes.push_back(boxes);
  return scene;
}

void BM_CastDepthLabelsShadows(benchmark::State& state) {
  const Scene scene = Room();
  const RayCaster caster(scene);
  CameraPose pose;
  pose.height_m = 0.6;
  pose.pitch_deg = 20;
  pose.z_m = -5.0;
  CastOptions options;
  options.max_range_m = 6.0;
  options.projector_offset_m = 0.075;
  const CameraIntrinsics k = KinectV1DepthIntrinsics();
  for (auto _ : state) benchmark::DoNotOptimize(caster.Cast(k, pose.WorldFromCamera(), options));
  state.counters["triangles"] = static_cast<double>(scene.TriangleCount());
  state.counters["packet"] = caster.PacketWidth();
  state.counters["fps"] = benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
  // Camera rays plus one shadow ray per hit: counted as two rays a pixel.
  state.counters["rays/s"] =
      benchmark::Counter(2.0 * k.width * k.height, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_CastDepthLabelsShadows)->Apply(bench::Configure)->UseRealTime();

CameraPose BenchPose() {
  CameraPose pose;
  pose.height_m = 0.6;
  pose.pitch_deg = 20;
  pose.z_m = -5.0;
  return pose;
}

// Shading alone at one ray per pixel: primary rays plus one occlusion ray per light and hit.
void BM_ShadeRgb(benchmark::State& state) {
  const Scene scene = Room();
  const RayCaster caster(scene);
  const std::vector<Light> lights = DefaultLights();
  const CameraIntrinsics k = KinectV1RgbIntrinsics();
  const Eigen::Isometry3d pose = BenchPose().WorldFromCamera();
  for (auto _ : state) benchmark::DoNotOptimize(caster.Shade(k, pose, lights));
  state.counters["fps"] = benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["rays/s"] = benchmark::Counter((1.0 + lights.size()) * k.width * k.height,
                                                benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ShadeRgb)->Apply(bench::Configure)->UseRealTime();

// A whole RGB frame as `render` makes it with `camera`: rendering, exposure, noise.
void TimeRgbFrame(benchmark::State& state, const RgbCamera& camera) {
  const Scene scene = Room();
  const RayCaster caster(scene);
  const Eigen::Isometry3d pose = BenchPose().WorldFromCamera();
  std::uint32_t seed = 1;
  for (auto _ : state) {
    const cv::Mat3f radiance = RenderRadiance(caster, camera, pose, {});
    benchmark::DoNotOptimize(ExposeRgb(radiance, 1.0, camera.noise_sigma, seed++));
  }
  state.counters["supersample"] = camera.supersample;
  state.counters["fps"] = benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
}

// The default camera: adaptive 2 x 2 supersampling, mip-mapped textures.
void BM_RgbFrame(benchmark::State& state) { TimeRgbFrame(state, RgbCamera()); }
BENCHMARK(BM_RgbFrame)->Apply(bench::Configure)->UseRealTime();

// "adaptive": false: 2 x 2 rays on every pixel, textures point-sampled.
void BM_RgbFrameFullGrid(benchmark::State& state) {
  RgbCamera camera;
  camera.adaptive = false;
  TimeRgbFrame(state, camera);
}
BENCHMARK(BM_RgbFrameFullGrid)->Apply(bench::Configure)->UseRealTime();

// What the camera does to a rendered frame: exposure, sRGB encoding, Gaussian noise, 8 bits.
void BM_ExposeRgb(benchmark::State& state) {
  const Scene scene = Room();
  const RayCaster caster(scene);
  const RgbCamera camera;
  const cv::Mat3f radiance = RenderRadiance(caster, camera, BenchPose().WorldFromCamera(), {});
  std::uint32_t seed = 1;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ExposeRgb(radiance, 1.0, camera.noise_sigma, seed++));
  }
}
BENCHMARK(BM_ExposeRgb)->Apply(bench::Configure)->UseRealTime();

// A frame's files as `dataset make` encodes them: the sensed depth (16-bit PNG), the colour frame
// (8-bit BGR PNG, sensor noise included) and the labels (8-bit PNG), each at the fast PNG level.
void BM_EncodeFramePngs(benchmark::State& state) {
  const Scene scene = Room();
  const RayCaster caster(scene);
  const CameraIntrinsics k = KinectV1DepthIntrinsics();
  const Eigen::Isometry3d pose = BenchPose().WorldFromCamera();
  CastOptions options;
  options.projector_offset_m = 0.075;
  const CastResult exact = caster.Cast(k, pose, options);
  const DepthSensorModel sensor;
  const cv::Mat1w counts = DepthToCounts(ApplySensorModel(exact, sensor, k, 1));
  const RgbCamera camera;
  const cv::Mat3b rgb = ExposeRgb(RenderRadiance(caster, camera, pose, {}), 1.0, 2.0, 1);
  const int which = static_cast<int>(state.range(0));
  const cv::Mat& image = which == 0   ? static_cast<const cv::Mat&>(counts)
                         : which == 1 ? static_cast<const cv::Mat&>(rgb)
                                      : static_cast<const cv::Mat&>(exact.labels);
  std::size_t bytes = 0;
  for (auto _ : state) bytes = EncodePng(image).size();
  state.SetLabel(which == 0 ? "depth" : which == 1 ? "rgb" : "labels");
  state.counters["bytes"] = static_cast<double>(bytes);
  state.counters["raw_bytes/s"] =
      benchmark::Counter(static_cast<double>(image.total() * image.elemSize()),
                         benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_EncodeFramePngs)->Arg(0)->Arg(1)->Arg(2)->Apply(bench::Configure)->UseRealTime();

// The exact depth as `dataset make` writes it: a float EXR, ZIP chunks, to a file (its page
// cache; EXR has no in-memory writer here).
void BM_WriteExactDepthExr(benchmark::State& state) {
  const Scene scene = Room();
  const RayCaster caster(scene);
  const CastResult exact =
      caster.Cast(KinectV1DepthIntrinsics(), BenchPose().WorldFromCamera(), CastOptions());
  const std::string path =
      (std::filesystem::temp_directory_path() / "floorbench_bench_depth.exr").string();
  for (auto _ : state) benchmark::DoNotOptimize(WriteImageFile(exact.depth, path));
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(path));
  std::filesystem::remove(path);
}
BENCHMARK(BM_WriteExactDepthExr)->Apply(bench::Configure)->UseRealTime();

}  // namespace
}  // namespace floorbench::sim

FLOORBENCH_BENCHMARK_MAIN()
