#include "tools/floorbench/live_loop.h"

#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <iostream>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "core/depth_io.h"
#include "core/overlay.h"
#include "hw/recorder.h"
#include "tools/floorbench/opencv_gui.h"

namespace floorbench::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void OnInterrupt(int /*signal*/) { g_interrupted = 1; }

// Ctrl-C and SIGTERM end the loop between frames, so recordings close cleanly.
class InterruptGuard {
 public:
  InterruptGuard() {
    g_interrupted = 0;
    struct sigaction action {};
    action.sa_handler = OnInterrupt;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART;  // reads and writes carry on; the loop checks between frames
    sigaction(SIGINT, &action, &saved_int_);
    sigaction(SIGTERM, &action, &saved_term_);
  }
  ~InterruptGuard() {
    sigaction(SIGINT, &saved_int_, nullptr);
    sigaction(SIGTERM, &saved_term_, nullptr);
  }
  bool interrupted() const { return g_interrupted != 0; }

 private:
  struct sigaction saved_int_ {};
  struct sigaction saved_term_ {};
};

// Frames per second over the last second or so of frames.
class RateMeter {
 public:
  double Tick() {
    const Clock::time_point now = Clock::now();
    times_.push_back(now);
    while (times_.size() > 31) times_.pop_front();
    if (times_.size() < 2) return 0;
    return (times_.size() - 1) /
           std::chrono::duration<double>(times_.back() - times_.front()).count();
  }

 private:
  std::deque<Clock::time_point> times_;
};

bool HasDisplay() {
  return std::getenv("DISPLAY") != nullptr || std::getenv("WAYLAND_DISPLAY") != nullptr;
}

double Fraction(const LabelImage& labels, Label label) {
  return labels.empty() ? 0.0
                        : static_cast<double>(cv::countNonZero(labels == ToByte(label))) /
                              static_cast<double>(labels.total());
}

nlohmann::json FrameLine(const hw::Frame& frame, const ConfiguredDetector& detector,
                         const detectors::Detection& run, double fps) {
  const SegmentationResult& result = run.result();
  nlohmann::json line = {{"frame", frame.index},
                         {"source_index", frame.source_index},
                         {"timestamp_s", frame.timestamp_s},
                         {"status", std::string(StatusName(result.status))},
                         {"ground", Fraction(result.labels, Label::kGround)},
                         {"obstacle", Fraction(result.labels, Label::kObstacle)},
                         {"drop_off", Fraction(result.labels, Label::kDropOff)},
                         {"ms", run.milliseconds()},
                         {"fps", fps},
                         {"model", detector.detector->Model(run)}};
  if (!result.ok()) line["message"] = result.message;
  return line;
}

void PrintProgress(const nlohmann::json& line) {
  std::fprintf(stdout, "\rframe %-6d %5.1f fps  %-16s ground %4.1f%%  obstacle %4.1f%%  %5.1f ms ",
               line["frame"].get<int>(), line["fps"].get<double>(),
               line["status"].get<std::string>().c_str(), 100 * line["ground"].get<double>(),
               100 * line["obstacle"].get<double>(), line["ms"].get<double>());
  std::fflush(stdout);
}

// The overlay with the frame's line written on it: what a user watching the robot wants to read.
cv::Mat3b ShownFrame(const DepthImage& depth, const LabelImage& labels,
                     const nlohmann::json& line) {
  cv::Mat3b shown = RenderOverlay(depth, labels);
  char text[128];
  std::snprintf(text, sizeof text, "frame %d  %.1f fps  %s  ground %.0f%%  %.1f ms",
                line["frame"].get<int>(), line["fps"].get<double>(),
                line["status"].get<std::string>().c_str(), 100 * line["ground"].get<double>(),
                line["ms"].get<double>());
  const double scale = shown.cols / 1280.0;
  cv::rectangle(shown, {0, 0}, {shown.cols, static_cast<int>(36 * scale * 2)}, {0, 0, 0},
                cv::FILLED);
  cv::putText(shown, text, {static_cast<int>(10 * scale * 2), static_cast<int>(26 * scale * 2)},
              cv::FONT_HERSHEY_SIMPLEX, 0.7 * scale * 2, {255, 255, 255}, 1, cv::LINE_AA);
  return shown;
}

// One run's outputs and counters, made once the first frame has shown the source works.
class LiveRun {
 public:
  LiveRun(hw::DepthSource& source, const ConfiguredDetector& detector, const LiveOptions& options)
      : source_(source),
        detector_(detector),
        options_(options),
        terminal_(::isatty(STDOUT_FILENO) != 0),
        title_("floorbench live: " + source.Info().name) {}

  // Checks a frame against the intrinsics before anything is written, then starts the outputs.
  void Start(const hw::Frame* first) {
    if (first != nullptr) CheckSize(*first);
    if (!options_.record.empty()) recorder_.emplace(options_.record, source_.Info());
    if (!options_.labels.empty()) {
      std::error_code ec;
      fs::create_directories(options_.labels, ec);
      if (ec) throw InputError(options_.labels + ": cannot create: " + ec.message());
    }
    if (!options_.show) return;
    if (HasDisplay()) window_ = OpenCvGui().open_window(title_);
    if (!window_) {
      const char* display = std::getenv("DISPLAY");
      std::fprintf(stderr, "floorbench: --show: %s; running without a window\n",
                   display != nullptr
                       ? ("display " + std::string(display) + " does not answer").c_str()
                       : "no display (DISPLAY unset)");
    }
  }

  void Process(const hw::Frame& frame) {
    if (recorder_) recorder_->Write(frame);  // before anything that could fail on this frame
    const DepthImage depth = CheckSize(frame);
    const detectors::Detection run =
        detector_.detector->Run(depth, source_.Info().depth_intrinsics);
    ++summary_.frames;
    summary_.no_ground += !run.result().ok();
    if (!options_.labels.empty()) {
      WriteImageAtomic(run.result().labels,
                       (fs::path(options_.labels) / FrameFileName(frame.index)).string());
    }
    const nlohmann::json line = FrameLine(frame, detector_, run, rate_.Tick());
    if (terminal_) {
      PrintProgress(line);
    } else {
      std::cout << line.dump() << '\n' << std::flush;
    }
    if (window_) Show(depth, run.result().labels, line);
  }

  // Closes every output, whatever ended the run: `end` goes into the recording.
  void Close(const std::string& end) {
    if (terminal_ && summary_.frames > 0) std::fputc('\n', stdout);
    if (!options_.record_oni.empty()) source_.StopOniRecording();
    if (recorder_) recorder_->Close(end);
    window_.reset();
  }

  LiveSummary& summary() { return summary_; }

 private:
  DepthImage CheckSize(const hw::Frame& frame) const {
    DepthImage depth;
    frame.depth_mm.convertTo(depth, CV_32F, 1.0 / 1000.0);
    const hw::SourceInfo& info = source_.Info();
    CheckDepthSize(depth, info.depth_intrinsics,
                   info.name + " frame " + std::to_string(frame.index) + " (intrinsics from " +
                       info.intrinsics_from + ")");
    return depth;
  }

  void Show(const DepthImage& depth, const LabelImage& labels, const nlohmann::json& line) {
    const int key = window_->Show(ShownFrame(depth, labels, line));
    if (key == 'q' || key == 27) g_interrupted = 1;
  }

  hw::DepthSource& source_;
  const ConfiguredDetector& detector_;
  const LiveOptions& options_;
  bool terminal_;
  std::string title_;
  std::unique_ptr<PreviewWindow> window_;
  std::optional<hw::FolderRecorder> recorder_;
  RateMeter rate_;
  LiveSummary summary_;
};

// The loop proper; returns why it ended.
std::string Loop(hw::DepthSource& source, const LiveOptions& options,
                 const InterruptGuard& interrupt, LiveRun* run) {
  hw::Frame frame;
  std::string message;
  bool started = false;
  while (true) {
    if (options.max_frames > 0 && run->summary().frames >= options.max_frames) return "frames";
    if (interrupt.interrupted()) return "interrupted";
    const hw::ReadStatus status = source.Read(&frame, &message);
    if (!started) {
      run->Start(status == hw::ReadStatus::kFrame ? &frame : nullptr);
      started = true;
    }
    if (status != hw::ReadStatus::kFrame) {
      run->summary().end = status;
      return status == hw::ReadStatus::kLost ? message : "end of source";
    }
    run->Process(frame);
  }
}

}  // namespace

LiveSummary RunLive(hw::DepthSource& source, const ConfiguredDetector& detector,
                    const LiveOptions& options) {
  CheckNewFolder(options.record, "--record");
  CheckNewFolder(options.labels, "--labels");
  if (!options.record_oni.empty() && fs::exists(options.record_oni)) {
    throw InputError(options.record_oni + ": exists; --record-oni writes a new file");
  }
  const InterruptGuard interrupt;  // first: a Ctrl-C from here on closes what was started
  LiveRun run(source, detector, options);
  const Clock::time_point start = Clock::now();
  // Before the first read, so that the .oni holds every frame the run sees.
  if (!options.record_oni.empty()) source.StartOniRecording(options.record_oni);
  try {
    run.summary().end_text = Loop(source, options, interrupt, &run);
  } catch (const std::exception& e) {
    run.Close(std::string("error: ") + e.what());
    // Refused at its first frame: the run leaves nothing behind.
    if (run.summary().frames == 0 && !options.record_oni.empty()) {
      std::error_code ec;
      fs::remove(options.record_oni, ec);
    }
    throw;
  }
  run.summary().seconds = std::chrono::duration<double>(Clock::now() - start).count();
  run.Close(run.summary().end_text);
  return run.summary();
}

int FinishLive(const hw::DepthSource& source, const LiveOptions& options,
               const LiveSummary& summary) {
  const double fps = summary.seconds > 0 ? summary.frames / summary.seconds : 0;
  std::string recorded;
  if (!options.record.empty()) recorded += "; recorded " + options.record;
  if (!options.record_oni.empty()) recorded += "; recorded " + options.record_oni;
  if (summary.end == hw::ReadStatus::kLost) {
    std::fprintf(stderr, "floorbench: error: %s: %s (%d frames in %.1f s kept%s)\n",
                 source.Info().name.c_str(), summary.end_text.c_str(), summary.frames,
                 summary.seconds, recorded.c_str());
    return 4;
  }
  std::fprintf(stderr, "floorbench: %d frames in %.1f s (%.1f fps), %s; %d without ground%s\n",
               summary.frames, summary.seconds, fps, summary.end_text.c_str(), summary.no_ground,
               recorded.c_str());
  return 0;
}

}  // namespace floorbench::cli
