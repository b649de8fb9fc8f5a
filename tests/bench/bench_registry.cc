// What the detector registry costs on top of the detectors: each registered detector run through
// its Detector (compare bench_depth_detectors, which calls core directly), the report of a run,
// and configuring options from --set overrides. One core, a noisy 640x480 analytic frame.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "core/analytic_scene.h"
#include "tests/bench/bench_common.h"
#include "tools/floorbench/detectors/overrides.h"

namespace floorbench::detectors {
namespace {

const CameraIntrinsics kK = KinectV1DepthIntrinsics();

void Configure(benchmark::internal::Benchmark* b, benchmark::TimeUnit unit) {
  bench::Repeated(b, unit, 7);
}

AnalyticFrame Frame(double roll_deg, bool floor_only = false) {
  CameraPose pose;
  pose.height_m = 0.6;
  pose.pitch_deg = 25;
  pose.roll_deg = roll_deg;
  AnalyticFrame frame = RenderAnalytic(floor_only ? AnalyticScene{} : DemoScene(), pose, kK);
  AddKinectNoise({}, kK, &frame.depth);
  return frame;
}

// The rolled frame for A3 and the plane, as bench_depth_detectors times them.
double RollFor(const std::string& name) { return name == "a3" || name == "plane" ? 12 : 0; }

struct Built {
  std::unique_ptr<Options> options;
  std::optional<Calibration> calibration;
  std::unique_ptr<Detector> detector;
};

Built Build(const DetectorInfo& info) {
  Built b{info.default_options(), std::nullopt, nullptr};
  if (info.calibration) {
    b.calibration = info.calibration->make(Frame(0, true).depth, kK, *b.options, "bench");
  }
  b.detector = info.build(*b.options, b.calibration ? &*b.calibration : nullptr);
  return b;
}

void Run(benchmark::State& state, const DetectorInfo* info) {
  const DepthImage depth = Frame(RollFor(info->name)).depth;
  const Built b = Build(*info);
  for (auto _ : state) benchmark::DoNotOptimize(b.detector->Run(depth, kK));
}

void RunAndReport(benchmark::State& state, const DetectorInfo* info) {
  const DepthImage depth = Frame(RollFor(info->name)).depth;
  const Built b = Build(*info);
  const Detection d = b.detector->Run(depth, kK);
  for (auto _ : state) benchmark::DoNotOptimize(Report(*info, *b.options, *b.detector, d));
}

void ConfigureFromFlags(benchmark::State& state, const DetectorInfo* info) {
  const std::vector<Override> overrides = {ParseSetFlag("threshold.mode=constant"),
                                           ParseSetFlag("threshold.constant=0.05")};
  for (auto _ : state) {
    const std::unique_ptr<Options> options = ConfiguredOptions(*info, overrides);
    benchmark::DoNotOptimize(options.get());
  }
}

// In main, after static initialisation has registered every detector.
void RegisterBenchmarks() {
  for (const DetectorInfo& info : Detectors()) {
    // Image-pair detectors (homography) are timed on their pair in bench_homography.
    if (info.input != InputKind::kDepthFrame) continue;
    Configure(benchmark::RegisterBenchmark(("BM_Run/" + info.name).c_str(), Run, &info),
              benchmark::kMillisecond);
    Configure(benchmark::RegisterBenchmark(("BM_Report/" + info.name).c_str(), RunAndReport, &info),
              benchmark::kMicrosecond);
    Configure(benchmark::RegisterBenchmark(("BM_Configure/" + info.name).c_str(),
                                           ConfigureFromFlags, &info),
              benchmark::kMicrosecond);
  }
}

}  // namespace
}  // namespace floorbench::detectors

int main(int argc, char** argv) {
  floorbench::detectors::RegisterBenchmarks();
  return floorbench::bench::Main(argc, argv);
}
