// Time per 640x480 frame of every depth detector, one core, on a noisy analytic frame.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "core/analytic_scene.h"
#include "core/curve_detectors.h"
#include "core/plane_detector.h"
#include "core/roll_compensated.h"
#include "core/vdisparity.h"
#include "tests/bench/bench_common.h"

namespace floorbench {
namespace {

const CameraIntrinsics kK = KinectV1DepthIntrinsics();

void Configure(benchmark::internal::Benchmark* b) {
  bench::Repeated(b, benchmark::kMillisecond, 7);
}

DepthImage Frame(double roll_deg) {
  CameraPose pose;
  pose.height_m = 0.6;
  pose.pitch_deg = 25;
  pose.roll_deg = roll_deg;
  AnalyticFrame frame = RenderAnalytic(DemoScene(), pose, kK);
  AddKinectNoise({}, kK, &frame.depth);
  return frame.depth;
}

void BM_FixedPitchA1(benchmark::State& state) {
  const DepthImage depth = Frame(0);
  CameraPose pose;
  pose.height_m = 0.6;
  pose.pitch_deg = 25;
  const DoubleExponential reference =
      CalibrateReferenceCurve(RenderAnalytic(AnalyticScene{}, pose, kK).depth).curve;
  for (auto _ : state) benchmark::DoNotOptimize(DetectFixedPitch(depth, kK, reference));
}
BENCHMARK(BM_FixedPitchA1)->Apply(Configure);

void BM_PitchCompensatedA2(benchmark::State& state) {
  const DepthImage depth = Frame(0);
  for (auto _ : state) benchmark::DoNotOptimize(DetectPitchCompensated(depth, kK));
}
BENCHMARK(BM_PitchCompensatedA2)->Apply(Configure);

void BM_RollSearchOnly(benchmark::State& state) {
  const DepthImage depth = Frame(12);
  const RollCompensatedOptions options;
  for (auto _ : state) benchmark::DoNotOptimize(SearchRoll(depth, kK, options));
}
BENCHMARK(BM_RollSearchOnly)->Apply(Configure);

void BM_RollCompensatedA3(benchmark::State& state) {
  const DepthImage depth = Frame(12);
  for (auto _ : state) benchmark::DoNotOptimize(DetectRollCompensated(depth, kK));
}
BENCHMARK(BM_RollCompensatedA3)->Apply(Configure);

void BM_VDisparity(benchmark::State& state) {
  const DepthImage depth = Frame(0);
  for (auto _ : state) benchmark::DoNotOptimize(DetectVDisparity(depth, kK));
}
BENCHMARK(BM_VDisparity)->Apply(Configure);

// Rolled, the ground's disparities spread over more bins per row.
void BM_VDisparityRolled(benchmark::State& state) {
  const DepthImage depth = Frame(12);
  for (auto _ : state) benchmark::DoNotOptimize(DetectVDisparity(depth, kK));
}
BENCHMARK(BM_VDisparityRolled)->Apply(Configure);

void BM_InverseDepthPlane(benchmark::State& state) {
  const DepthImage depth = Frame(12);
  for (auto _ : state) benchmark::DoNotOptimize(DetectPlane(depth, kK));
}
BENCHMARK(BM_InverseDepthPlane)->Apply(Configure);

// The self-calibrated band (threshold.mode auto, the default of A1-A3 and the plane): its
// estimation alone, then A2 and the plane with the band they had before it, for its cost.
void BM_GroundSpreadOnly(benchmark::State& state) {
  const DepthImage depth = Frame(0);
  const PlaneDetectionResult plane = DetectPlane(depth, kK);
  const GroundPlane& g = plane.plane;
  const auto ground = [&](int u, int v) {
    const double s = g.InverseDepth(u, v);
    return s > 0 ? 1 / s : 0.0;
  };
  const ThresholdOptions band = MakeThreshold(ThresholdMode::kSelfCalibrated, 0.03);
  for (auto _ : state) benchmark::DoNotOptimize(EstimateGroundSpread(depth, ground, band, kK.fy));
}
BENCHMARK(BM_GroundSpreadOnly)->Apply(Configure);

void BM_PitchCompensatedA2ConstantBand(benchmark::State& state) {
  const DepthImage depth = Frame(0);
  PitchCompensatedOptions options;
  options.threshold = MakeThreshold(ThresholdMode::kConstant, 0.03);
  for (auto _ : state) benchmark::DoNotOptimize(DetectPitchCompensated(depth, kK, options));
}
BENCHMARK(BM_PitchCompensatedA2ConstantBand)->Apply(Configure);

void BM_InverseDepthPlaneSensorBand(benchmark::State& state) {
  const DepthImage depth = Frame(12);
  PlaneOptions options;
  options.threshold = MakeThreshold(ThresholdMode::kSensorAware, 0.03);
  for (auto _ : state) benchmark::DoNotOptimize(DetectPlane(depth, kK, options));
}
BENCHMARK(BM_InverseDepthPlaneSensorBand)->Apply(Configure);

}  // namespace
}  // namespace floorbench

FLOORBENCH_BENCHMARK_MAIN()
