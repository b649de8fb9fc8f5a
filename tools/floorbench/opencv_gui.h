// OpenCV's videoio and highgui, from a plugin the CLI loads on demand. With FFmpeg, GStreamer and
// Qt they are about 120 of the 280 shared libraries a process would otherwise load at every start
// (0.28 s instead of 0.41 s under ASan), and only `homography --video` and `live --show` use them.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace floorbench::cli {

// Frames of a video file (FFmpeg, then OpenCV's MJPEG reader) or an image pattern (%06d.png).
class VideoReader {
 public:
  virtual ~VideoReader() = default;
  virtual bool Grab() = 0;                // skips a frame; false at the end
  virtual bool Read(cv::Mat* frame) = 0;  // false at the end
  virtual double FrameCount() const = 0;  // as the container says; 0 if unknown
};

class PreviewWindow {
 public:
  virtual ~PreviewWindow() = default;
  virtual int Show(const cv::Mat& image) = 0;  // the key pressed meanwhile, or -1
};

// What the plugin exports, as FloorbenchOpenCvGui().
struct OpenCvGuiPlugin {
  // nullptr when no backend opens `path`.
  std::unique_ptr<VideoReader> (*open_video)(const std::string& path, bool pattern);
  // nullptr when $DISPLAY names an X server that does not answer.
  std::unique_ptr<PreviewWindow> (*open_window)(const std::string& title);
};

// Loads the plugin once (it stays loaded); throws InputError naming it if it cannot be loaded.
const OpenCvGuiPlugin& OpenCvGui();

}  // namespace floorbench::cli

extern "C" const floorbench::cli::OpenCvGuiPlugin* FloorbenchOpenCvGui();
