// The simulated Kinect as an OpenNI2 driver plugin (libFloorbenchSimDevice.so): URIs
// floorbench-sim:dataset=DIR,... and floorbench-sim:recipe=NAME,... (openni2_driver_content.h).
// One free-running frame thread per open device serves frame k (1-based) of every started stream
// with frameIndex k and timestamp k * 1e6 / fps microseconds, as DummyDevice does.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/types.h"
#include "sim/devices/openni2_driver_content.h"
#include "sim/devices/openni2_driver_stream.h"

namespace {

using floorbench::CameraIntrinsics;
using floorbench::sim::Modes;
using floorbench::sim::Put;
using floorbench::sim::SimContent;
using floorbench::sim::SimDeviceSpec;
using floorbench::sim::SimStream;

// Also to stderr: for the errors no client call can return (FLOORBENCH_SIM_DEVICE_DEBUG forces).
bool DebugToStderr() {
  const char* debug = std::getenv("FLOORBENCH_SIM_DEVICE_DEBUG");
  return debug != nullptr && *debug != 0;
}

// One line into OpenNI2's extended error, which the client repeats in its own one-line error;
// stderr only when `to_stderr` (nobody could see it otherwise) or when debugging.
void LogError(oni::driver::DriverServices& services, const std::string& message,
              bool to_stderr = false) {
  if (to_stderr || DebugToStderr()) std::fprintf(stderr, "%s\n", message.c_str());
  services.errorLoggerAppend("%s", message.c_str());
}

// Tells OpenNI2 a device unplugged itself (drop_after, loop=0 or a rendering failure).
using UnplugFn = void (*)(void* driver, const OniDeviceInfo* info);

// `info`, `content` and `unplugged` are the driver's and outlive the device.
class SimDevice : public oni::driver::DeviceBase, public floorbench::sim::StreamOwner {
 public:
  SimDevice(const OniDeviceInfo* info, const SimDeviceSpec& spec, SimContent* content,
            std::atomic<bool>* unplugged, oni::driver::DriverServices& services, UnplugFn unplug,
            void* driver)
      : info_(info),
        spec_(spec),
        content_(content),
        unplugged_(unplugged),
        services_(services),
        unplug_(unplug),
        driver_(driver) {
    const CameraIntrinsics& k = content->depth_intrinsics();
    depth_modes_ = Modes(ONI_PIXEL_FORMAT_DEPTH_1_MM, k.width, k.height, spec.fps);
    sensors_.push_back(
        {ONI_SENSOR_DEPTH, static_cast<int>(depth_modes_.size()), depth_modes_.data()});
    if (const auto rgb = content->rgb_intrinsics()) {
      colour_modes_ = Modes(ONI_PIXEL_FORMAT_RGB888, rgb->width, rgb->height, spec.fps);
      sensors_.push_back(
          {ONI_SENSOR_COLOR, static_cast<int>(colour_modes_.size()), colour_modes_.data()});
    }
  }
  // A client may close the device from the disconnection callback, on the frame thread itself:
  // then the thread is detached, as it touches nothing of the device after that callback.
  ~SimDevice() override {
    StopThread();
    if (thread_.joinable()) thread_.detach();
  }

  OniStatus getSensorInfoList(OniSensorInfo** infos, int* count) override {
    *infos = sensors_.data();
    *count = static_cast<int>(sensors_.size());
    return ONI_STATUS_OK;
  }

  oni::driver::StreamBase* createStream(OniSensorType type) override {
    if (type == ONI_SENSOR_DEPTH)
      return new SimStream(this, type, depth_modes_, content_->depth_intrinsics(),
                           content_->max_depth_mm());
    if (type == ONI_SENSOR_COLOR && !colour_modes_.empty())
      return new SimStream(this, type, colour_modes_, *content_->rgb_intrinsics(), 255);
    return nullptr;
  }
  void destroyStream(oni::driver::StreamBase* stream) override { delete stream; }

  OniStatus getProperty(int id, void* data, int* size) override {
    if (id == ONI_DEVICE_PROPERTY_DRIVER_VERSION) return Put(data, size, OniVersion{1, 0, 0, 0});
    if (id == ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION)
      return Put(data, size, ONI_IMAGE_REGISTRATION_OFF);
    return ONI_STATUS_NOT_SUPPORTED;
  }
  OniStatus setProperty(int id, const void* data, int size) override {
    if (id == ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION && size == sizeof(OniImageRegistrationMode))
      return *static_cast<const OniImageRegistrationMode*>(data) == ONI_IMAGE_REGISTRATION_OFF
                 ? ONI_STATUS_OK
                 : ONI_STATUS_NOT_SUPPORTED;
    return ONI_STATUS_NOT_SUPPORTED;
  }
  OniBool isPropertySupported(int id) override {
    return id == ONI_DEVICE_PROPERTY_DRIVER_VERSION || id == ONI_DEVICE_PROPERTY_IMAGE_REGISTRATION;
  }

  OniStatus StartStream(SimStream* stream) override {
    std::lock_guard<std::mutex> lock(mu_);
    if (*unplugged_) return ONI_STATUS_ERROR;
    started_.insert(stream);
    if (!running_) {
      if (thread_.joinable()) thread_.join();  // a thread that ended itself
      running_ = true;
      thread_ = std::thread([this] { FrameLoop(); });
    }
    return ONI_STATUS_OK;
  }

  void StopStream(SimStream* stream) override {
    bool last = false;
    {
      std::lock_guard<std::mutex> lock(mu_);  // waits for a frame being served
      last = started_.erase(stream) > 0 && started_.empty();
    }
    if (last) StopThread();
  }

 private:
  void StopThread() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      running_ = false;
    }
    wake_.notify_all();
    if (thread_.joinable() && thread_.get_id() != std::this_thread::get_id()) thread_.join();
  }

  bool WantsColour() {
    std::lock_guard<std::mutex> lock(mu_);
    for (const SimStream* s : started_)
      if (s->type() == ONI_SENSOR_COLOR) return true;
    return false;
  }

  // The deterministic device clock, free-running at the requested fps.
  void FrameLoop() {
    using Clock = std::chrono::steady_clock;
    const auto period =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / spec_.fps));
    auto next = Clock::now();
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mu_);
        wake_.wait_until(lock, next, [this] { return !running_; });
        if (!running_) return;
      }
      const int k = ++sent_;
      if (!ServeFrame(k)) return Unplug();
      const auto now = Clock::now();
      next = std::max(next + period, now - period);  // late frames do not come in bursts
      if ((spec_.drop_after > 0 && k >= spec_.drop_after) ||
          (!spec_.loop && k >= content_->frames()))
        return Unplug();
    }
  }

  bool ServeFrame(int k) {
    cv::Mat1w depth;
    cv::Mat3b rgb;
    try {
      content_->Get((k - 1) % content_->frames(), &depth, WantsColour() ? &rgb : nullptr);
    } catch (const std::exception& e) {
      // On the frame thread no client call returns this error: stderr is its only way out.
      LogError(services_,
               std::string(info_->uri) + ": frame " + std::to_string(k) + ": " + e.what(), true);
      return false;
    }
    const auto timestamp =
        static_cast<std::uint64_t>(std::llround(k * 1e6 / static_cast<double>(spec_.fps)));
    std::lock_guard<std::mutex> lock(mu_);
    for (SimStream* s : started_)
      s->Serve(k, timestamp, s->type() == ONI_SENSOR_DEPTH ? cv::Mat(depth) : cv::Mat(rgb));
    return true;
  }

  // Stops sending for good and tells OpenNI2 the device is gone, as an unplugged cable. Nothing
  // of the device is touched after unplug_: its listeners may close (delete) the device.
  void Unplug() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      running_ = false;
      *unplugged_ = true;  // with running_: StartStream never sees one without the other
    }
    unplug_(driver_, info_);
  }

  const OniDeviceInfo* info_;
  SimDeviceSpec spec_;
  SimContent* content_;
  std::atomic<bool>* unplugged_;  // the driver's, outliving this device
  oni::driver::DriverServices& services_;
  UnplugFn unplug_;
  void* driver_;
  std::vector<OniVideoMode> depth_modes_, colour_modes_;
  std::vector<OniSensorInfo> sensors_;

  std::mutex mu_;
  std::condition_variable wake_;
  std::set<SimStream*> started_;
  bool running_ = false;
  int sent_ = 0;
  std::thread thread_;
};

class SimDriver : public oni::driver::DriverBase {
 public:
  explicit SimDriver(OniDriverServices* services) : DriverBase(services) {}

  OniStatus initialize(oni::driver::DeviceConnectedCallback connected,
                       oni::driver::DeviceDisconnectedCallback disconnected,
                       oni::driver::DeviceStateChangedCallback state_changed,
                       void* cookie) override {
    const OniStatus rc = DriverBase::initialize(connected, disconnected, state_changed, cookie);
    // One device for Device::open(ANY_DEVICE) when the environment names it; its error is
    // printed, as no client call returns it.
    if (const char* spec = std::getenv("FLOORBENCH_SIM_DEVICE"); spec != nullptr && *spec != 0)
      TryDevice(std::string(floorbench::sim::kSimUriPrefix) + spec, true);
    return rc;
  }

  // The client's open() returns this one's error in OpenNI2's extended error: nothing on stderr.
  OniStatus tryDevice(const char* uri) override {
    return TryDevice(uri == nullptr ? "" : uri, false);
  }

  oni::driver::DeviceBase* deviceOpen(const char* uri, const char* /*mode*/) override {
    std::lock_guard<std::mutex> lock(mu_);
    const auto it = entries_.find(uri == nullptr ? "" : uri);
    if (it == entries_.end() || it->second->unplugged) return nullptr;
    Entry& e = *it->second;
    if (e.device == nullptr)
      e.device = new SimDevice(&e.info, e.spec, e.content.get(), &e.unplugged, getServices(),
                               &OnUnplug, this);
    return e.device;
  }

  // Deleting a device joins its frame thread: never under mu_.
  void deviceClose(oni::driver::DeviceBase* device) override {
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (auto& [uri, e] : entries_) {
        if (e->device == device) e->device = nullptr;
      }
    }
    delete device;
  }

  void shutdown() override {
    std::vector<SimDevice*> open;
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (auto& [uri, e] : entries_) open.push_back(std::exchange(e->device, nullptr));
    }
    for (SimDevice* d : open) delete d;
  }

 private:
  struct Entry {
    OniDeviceInfo info;
    SimDeviceSpec spec;
    std::unique_ptr<SimContent> content;
    SimDevice* device = nullptr;
    std::atomic<bool> unplugged{false};  // for good: the URI opens no device after this
  };

  // Parses and loads the URI's content once; `to_stderr` for the one no client call asked for.
  OniStatus TryDevice(const std::string& u, bool to_stderr) {
    if (u.rfind(floorbench::sim::kSimUriPrefix, 0) != 0) return ONI_STATUS_ERROR;  // not ours
    std::unique_lock<std::mutex> lock(mu_);
    if (entries_.count(u) > 0) return ONI_STATUS_OK;
    try {
      if (u.size() >= ONI_MAX_STR) throw floorbench::InputError("URI longer than 255 characters");
      auto entry = std::make_unique<Entry>();
      entry->spec = floorbench::sim::ParseSimDeviceSpec(
          u.substr(std::strlen(floorbench::sim::kSimUriPrefix)));
      entry->content = floorbench::sim::LoadSimContent(entry->spec);
      OniDeviceInfo& info = entry->info;
      std::memset(&info, 0, sizeof info);
      std::snprintf(info.uri, sizeof info.uri, "%s", u.c_str());
      std::snprintf(info.vendor, sizeof info.vendor, "floorbench");
      std::snprintf(info.name, sizeof info.name, "Simulated Kinect");
      info.usbVendorId = 0x045e;  // Microsoft's, as a Kinect v1 camera reports
      info.usbProductId = 0x02ae;
      const OniDeviceInfo* announced = &entry->info;
      entries_[u] = std::move(entry);
      // OpenNI2 takes its own lock in the callback and holds it around tryDevice: announcing
      // under mu_ would take the two locks in both orders (TSan's lock-order inversion).
      lock.unlock();
      deviceConnected(announced);
      return ONI_STATUS_OK;
    } catch (const std::exception& e) {
      LogError(getServices(), u + ": " + e.what(), to_stderr);
      return ONI_STATUS_ERROR;
    }
  }

  static void OnUnplug(void* self, const OniDeviceInfo* info) {
    auto* driver = static_cast<SimDriver*>(self);
    driver->deviceStateChanged(info, ONI_DEVICE_STATE_ERROR);
    driver->deviceDisconnected(info);
  }

  std::mutex mu_;
  std::map<std::string, std::unique_ptr<Entry>> entries_;
};

}  // namespace

ONI_EXPORT_DRIVER(SimDriver);
