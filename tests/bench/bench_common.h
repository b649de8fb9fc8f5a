// What every benchmark reports: the median and the minimum over repetitions. This machine shares
// its cores, so the minimum is the figure that repeats and the median what a run sees.
#pragma once

#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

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

}  // namespace floorbench::bench
