// Scoring speed: a 640x480 label image against its truth, and a 30-threshold ROC summary; what
// `eval` and `sweep` spend beside the detectors themselves.
#include <benchmark/benchmark.h>

#include <random>

#include "core/evaluation.h"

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
BENCHMARK(BM_ScoreLabels)->Unit(benchmark::kMillisecond);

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
BENCHMARK(BM_SummarizeRoc)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace floorbench

BENCHMARK_MAIN();
