// Parallel loops over an index range: TBB's, except under ThreadSanitizer. Debian's libtbb is not
// instrumented, so TSan cannot see the synchronisation inside it and reports races in correct
// code; there the range is run by std::threads, whose start and join TSan understands, so that
// what it reports are the loop bodies' own races (tools/sanitize.sh tsan).
#pragma once

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#if defined(__SANITIZE_THREAD__)
#define FLOORBENCH_THREAD_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define FLOORBENCH_THREAD_SANITIZER 1
#endif
#endif

namespace floorbench::sim {

// fn(i) for every i in [begin, end), in any order and at once; an exception from fn reaches the
// caller once every call has returned.
template <typename Index, typename Fn>
void ParallelFor(Index begin, Index end, const Fn& fn) {
#ifdef FLOORBENCH_THREAD_SANITIZER
  std::atomic<Index> next{begin};
  std::exception_ptr error;
  std::mutex error_mutex;
  std::vector<std::thread> threads;
  const unsigned count = std::max(2u, std::thread::hardware_concurrency());  // 2: races can show
  for (unsigned t = 0; t < count; ++t) {
    threads.emplace_back([&] {
      for (Index i = next++; i < end; i = next++) {
        try {
          fn(i);
        } catch (...) {
          const std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) error = std::current_exception();
        }
      }
    });
  }
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
#else
  tbb::parallel_for(begin, end, fn);
#endif
}

}  // namespace floorbench::sim
