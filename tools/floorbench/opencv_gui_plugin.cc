// The plugin behind opencv_gui.h: the only code that links OpenCV's videoio and highgui.
#include <dlfcn.h>

#include <cstdlib>
#include <opencv2/highgui.hpp>
#include <opencv2/videoio.hpp>
#include <vector>

#include "tools/floorbench/opencv_gui.h"

namespace floorbench::cli {
namespace {

class CaptureReader final : public VideoReader {
 public:
  explicit CaptureReader(cv::VideoCapture capture) : capture_(std::move(capture)) {}
  bool Grab() override { return capture_.grab(); }
  bool Read(cv::Mat* frame) override { return capture_.read(*frame); }
  double FrameCount() const override {
    const double count = capture_.get(cv::CAP_PROP_FRAME_COUNT);
    return count > 0 ? count : 0;
  }

 private:
  mutable cv::VideoCapture capture_;  // get() is not const in OpenCV 4.6
};

std::unique_ptr<VideoReader> OpenVideo(const std::string& path, bool pattern) {
  cv::VideoCapture capture;
  for (const int api : pattern ? std::vector<int>{cv::CAP_IMAGES}
                               : std::vector<int>{cv::CAP_FFMPEG, cv::CAP_OPENCV_MJPEG}) {
    try {
      if (capture.open(path, api)) return std::make_unique<CaptureReader>(std::move(capture));
    } catch (const cv::Exception&) {
      capture.release();
    }
  }
  return nullptr;
}

class Window final : public PreviewWindow {
 public:
  explicit Window(std::string title) : title_(std::move(title)) {
    cv::namedWindow(title_, cv::WINDOW_AUTOSIZE | cv::WINDOW_GUI_NORMAL);
  }
  ~Window() override { cv::destroyWindow(title_); }
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  int Show(const cv::Mat& image) override {
    cv::imshow(title_, image);
    return cv::waitKey(1);
  }

 private:
  std::string title_;
};

// Qt aborts the process when $DISPLAY names no reachable X server, so ask the server first
// (through libxcb, which Qt's X11 platform loads anyway).
bool XServerAnswers() {
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr) return true;  // Wayland: Qt reports that one itself
  void* xcb = ::dlopen("libxcb.so.1", RTLD_NOW | RTLD_LOCAL);
  if (xcb == nullptr) return false;
  using Connect = void* (*)(const char*, int*);
  using HasError = int (*)(void*);
  using Disconnect = void (*)(void*);
  const auto connect = reinterpret_cast<Connect>(::dlsym(xcb, "xcb_connect"));
  const auto has_error = reinterpret_cast<HasError>(::dlsym(xcb, "xcb_connection_has_error"));
  const auto disconnect = reinterpret_cast<Disconnect>(::dlsym(xcb, "xcb_disconnect"));
  if (connect == nullptr || has_error == nullptr || disconnect == nullptr) return false;
  void* connection = connect(display, nullptr);
  const bool ok = has_error(connection) == 0;
  disconnect(connection);
  return ok;
}

std::unique_ptr<PreviewWindow> OpenWindow(const std::string& title) {
  if (!XServerAnswers()) return nullptr;
  return std::make_unique<Window>(title);
}

constexpr OpenCvGuiPlugin kPlugin{OpenVideo, OpenWindow};

}  // namespace
}  // namespace floorbench::cli

extern "C" const floorbench::cli::OpenCvGuiPlugin* FloorbenchOpenCvGui() {
  return &floorbench::cli::kPlugin;
}
