// The Kinect v1 through libfreenect: 11-bit raw depth at 640x480 converted to millimetres, and
// RGB colour. The same binary runs on Debian's fakenect (a libfreenect.so replaying a dump), which
// offers only these two modes and asserts on any other, so only functions and modes fakenect
// implements are used here.
#include <dlfcn.h>
#include <libfreenect.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>

#include "core/kinect_raw.h"
#include "hw/depth_source.h"
#include "hw/fakenect_dump.h"

namespace floorbench::hw {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 640, kHeight = 480, kFps = 30;
// libusb's LIBUSB_ERROR_INTERRUPTED: a signal woke the event loop, not a lost device.
constexpr int kLibusbInterrupted = -10;
// How long one event-loop call may block, so that timeout_s is checked often enough.
constexpr long kPollMicroseconds = 100000;
constexpr char kNoDevice[] =
    "freenect: no Kinect v1 found (libfreenect sees 0 devices); check the USB cable, the udev "
    "rules and group plugdev (docs/hardware.md), or set FAKENECT_PATH to replay a dump";

// The Kinect v1 colour camera's nominal intrinsics at 640x480 (the ROS openni defaults).
CameraIntrinsics KinectV1ColourIntrinsics() {
  CameraIntrinsics k;
  k.fx = k.fy = 525.0;
  return k;
}

// The shared object that freenect_init came from: fakenect's sits in a "fakenect" folder.
std::string FreenectLibraryPath() {
  Dl_info info{};
  void* symbol = ::dlsym(RTLD_DEFAULT, "freenect_init");
  if (symbol == nullptr || ::dladdr(symbol, &info) == 0 || info.dli_fname == nullptr) return "";
  return info.dli_fname;
}

bool IsFakenect(const std::string& library) {
  return library.find("/fakenect/") != std::string::npos;
}

// Set once a fakenect replay has opened: fakenect reads its index once per process.
std::atomic<bool>& FakenectPlayed() {
  static std::atomic<bool> played{false};
  return played;
}

std::string AlreadyPlayed(const std::string& dump) {
  return "freenect: fakenect replays " + dump + " once per process and has already been opened";
}

// fakenect trusts its dump (hw/fakenect_dump.h) and reads its index once per process: both are
// checked here first. Returns the dump's depth frame count.
int CheckFakenect(const std::string& library) {
  const char* path = std::getenv("FAKENECT_PATH");
  if (path == nullptr || *path == '\0') {
    throw InputError("freenect: fakenect is loaded (" + library +
                     ") but FAKENECT_PATH is not set; set it to a dump folder, or take fakenect "
                     "off LD_LIBRARY_PATH to use a real Kinect");
  }
  const int depth_frames = CheckFakenectDump(path).depth_frames;
  if (FakenectPlayed().load()) throw InputError(AlreadyPlayed(path));
  return depth_frames;
}

void CheckMode(const SourceOptions& options) {
  if (options.width != kWidth || options.height != kHeight || options.fps != kFps) {
    throw InputError("freenect: " + std::to_string(options.width) + "x" +
                     std::to_string(options.height) + "@" + std::to_string(options.fps) +
                     " is not offered; the Kinect v1 through libfreenect serves 640x480@30");
  }
}

CameraIntrinsics DepthIntrinsics(const SourceOptions& options, std::string* from) {
  if (options.intrinsics_path.empty()) {
    *from = "Kinect v1 defaults";
    return KinectV1DepthIntrinsics();
  }
  CameraIntrinsics k = ReadIntrinsics(options.intrinsics_path);
  if (k.width == 0 && k.height == 0) k.width = kWidth, k.height = kHeight;
  if (k.width != kWidth || k.height != kHeight) {
    throw InputError(options.intrinsics_path + ": intrinsics for " + std::to_string(k.width) + "x" +
                     std::to_string(k.height) + ", but the Kinect serves 640x480");
  }
  *from = options.intrinsics_path;
  return k;
}

// The context and device, released in reverse order however far opening got.
struct Context {
  freenect_context* ctx = nullptr;
  ~Context() {
    if (ctx != nullptr) freenect_shutdown(ctx);
  }
};

struct Device {
  freenect_device* dev = nullptr;
  bool depth_on = false, video_on = false;
  ~Device() {
    if (dev == nullptr) return;
    if (video_on) freenect_stop_video(dev);
    if (depth_on) freenect_stop_depth(dev);
    freenect_close_device(dev);
  }
};

class FreenectSource : public DepthSource {
 public:
  FreenectSource(int index, const SourceOptions& options);
  FreenectSource(const FreenectSource&) = delete;
  FreenectSource& operator=(const FreenectSource&) = delete;

  const SourceInfo& Info() const override { return info_; }
  ReadStatus Read(Frame* frame, std::string* message) override;

 private:
  void Open(int index, const std::string& library);
  void StartStreams();
  ReadStatus WaitForDepth(std::string* message);
  void TakeDepth(const void* data, std::uint32_t timestamp);
  void TakeVideo(const void* data);
  static void OnDepth(freenect_device* dev, void* data, std::uint32_t timestamp);
  static void OnVideo(freenect_device* dev, void* data, std::uint32_t timestamp);

  SourceInfo info_;
  SourceOptions options_;
  bool fakenect_ = false;
  // What the callbacks write, declared before context_ and device_ so that it outlives them:
  // members are destroyed in reverse order, and device_ stops the streams as it goes.
  cv::Mat1w depth_raw_ = cv::Mat1w(kHeight, kWidth);
  cv::Mat3b colour_rgb_ = cv::Mat3b(kHeight, kWidth);
  bool new_depth_ = false, have_colour_ = false;
  std::int64_t depth_callbacks_ = 0;  // every depth frame the device sent, served or not
  std::uint32_t last_timestamp_ = 0;
  std::uint64_t clock_ticks_ = 0;  // the device clock unwrapped
  Context context_;
  Device device_;  // after context_: closed before libfreenect shuts down
  int served_ = 0;
  std::optional<ReadStatus> finished_;
  std::string finished_message_;
};

FreenectSource::FreenectSource(int index, const SourceOptions& options) : options_(options) {
  CheckAt(options, "freenect");
  CheckMode(options);
  const std::string library = FreenectLibraryPath();
  fakenect_ = IsFakenect(library);
  info_.kind = "freenect";
  info_.depth_intrinsics = DepthIntrinsics(options, &info_.intrinsics_from);
  if (options.colour) info_.colour_intrinsics = KinectV1ColourIntrinsics();
  info_.fps = kFps;
  info_.name = "freenect:" + std::to_string(index);
  if (fakenect_) {
    info_.frames = CheckFakenect(library);
    info_.name = std::string("fakenect:") + std::getenv("FAKENECT_PATH");
  }
  Open(index, library);
  StartStreams();
  // Only now: a failed open has not consumed fakenect's one replay. The exchange also refuses a
  // second source that opened concurrently.
  if (fakenect_ && FakenectPlayed().exchange(true)) {
    throw InputError(AlreadyPlayed(std::getenv("FAKENECT_PATH")));
  }
}

void FreenectSource::Open(int index, const std::string& library) {
  if (int rc = freenect_init(&context_.ctx, nullptr); rc < 0) {
    context_.ctx = nullptr;
    throw InputError("freenect: cannot initialise libusb (error " + std::to_string(rc) +
                     "); is /dev/bus/usb there and readable? (docs/hardware.md)");
  }
  freenect_set_log_level(context_.ctx, FREENECT_LOG_ERROR);
  freenect_select_subdevices(context_.ctx, FREENECT_DEVICE_CAMERA);  // no motor, no audio
  const int count = freenect_num_devices(context_.ctx);
  if (count < 0) {
    throw InputError("freenect: cannot list USB devices (libusb error " + std::to_string(count) +
                     "); check the udev rules and group plugdev (docs/hardware.md)");
  }
  if (count == 0) {
    if (std::getenv("FAKENECT_PATH") == nullptr) throw InputError(kNoDevice);
    throw InputError(
        "freenect: no Kinect v1 found (libfreenect sees 0 devices); FAKENECT_PATH is "
        "set, but " +
        library + " is the real libfreenect: put " +
        (fs::path(library).parent_path() / "fakenect").string() +
        " first on LD_LIBRARY_PATH (docs/hardware.md)");
  }
  if (index < 0 || index >= count) {
    throw InputError("freenect: no Kinect number " + std::to_string(index) + "; libfreenect sees " +
                     std::to_string(count) + " (0 to " + std::to_string(count - 1) + ")");
  }
  if (int rc = freenect_open_device(context_.ctx, &device_.dev, index); rc < 0) {
    device_.dev = nullptr;
    throw InputError("freenect: cannot open Kinect " + std::to_string(index) + " (error " +
                     std::to_string(rc) +
                     "); another program may hold it, or permission is missing (docs/hardware.md)");
  }
  freenect_set_user(device_.dev, this);
}

void FreenectSource::StartStreams() {
  freenect_device* dev = device_.dev;
  const freenect_frame_mode depth =
      freenect_find_depth_mode(FREENECT_RESOLUTION_MEDIUM, FREENECT_DEPTH_11BIT);
  if (!depth.is_valid || freenect_set_depth_mode(dev, depth) < 0) {
    throw InputError("freenect: the Kinect refused 640x480 11-bit depth");
  }
  freenect_set_depth_callback(dev, &FreenectSource::OnDepth);
  if (freenect_start_depth(dev) < 0) throw InputError("freenect: cannot start the depth stream");
  device_.depth_on = true;
  if (!options_.colour) return;
  const freenect_frame_mode video =
      freenect_find_video_mode(FREENECT_RESOLUTION_MEDIUM, FREENECT_VIDEO_RGB);
  if (!video.is_valid || freenect_set_video_mode(dev, video) < 0) {
    throw InputError("freenect: the Kinect refused 640x480 RGB colour");
  }
  freenect_set_video_callback(dev, &FreenectSource::OnVideo);
  if (freenect_start_video(dev) < 0) throw InputError("freenect: cannot start the colour stream");
  device_.video_on = true;
}

void FreenectSource::OnDepth(freenect_device* dev, void* data, std::uint32_t timestamp) {
  static_cast<FreenectSource*>(freenect_get_user(dev))->TakeDepth(data, timestamp);
}

void FreenectSource::OnVideo(freenect_device* dev, void* data, std::uint32_t /*timestamp*/) {
  static_cast<FreenectSource*>(freenect_get_user(dev))->TakeVideo(data);
}

// Copies: the buffer is libfreenect's (fakenect frees it when the callback returns).
void FreenectSource::TakeDepth(const void* data, std::uint32_t timestamp) {
  std::memcpy(depth_raw_.data, data, depth_raw_.total() * depth_raw_.elemSize());
  // Unsigned difference: right across the 32-bit wrap.
  clock_ticks_ = depth_callbacks_ == 0 ? timestamp : clock_ticks_ + (timestamp - last_timestamp_);
  last_timestamp_ = timestamp;
  ++depth_callbacks_;
  new_depth_ = true;
}

void FreenectSource::TakeVideo(const void* data) {
  std::memcpy(colour_rgb_.data, data, colour_rgb_.total() * colour_rgb_.elemSize());
  have_colour_ = true;
}

ReadStatus FreenectSource::WaitForDepth(std::string* message) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration<double>(options_.timeout_s);
  const std::string after = " after " + std::to_string(served_) + " frames";
  while (!new_depth_) {
    timeval poll{0, kPollMicroseconds};
    const int rc = freenect_process_events_timeout(context_.ctx, &poll);
    if (rc == kLibusbInterrupted) continue;
    if (rc < 0 && fakenect_) return ReadStatus::kEnd;  // fakenect's end of the dump
    if (rc < 0) {
      *message = "freenect: the Kinect stopped sending" + after;
      return ReadStatus::kLost;
    }
    if (!new_depth_ && Clock::now() > deadline) {
      char seconds[32];
      std::snprintf(seconds, sizeof seconds, "%g", options_.timeout_s);
      *message = "freenect: no depth frame for " + std::string(seconds) + " s" + after;
      return ReadStatus::kLost;
    }
  }
  return ReadStatus::kFrame;
}

ReadStatus FreenectSource::Read(Frame* frame, std::string* message) {
  if (finished_) {
    *message = finished_message_;
    return *finished_;
  }
  // The dump's last frame served: asking fakenect for more prints a warning on stdout.
  if (fakenect_ && served_ >= info_.frames) return ReadStatus::kEnd;
  std::string why;
  const ReadStatus status = WaitForDepth(&why);
  if (status != ReadStatus::kFrame) {
    finished_ = status;
    finished_message_ = why;
    *message = why;
    return status;
  }
  new_depth_ = false;
  frame->index = served_++;
  frame->source_index = depth_callbacks_ - 1;
  frame->timestamp_s = static_cast<double>(clock_ticks_) / kKinectClockHz;
  frame->depth_mm = KinectRawToMillimetres(depth_raw_);
  frame->colour = cv::Mat3b();
  if (options_.colour && have_colour_) cv::cvtColor(colour_rgb_, frame->colour, cv::COLOR_RGB2BGR);
  return ReadStatus::kFrame;
}

}  // namespace

std::unique_ptr<DepthSource> OpenFreenect(int index, const SourceOptions& options) {
  return std::make_unique<FreenectSource>(index, options);
}

}  // namespace floorbench::hw
