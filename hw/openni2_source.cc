// OpenNI2 devices and .oni files as depth sources (hw/depth_source.h), with .oni recording.
#include <OpenNI.h>
#include <PS1080.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "hw/depth_source.h"
#include "hw/openni2_util.h"

namespace floorbench::hw {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// waitForAnyStream waits in slices this long, so that a disconnection is seen promptly.
constexpr int kWaitSliceMs = 100;

// One OpenNI::initialize for the process; OpenNI::shutdown at exit.
class OpenNI2Runtime {
 public:
  // Throws InputError(`failure`) with OpenNI2's own reason when OpenNI2 does not initialise.
  static void Require(const std::string& failure) {
    static OpenNI2Runtime runtime;
    if (!runtime.ok_) throw InputError(failure + " (" + runtime.error_ + ")");
  }

 private:
  OpenNI2Runtime() : ok_(openni::OpenNI::initialize() == openni::STATUS_OK) {
    if (!ok_) error_ = OpenNI2Error();
  }
  ~OpenNI2Runtime() {
    if (ok_) openni::OpenNI::shutdown();
  }
  bool ok_;
  std::string error_;
};

// Sees OpenNI2 report our device gone: disconnected, or in an error state.
class LossListener : public openni::OpenNI::DeviceDisconnectedListener,
                     public openni::OpenNI::DeviceStateChangedListener {
 public:
  void Watch(const std::string& uri) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      uri_ = uri;
    }
    openni::OpenNI::addDeviceDisconnectedListener(this);
    openni::OpenNI::addDeviceStateChangedListener(this);
    watching_ = true;
  }
  ~LossListener() override {
    if (!watching_) return;
    openni::OpenNI::removeDeviceDisconnectedListener(this);
    openni::OpenNI::removeDeviceStateChangedListener(this);
  }
  bool lost() const { return lost_; }

  void onDeviceDisconnected(const openni::DeviceInfo* info) override { Mark(info); }
  void onDeviceStateChanged(const openni::DeviceInfo* info, openni::DeviceState state) override {
    if (state == openni::DEVICE_STATE_ERROR) Mark(info);
  }

 private:
  void Mark(const openni::DeviceInfo* info) {
    std::lock_guard<std::mutex> lock(mu_);
    if (info != nullptr && uri_ == info->getUri()) lost_ = true;
  }
  std::mutex mu_;
  std::string uri_;
  std::atomic<bool> lost_{false};
  bool watching_ = false;
};

std::string Seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", s);
  return text;
}

bool IsDepthFormat(openni::PixelFormat f) {
  return f == openni::PIXEL_FORMAT_DEPTH_1_MM || f == openni::PIXEL_FORMAT_DEPTH_100_UM;
}

// The offered mode of `format` with this size and rate, if any.
bool FindMode(const openni::SensorInfo& sensor, openni::PixelFormat format, int width, int height,
              int fps, openni::VideoMode* found) {
  const auto& modes = sensor.getSupportedVideoModes();
  for (int i = 0; i < modes.getSize(); ++i) {
    const openni::VideoMode& m = modes[i];
    if (m.getPixelFormat() == format && m.getResolutionX() == width &&
        m.getResolutionY() == height && m.getFps() == fps) {
      *found = m;
      return true;
    }
  }
  return false;
}

// Focal lengths from a stream's fields of view, centre at the image centre.
CameraIntrinsics FromFieldOfView(const openni::VideoStream& s, int width, int height) {
  CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fx = width / (2 * std::tan(s.getHorizontalFieldOfView() / 2));
  k.fy = height / (2 * std::tan(s.getVerticalFieldOfView() / 2));
  k.cx = (width - 1) / 2.0;
  k.cy = (height - 1) / 2.0;
  return k;
}

class OpenNI2Source : public DepthSource {
 public:
  // `uri` empty: any device. `file`: an .oni played once, as fast as it is read.
  OpenNI2Source(const std::string& uri, bool file, const SourceOptions& options)
      : file_(file), options_(options) {
    OpenDevice(uri);
    label_ = (file_ ? "oni " : "openni2 ") + info_.name;
    CreateDepth();
    if (options.colour && device_.hasSensor(openni::SENSOR_COLOR)) CreateColour();
    // Colour first: every depth frame then has its colour frame of the same instant.
    if (colour_.isValid() && colour_.start() != openni::STATUS_OK) {
      colour_.destroy();
      // No colour stream: nothing may record or expect one.
      info_.colour_intrinsics.reset();
      info_.colour_registered = false;
    }
    if (depth_.start() != openni::STATUS_OK)
      throw InputError(label_ + ": cannot start the depth stream: " + OpenNI2Error());
    SetIntrinsics();
  }

  ~OpenNI2Source() override {
    StopOniRecording();
    // Every stream stops before any is destroyed: OniFile's player thread walks its stream list
    // unlocked while one is started, and reads freed memory if a stream goes from under it.
    for (openni::VideoStream* s : {&depth_, &colour_}) {
      if (s->isValid()) s->stop();
    }
    depth_frame_.release();
    colour_frame_.release();
    // Its idle loop checks the list every 10 ms; a few rounds let it leave any walk under way.
    if (file_) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    for (openni::VideoStream* s : {&depth_, &colour_}) {
      if (s->isValid()) s->destroy();
    }
    if (device_.isValid()) device_.close();
  }

  const SourceInfo& Info() const override { return info_; }

  ReadStatus Read(Frame* frame, std::string* message) override {
    if (file_ && info_.frames >= 0 && served_ >= info_.frames) return ReadStatus::kEnd;
    const ReadStatus waited = WaitDepth(message);
    if (waited != ReadStatus::kFrame) return waited;
    frame->index = served_++;
    frame->source_index = depth_frame_.getFrameIndex();
    frame->timestamp_s = depth_frame_.getTimestamp() / 1e6;
    frame->depth_mm = DepthMillimetres(depth_frame_);
    frame->colour = colour_.isValid() ? ColourAt(depth_frame_.getTimestamp()) : cv::Mat3b();
    return ReadStatus::kFrame;
  }

  void StartOniRecording(const std::string& path) override {
    if (recorder_.isValid()) throw InputError(path + ": already recording " + recording_);
    if (recorder_.create(path.c_str()) != openni::STATUS_OK)
      throw InputError(path + ": cannot record an .oni here: " + OpenNI2Error());
    recorder_.attach(depth_, false);  // lossless: the playback equals the capture bit for bit
    if (colour_.isValid()) recorder_.attach(colour_, false);
    if (recorder_.start() != openni::STATUS_OK) {
      recorder_.destroy();
      throw InputError(path + ": cannot start recording: " + OpenNI2Error());
    }
    recording_ = path;
  }

  // The streams pause around it: OpenNI2's recorder deadlocks if stopped while a driver thread
  // is handing it a frame (seen here: its stop waits on a lock the frame path holds).
  void StopOniRecording() override {
    if (!recorder_.isValid()) return;
    std::vector<openni::VideoStream*> paused;
    for (openni::VideoStream* s : {&depth_, &colour_}) {
      if (s->isValid()) {
        s->stop();
        paused.push_back(s);
      }
    }
    recorder_.stop();
    recorder_.destroy();  // joins the recorder's thread: the file is complete
    recording_.clear();
    for (openni::VideoStream* s : paused) s->start();
  }

 private:
  void OpenDevice(const std::string& uri) {
    if (file_) {
      OpenNI2Runtime::Require(uri + ": cannot play: OpenNI2 did not initialise");
      if (device_.open(uri.c_str()) != openni::STATUS_OK)
        throw InputError(uri + ": not a playable .oni recording (" + OpenNI2Error() + ")");
    } else {
      OpenNI2Runtime::Require(NoDeviceMessage());
      openni::Array<openni::DeviceInfo> devices;
      openni::OpenNI::enumerateDevices(&devices);
      if (uri.empty() && devices.getSize() == 0) throw InputError(NoDeviceMessage());
      if (device_.open(uri.empty() ? openni::ANY_DEVICE : uri.c_str()) != openni::STATUS_OK) {
        if (uri.empty()) throw InputError(NoDeviceMessage());
        throw InputError("openni2 " + uri + ": cannot open the device (" + OpenNI2Error() + ")");
      }
      // At once: a device unplugged while its streams start is seen as lost, not as silence.
      loss_.Watch(device_.getDeviceInfo().getUri());
    }
    info_.kind = file_ ? "oni" : "openni2";
    info_.name = uri.empty() ? device_.getDeviceInfo().getUri() : uri;
    if (file_) {
      openni::PlaybackControl* playback = device_.getPlaybackControl();
      playback->setSpeed(-1);  // manual: each frame when it is read, none dropped
      playback->setRepeatEnabled(false);
    }
  }

  void CreateDepth() {
    if (!device_.hasSensor(openni::SENSOR_DEPTH) ||
        depth_.create(device_, openni::SENSOR_DEPTH) != openni::STATUS_OK)
      throw InputError(label_ + ": no depth stream (" + OpenNI2Error() + ")");
    if (!file_) SelectDepthMode();
    depth_.setMirroringEnabled(false);
    mirrored_ = depth_.getMirroringEnabled();  // still on: flipped back here
    const openni::VideoMode mode = depth_.getVideoMode();
    if (!IsDepthFormat(mode.getPixelFormat()))
      throw InputError(label_ + ": depth in " + PixelFormatName(mode.getPixelFormat()) +
                       ", not millimetres");
    info_.fps = mode.getFps();
    info_.frames = file_ ? device_.getPlaybackControl()->getNumberOfFrames(depth_) : -1;
  }

  void SelectDepthMode() {
    const openni::SensorInfo& sensor = depth_.getSensorInfo();
    openni::VideoMode mode;
    const int w = options_.width, h = options_.height, fps = options_.fps;
    if (!FindMode(sensor, openni::PIXEL_FORMAT_DEPTH_1_MM, w, h, fps, &mode) &&
        !FindMode(sensor, openni::PIXEL_FORMAT_DEPTH_100_UM, w, h, fps, &mode))
      throw InputError(label_ + ": no depth mode " + std::to_string(w) + "x" + std::to_string(h) +
                       "@" + std::to_string(fps) + " in millimetres; the device offers " +
                       ModeList(sensor));
    if (depth_.setVideoMode(mode) != openni::STATUS_OK)
      throw InputError(label_ + ": cannot set depth mode " + ModeName(mode) + ": " +
                       OpenNI2Error());
  }

  void CreateColour() {
    if (colour_.create(device_, openni::SENSOR_COLOR) != openni::STATUS_OK) return;
    if (!file_ && !SelectColourMode()) {
      colour_.destroy();
      return;
    }
    if (colour_.getVideoMode().getPixelFormat() != openni::PIXEL_FORMAT_RGB888) {
      colour_.destroy();  // YUV or JPEG colour is not served
      return;
    }
    colour_.setMirroringEnabled(false);
    colour_mirrored_ = colour_.getMirroringEnabled();
    // Registration stays off: a PS1080 would reproject depth into the colour camera, and the
    // detectors need the depth camera's own geometry (the zero-plane intrinsics). Colour is
    // served unregistered (colour_registered false), at the colour camera's own geometry.
    const auto off = openni::IMAGE_REGISTRATION_OFF;
    if (!file_ && device_.isImageRegistrationModeSupported(off))
      device_.setImageRegistrationMode(off);
    info_.colour_registered = false;
    const openni::VideoMode m = colour_.getVideoMode();
    info_.colour_intrinsics = FromFieldOfView(colour_, m.getResolutionX(), m.getResolutionY());
  }

  // RGB888 at the depth's size, else any RGB888 mode at the depth's rate.
  bool SelectColourMode() {
    const openni::SensorInfo& sensor = colour_.getSensorInfo();
    openni::VideoMode mode;
    bool found = FindMode(sensor, openni::PIXEL_FORMAT_RGB888, options_.width, options_.height,
                          options_.fps, &mode);
    const auto& modes = sensor.getSupportedVideoModes();
    for (int i = 0; !found && i < modes.getSize(); ++i) {
      found = modes[i].getPixelFormat() == openni::PIXEL_FORMAT_RGB888 &&
              modes[i].getFps() == options_.fps;
      if (found) mode = modes[i];
    }
    return found && colour_.setVideoMode(mode) == openni::STATUS_OK;
  }

  // A calibration file, else PS1080's zero plane, else the fields of view.
  void SetIntrinsics() {
    const openni::VideoMode mode = depth_.getVideoMode();
    const int w = mode.getResolutionX(), h = mode.getResolutionY();
    CameraIntrinsics& k = info_.depth_intrinsics;
    if (!options_.intrinsics_path.empty()) {
      k = ReadIntrinsics(options_.intrinsics_path);
      if (k.width == 0 || k.height == 0) std::tie(k.width, k.height) = std::pair(w, h);
      info_.intrinsics_from = options_.intrinsics_path;
      return;
    }
    std::uint64_t zpd = 0;
    double zpps = 0;
    if (depth_.getProperty(XN_STREAM_PROPERTY_ZERO_PLANE_DISTANCE, &zpd) == openni::STATUS_OK &&
        depth_.getProperty(XN_STREAM_PROPERTY_ZERO_PLANE_PIXEL_SIZE, &zpps) == openni::STATUS_OK &&
        zpd > 0 && zpps > 0) {
      k.fx = k.fy = Ps1080FocalPx(static_cast<double>(zpd), zpps, w);
      k.width = w;
      k.height = h;
      k.cx = (w - 1) / 2.0;
      k.cy = (h - 1) / 2.0;
      info_.intrinsics_from = "device";
    } else {
      k = FromFieldOfView(depth_, w, h);
      info_.intrinsics_from = "device field of view";
    }
  }

  ReadStatus WaitDepth(std::string* message) {
    openni::VideoStream* streams[] = {&depth_};
    const auto start = Clock::now();
    for (;;) {
      int ready = -1;
      if (openni::OpenNI::waitForAnyStream(streams, 1, &ready, kWaitSliceMs) == openni::STATUS_OK &&
          depth_.readFrame(&depth_frame_) == openni::STATUS_OK)
        return ReadStatus::kFrame;
      if (loss_.lost()) {
        *message = label_ + ": device disconnected after " + std::to_string(served_) + " frames";
        return ReadStatus::kLost;
      }
      if (std::chrono::duration<double>(Clock::now() - start).count() >= options_.timeout_s) {
        if (file_ && (info_.frames < 0 || served_ >= info_.frames)) return ReadStatus::kEnd;
        if (file_) {  // a truncated recording: the run must not end as if it were complete
          *message = label_ + ": ended after " + std::to_string(served_) + " of " +
                     std::to_string(info_.frames) + " frames";
          return ReadStatus::kLost;
        }
        *message = label_ + ": no frame for " + Seconds(options_.timeout_s) + " s";
        return ReadStatus::kLost;
      }
    }
  }

  cv::Mat1w DepthMillimetres(const openni::VideoFrameRef& f) const {
    const cv::Mat1w raw(f.getHeight(), f.getWidth(),
                        static_cast<std::uint16_t*>(const_cast<void*>(f.getData())),
                        f.getStrideInBytes());
    cv::Mat1w mm;
    if (f.getVideoMode().getPixelFormat() == openni::PIXEL_FORMAT_DEPTH_100_UM) {
      raw.convertTo(mm, CV_16U, 0.1);  // 100 µm counts to millimetres, rounding
    } else {
      mm = raw.clone();
    }
    if (mirrored_) cv::flip(mm, mm, 1);
    return mm;
  }

  // The colour frame nearest in time to the depth frame, waiting briefly for the one after it:
  // two frame periods from a device; from a file, whose player thread a loaded machine may hold
  // up for longer, 2 s (a recording has that frame).
  cv::Mat3b ColourAt(std::uint64_t depth_us) {
    openni::VideoStream* streams[] = {&colour_};
    const int wait_ms = file_ ? 2000 : static_cast<int>(2000 / std::max(1.0, info_.fps));
    const auto deadline = Clock::now() + std::chrono::milliseconds(wait_ms);
    while (!colour_frame_.isValid() || colour_frame_.getTimestamp() < depth_us) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      int ready = -1;
      if (left.count() <= 0 ||
          openni::OpenNI::waitForAnyStream(streams, 1, &ready, static_cast<int>(left.count())) !=
              openni::STATUS_OK)
        break;
      openni::VideoFrameRef next;
      if (colour_.readFrame(&next) != openni::STATUS_OK) break;
      const auto gap = [&](const openni::VideoFrameRef& f) {
        return std::llabs(static_cast<long long>(f.getTimestamp()) -
                          static_cast<long long>(depth_us));
      };
      if (!colour_frame_.isValid() || gap(next) <= gap(colour_frame_)) colour_frame_ = next;
      if (next.getTimestamp() >= depth_us) break;
    }
    if (!colour_frame_.isValid()) return {};
    const openni::VideoFrameRef& f = colour_frame_;
    const cv::Mat3b rgb(f.getHeight(), f.getWidth(),
                        static_cast<cv::Vec3b*>(const_cast<void*>(f.getData())),
                        f.getStrideInBytes());
    cv::Mat3b bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    if (colour_mirrored_) cv::flip(bgr, bgr, 1);
    return bgr;
  }

  bool file_;
  SourceOptions options_;
  SourceInfo info_;
  std::string label_;  // "openni2 URI" or "oni PATH", first in every message
  openni::Device device_;
  openni::VideoStream depth_, colour_;
  openni::VideoFrameRef depth_frame_, colour_frame_;
  openni::Recorder recorder_;
  std::string recording_;
  LossListener loss_;
  bool mirrored_ = false, colour_mirrored_ = false;
  int served_ = 0;
};

// An .oni recording by its header's magic ("NI10"): OpenNI2's player is not fed anything else.
void CheckOniFile(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path + ": no such file");
  if (fs::is_directory(path, ec)) throw InputError(path + ": a folder, not an .oni recording");
  std::ifstream in(path, std::ios::binary);
  char magic[4] = {};
  if (!in.read(magic, sizeof magic)) throw InputError(path + ": unreadable or empty, not an .oni");
  if (std::string(magic, 4) != "NI10")
    throw InputError(path + ": not an .oni recording (no NI10 header)");
  if (fs::path(path).extension() != ".oni")
    throw InputError(path + ": OpenNI2 plays .oni recordings only by a name ending in .oni");
}

}  // namespace

std::unique_ptr<DepthSource> OpenOpenNI2(const std::string& uri, const SourceOptions& options) {
  CheckAt(options, "openni2 " + uri);
  return std::make_unique<OpenNI2Source>(uri, false, options);
}

std::unique_ptr<DepthSource> OpenOniFile(const std::string& path, const SourceOptions& options) {
  CheckAt(options, path);
  CheckOniFile(path);
  return std::make_unique<OpenNI2Source>(path, true, options);
}

}  // namespace floorbench::hw
