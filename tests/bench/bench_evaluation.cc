// Scoring speed: a 640x480 label image against its truth, every band of a grid from one run's
// residuals, and a 30-threshold ROC summary; what `eval` and `sweep` spend beside the detectors.
#include <benchmark/benchmark.h>

#include <random>

#include "core/evaluation.h"
#include "tests/bench/bench_common.h"

namespace floorbench {
namespace {

LabelImage RandomLabels(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> label(0, 3);
  LabelImage labels(480, 640);
  for (int v = 0; v < labels.rows; ++v) {
    for (int u = 0; u < labels.cols; ++u) labels(v, u) = static_cast<std::uint8_t>(label(rng));
  }
  return labels;
}

void BM_ScoreLabels(benchmark::State& state) {
  const LabelImage predicted = RandomLabels(1), truth = RandomLabels(2);
  for (auto _ : state) benchmark::DoNotOptimize(ScoreLabels(predicted, truth));
  state.counters["Mpx/s"] =
      benchmark::Counter(640.0 * 480 / 1e6, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_ScoreLabels)->Apply(bench::Configure);

// eval's one pass: the scores of state.range(0) bands from residuals of a detector's scale
// (normal, 5 cm), against running the detector and ScoreLabels at each band.
void BM_ScoreBandSweep(benchmark::State& state) {
  std::mt19937 rng(3);
  std::normal_distribution<float> normal(0.f, 0.05f);
  cv::Mat1f residual(480, 640);
  for (int v = 0; v < residual.rows; ++v) {
    for (int u = 0; u < residual.cols; ++u) residual(v, u) = normal(rng);
  }
  const DepthImage depth(480, 640, 2.f);
  const LabelImage truth = RandomLabels(2);
  std::vector<double> grid;
  for (int i = 0; i < state.range(0); ++i) grid.push_back(0.005 * (i + 1));
  for (auto _ : state) benchmark::DoNotOptimize(ScoreBandSweep(residual, depth, truth, grid));
}
BENCHMARK(BM_ScoreBandSweep)->Arg(1)->Arg(10)->Arg(40)->Apply(bench::Configure);

void BM_SummarizeRoc(benchmark::State& state) {
  std::vector<ThresholdScore> scores(30);
  const LabelScore s = ScoreLabels(RandomLabels(1), RandomLabels(2));
  for (std::size_t i = 0; i < scores.size(); ++i) {
    scores[i].threshold = 0.01 * static_cast<double>(i + 1);
    scores[i].pooled = s;
    scores[i].frame_accuracy.assign(300, 0.9);
  }
  for (auto _ : state) benchmark::DoNotOptimize(SummarizeRoc(scores));
}
BENCHMARK(BM_SummarizeRoc)->Apply([](benchmark::internal::Benchmark* b) {
  bench::Repeated(b, benchmark::kMicrosecond, 5);
});

}  // namespace
}  // namespace floorbench

FLOORBENCH_BENCHMARK_MAIN()
