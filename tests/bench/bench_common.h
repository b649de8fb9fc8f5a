// What every benchmark reports: the median and the minimum over repetitions. This machine shares
// its cores, so the minimum is the figure that repeats and the median what a run sees.
#pragma once

#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "core/types.h"

namespace floorbench::bench {

inline void Repeated(benchmark::internal::Benchmark* b, benchmark::TimeUnit unit, int repetitions) {
  b->Unit(unit)->Repetitions(repetitions)->ReportAggregatesOnly(true);
  b->ComputeStatistics(
      "min", [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); });
}

// Milliseconds, 5 repetitions: for BENCHMARK(...)->Apply(bench::Configure).
inline void Configure(benchmark::internal::Benchmark* b) {
  Repeated(b, benchmark::kMillisecond, 5);
}

// Every benchmark's main: the process set up as the CLI sets it up (freed buffers stay mapped).
inline int Main(int argc, char** argv) {
  KeepFreedMemoryMapped();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace floorbench::bench

#define FLOORBENCH_BENCHMARK_MAIN() \
  int main(int argc, char** argv) { return floorbench::bench::Main(argc, argv); }
