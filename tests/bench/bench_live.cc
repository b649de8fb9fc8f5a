// What a live run costs per frame besides the detector: the Kinect raw-to-millimetre conversion,
// recording a frame (depth and colour PNGs, the frames.csv line), reading a recorded frame back,
// and a recorded frame read and segmented by A2. One core, 640x480, a noisy analytic frame.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <vector>

#include "core/analytic_scene.h"
#include "core/curve_detectors.h"
#include "core/depth_io.h"
#include "core/kinect_raw.h"
#include "hw/recorder.h"
#include "tests/bench/bench_common.h"

namespace floorbench::hw {
namespace {

namespace fs = std::filesystem;
const CameraIntrinsics kK = KinectV1DepthIntrinsics();

Frame TestFrame() {
  CameraPose pose;
  pose.height_m = 0.6;
  pose.pitch_deg = 20;
  AnalyticFrame analytic = RenderAnalytic(DemoScene(), pose, kK);
  AddKinectNoise({}, kK, &analytic.depth);
  Frame frame;
  frame.depth_mm = DepthToCounts(analytic.depth);
  frame.colour = cv::Mat3b(480, 640);
  cv::randu(frame.colour, 0, 255);  // incompressible: the worst case for PNG
  cv::GaussianBlur(frame.colour, frame.colour, cv::Size(5, 5), 0);
  return frame;
}

SourceInfo Info() {
  SourceInfo info;
  info.kind = "bench";
  info.name = "analytic";
  info.depth_intrinsics = kK;
  info.colour_intrinsics = kK;
  return info;
}

std::string Folder(const char* name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("floorbench_bench_live_" + std::string(name) + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir.string();
}

void BM_KinectRawToMillimetres(benchmark::State& state) {
  const cv::Mat1w raw = MillimetresToKinectRaw(TestFrame().depth_mm);
  for (auto _ : state) benchmark::DoNotOptimize(KinectRawToMillimetres(raw).data);
}
BENCHMARK(BM_KinectRawToMillimetres)->Apply(bench::Configure);

void BM_RecordFrame(benchmark::State& state) {
  Frame frame = TestFrame();
  if (state.range(0) == 0) frame.colour.release();
  const std::string dir = Folder("record");
  {
    FolderRecorder recorder(dir, Info());
    for (auto _ : state) recorder.Write(frame);
    recorder.Close("frames");
  }
  fs::remove_all(dir);
  state.SetLabel(state.range(0) ? "depth + colour" : "depth");
}
BENCHMARK(BM_RecordFrame)->Arg(0)->Arg(1)->Apply(bench::Configure);

// A recording of 30 frames read over and over, alone and segmented by A2.
void BM_PlayFrame(benchmark::State& state) {
  const Frame frame = TestFrame();
  const std::string dir = Folder("play");
  {
    FolderRecorder recorder(dir, Info());
    for (int i = 0; i < 30; ++i) recorder.Write(frame);
    recorder.Close("frames");
  }
  SourceOptions options;
  options.colour = false;
  std::unique_ptr<DepthSource> source = OpenFolder(dir, options);
  Frame read;
  std::string message;
  for (auto _ : state) {
    if (source->Read(&read, &message) != ReadStatus::kFrame) {
      source = OpenFolder(dir, options);
      source->Read(&read, &message);
    }
    if (state.range(0) == 1) {
      DepthImage depth;
      read.depth_mm.convertTo(depth, CV_32F, 1.0 / 1000.0);
      benchmark::DoNotOptimize(DetectPitchCompensated(depth, kK, {}).labels.data);
    }
  }
  fs::remove_all(dir);
  state.SetLabel(state.range(0) ? "read + A2" : "read");
}
BENCHMARK(BM_PlayFrame)->Arg(0)->Arg(1)->Apply(bench::Configure);

}  // namespace
}  // namespace floorbench::hw

FLOORBENCH_BENCHMARK_MAIN()
