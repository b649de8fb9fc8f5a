#include "sim/devices/openni2_driver_content.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <utility>
#include <vector>

#include "core/depth_io.h"
#include "core/image_io.h"
#include "core/sequence.h"
#include "core/types.h"
#include "sim/live_renderer.h"
#include "sim/recipe.h"

namespace floorbench::sim {
namespace {

namespace fs = std::filesystem;

// A Kinect's depth range tops out near 10 m; PS1080 reports 10000 as MAX_VALUE.
constexpr int kKinectMaxDepthMm = 10000;

int ParseInt(const std::string& key, const std::string& value, int min) {
  char* end = nullptr;
  const long v = std::strtol(value.c_str(), &end, 10);
  if (value.empty() || *end != '\0' || v < min || v > 1000000)
    throw InputError(std::string(kSimUriPrefix) + " " + key + "=" + value +
                     ": not an integer >= " + std::to_string(min));
  return static_cast<int>(v);
}

double ParsePositive(const std::string& key, const std::string& value) {
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || *end != '\0' || !(v > 0) || v > 16)
    throw InputError(std::string(kSimUriPrefix) + " " + key + "=" + value +
                     ": not a number in (0, 16]");
  return v;
}

bool ParseBool(const std::string& key, const std::string& value) {
  if (value == "1") return true;
  if (value == "0") return false;
  throw InputError(std::string(kSimUriPrefix) + " " + key + "=" + value + ": not 0 or 1");
}

void SetKey(SimDeviceSpec* s, const std::string& key, const std::string& value) {
  if (key == "dataset") {
    s->dataset = value;
  } else if (key == "recipe") {
    s->recipe = value;
  } else if (key == "scenes") {
    s->scenes_dir = value;
  } else if (key == "max_frames") {
    s->max_frames = ParseInt(key, value, 0);
  } else if (key == "scale") {
    s->scale = ParsePositive(key, value);
  } else if (key == "fps") {
    s->fps = ParseInt(key, value, 1);
  } else if (key == "drop_after") {
    s->drop_after = ParseInt(key, value, 1);
  } else if (key == "loop") {
    s->loop = ParseBool(key, value);
  } else if (key == "colour" || key == "color") {
    s->colour = ParseBool(key, value);
  } else {
    throw InputError(std::string(kSimUriPrefix) + " unknown key '" + key +
                     "' (dataset, recipe, scenes, max_frames, scale, fps, drop_after, loop, "
                     "colour)");
  }
}

cv::Mat3b BgrToRgb(const cv::Mat& bgr) {
  cv::Mat3b rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

std::string Size(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// The frames are served at the camera's size (or half of it): any other size is refused here.
void CheckSize(const cv::Mat& frame, const CameraIntrinsics& k, const std::string& path,
               const char* camera) {
  if (frame.cols != k.width || frame.rows != k.height)
    throw InputError(path + ": " + Size(frame.cols, frame.rows) + ", but sequence.json's " +
                     camera + " camera is " + Size(k.width, k.height));
}

bool SameCamera(const CameraIntrinsics& a, const CameraIntrinsics& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy;
}

// A rendered dataset folder, every frame decoded once at open.
class DatasetContent : public SimContent {
 public:
  DatasetContent(const std::string& folder, bool colour) {
    const fs::path dir(folder);
    const Sequence seq = ReadSequence((dir / "sequence.json").string());
    intrinsics_ = seq.depth_camera;
    // The dataset source's rule: colour only from one non-grey camera shared by every shot.
    if (colour) rgb_intrinsics_ = SequenceColourCamera(seq, folder);
    for (const SequenceFrame& f : seq.frames) {
      const std::string depth_path = (dir / "depth" / FrameFileName(f.index)).string();
      depth_.push_back(ReadDepthCounts(depth_path));
      CheckSize(depth_.back(), intrinsics_, depth_path, "depth");
      if (!rgb_intrinsics_) continue;
      const std::string rgb_path = (dir / "rgb" / FrameFileName(f.index)).string();
      rgb_.push_back(ReadRgbPng(rgb_path));
      CheckSize(rgb_.back(), *rgb_intrinsics_, rgb_path, "colour");
    }
    if (depth_.empty()) throw InputError(folder + ": the dataset has no frames");
    for (const cv::Mat1w& d : depth_) {
      double max = 0;
      cv::minMaxLoc(d, nullptr, &max);
      max_depth_ = std::max(max_depth_, static_cast<int>(max) + 1);
    }
  }

  int frames() const override { return static_cast<int>(depth_.size()); }
  const CameraIntrinsics& depth_intrinsics() const override { return intrinsics_; }
  std::optional<CameraIntrinsics> rgb_intrinsics() const override { return rgb_intrinsics_; }
  int max_depth_mm() const override { return std::min(max_depth_, 65534); }
  void Get(int i, cv::Mat1w* depth_mm, cv::Mat3b* rgb) override {
    *depth_mm = depth_[i];
    if (rgb != nullptr && !rgb_.empty()) *rgb = rgb_[i];
  }

 private:
  static cv::Mat3b ReadRgbPng(const std::string& path) { return BgrToRgb(ReadColourImage(path)); }

  CameraIntrinsics intrinsics_;
  std::optional<CameraIntrinsics> rgb_intrinsics_;
  std::vector<cv::Mat1w> depth_;
  std::vector<cv::Mat3b> rgb_;
  int max_depth_ = kKinectMaxDepthMm;
};

// A recipe rendered frame by frame, in the device's frame thread.
class RecipeContent : public SimContent {
 public:
  explicit RecipeContent(const SimDeviceSpec& spec) {
    const Recipe recipe = LiveRecipe(spec.recipe, spec.scenes_dir);
    // As for datasets: grey frames are no colour stream, and one stream needs one camera.
    const bool colour = spec.colour && recipe.rgb && !recipe.rgb_grey;
    if (colour) {
      for (const RecipeShot& shot : recipe.shots) {
        if (!SameCamera(shot.rig.rgb.intrinsics, recipe.shots.front().rig.rgb.intrinsics))
          throw InputError(spec.recipe + ": its shots' RGB cameras differ; one colour stream " +
                           "needs one");
      }
    }
    renderer_ = std::make_unique<LiveRenderer>(recipe, Options(spec, colour));
    if (renderer_->frames() <= 0) throw InputError(spec.recipe + ": the recipe has no frames");
  }

  int frames() const override { return renderer_->frames(); }
  const CameraIntrinsics& depth_intrinsics() const override {
    return renderer_->depth_intrinsics();
  }
  std::optional<CameraIntrinsics> rgb_intrinsics() const override {
    return renderer_->rgb_intrinsics();
  }
  int max_depth_mm() const override { return kKinectMaxDepthMm; }
  void Get(int i, cv::Mat1w* depth_mm, cv::Mat3b* rgb) override {
    const LiveFrame f = renderer_->Render(i);
    *depth_mm = DepthToCounts(f.depth);  // as WriteDepthPng: live and dataset frames agree
    if (rgb != nullptr && !f.rgb.empty()) *rgb = BgrToRgb(f.rgb);
  }

 private:
  static MakeOptions Options(const SimDeviceSpec& spec, bool colour) {
    MakeOptions o;
    o.scenes_dir = spec.scenes_dir;
    o.max_frames = spec.max_frames;
    o.scale = spec.scale;
    o.rgb = colour;
    CheckAt(o, spec.recipe);
    return o;
  }

  std::unique_ptr<LiveRenderer> renderer_;
};

}  // namespace

SimDeviceSpec ParseSimDeviceSpec(const std::string& spec) {
  SimDeviceSpec s;
  std::stringstream in(spec);
  std::string item;
  while (std::getline(in, item, ',')) {
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError(std::string(kSimUriPrefix) + " '" + item + "': not KEY=VALUE");
    SetKey(&s, item.substr(0, eq), item.substr(eq + 1));
  }
  if (s.dataset.empty() == s.recipe.empty())
    throw InputError(std::string(kSimUriPrefix) + spec + ": give dataset=DIR or recipe=NAME");
  return s;
}

std::unique_ptr<SimContent> LoadSimContent(const SimDeviceSpec& spec) {
  if (!spec.dataset.empty()) return std::make_unique<DatasetContent>(spec.dataset, spec.colour);
  return std::make_unique<RecipeContent>(spec);
}

}  // namespace floorbench::sim
