// A one-line progress bar on stderr, drawn only when stderr is a terminal.
#pragma once

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace floorbench::cli {

class ProgressBar {
 public:
  ProgressBar(std::string label, int total)
      : label_(std::move(label)),
        total_(total),
        enabled_(::isatty(STDERR_FILENO) != 0),
        start_(std::chrono::steady_clock::now()) {}
  ~ProgressBar() { Finish(); }

  // Safe from several threads: draws are serialised and never go backwards.
  void Update(int done) {
    if (!enabled_ || total_ <= 0) return;
    const std::lock_guard<std::mutex> lock(mutex_);
    if (done < shown_) return;
    shown_ = done;
    constexpr int kWidth = 30;
    const double fraction = static_cast<double>(done) / total_;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double eta = done > 0 ? elapsed * (total_ - done) / done : 0;
    const int filled = static_cast<int>(fraction * kWidth);
    std::fprintf(stderr, "\r%s [%s%s] %d/%d  eta %.0fs ", label_.c_str(),
                 std::string(filled, '#').c_str(), std::string(kWidth - filled, '.').c_str(), done,
                 total_, eta);
    std::fflush(stderr);
    drawn_ = true;
  }
  // For work whose size is known only once it starts.
  void Update(int done, int total) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      total_ = total;
    }
    Update(done);
  }
  void Finish() {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (drawn_) std::fputc('\n', stderr);
    drawn_ = false;
  }

 private:
  std::string label_;
  int total_;
  bool enabled_;
  bool drawn_ = false;
  int shown_ = 0;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace floorbench::cli
