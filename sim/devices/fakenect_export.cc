#include "sim/devices/fakenect_export.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "core/camera.h"
#include "core/depth_io.h"
#include "core/image_io.h"
#include "core/kinect_raw.h"
#include "core/sequence.h"
#include "core/types.h"

namespace floorbench::sim {
namespace {

namespace fs = std::filesystem;

// Not 0: fakenect does not pace the replay while its previous walltime is still 0.
constexpr double kFirstWalltime = 1.0;
constexpr char kDepthHeader[] = "P5 640 480 65535\n";
constexpr char kColourHeader[] = "P6 640 480 255\n";

// TYPE-WALLTIME-TIMESTAMP.EXT as fakenect's record writes it ("%c-%f-%u.%s").
std::string RecordName(char type, double walltime, std::uint32_t timestamp, const char* ext) {
  char name[64];
  std::snprintf(name, sizeof name, "%c-%f-%u.%s", type, walltime, timestamp, ext);
  return name;
}

void CheckSize(const cv::Mat& image, const std::string& path) {
  if (image.cols != kFakenectWidth || image.rows != kFakenectHeight) {
    throw InputError(path + ": is " + std::to_string(image.cols) + "x" +
                     std::to_string(image.rows) +
                     "; a fakenect dump holds only 640x480 (the Kinect's medium resolution)");
  }
}

cv::Mat1w ReadDepthMm(const std::string& path) {
  const cv::Mat1w mm = ReadDepthCounts(path);  // the dataset's millimetres, bit for bit
  CheckSize(mm, path);
  return mm;
}

cv::Mat3b ReadColourRgb(const std::string& path) {
  if (!fs::is_regular_file(path)) throw InputError(path + ": colour frame not found");
  const cv::Mat3b image = ReadColourImage(path);  // grey frames come back as BGR
  CheckSize(image, path);
  cv::Mat3b rgb;
  cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

void WriteFile(const fs::path& path, const std::string& header, const cv::Mat& pixels,
               const std::string& out_dir) {
  std::ofstream out(path, std::ios::binary);
  out << header;
  if (!pixels.empty()) {
    const cv::Mat packed = pixels.isContinuous() ? pixels : pixels.clone();
    out.write(reinterpret_cast<const char*>(packed.data),
              static_cast<std::streamsize>(packed.total() * packed.elemSize()));
  }
  out.close();
  if (!out) throw InputError(out_dir + ": cannot write " + path.filename().string());
}

// The dump's folder while it is written: hidden beside OUT, removed unless committed.
class Staging {
 public:
  explicit Staging(const fs::path& final_path) : final_(final_path) {
    staging_ = final_.parent_path() /
               ("." + final_.filename().string() + ".partial-" + std::to_string(::getpid()));
    std::error_code ec;
    fs::remove_all(staging_, ec);
    fs::create_directories(staging_, ec);
    if (ec)
      throw InputError(final_.string() + ": cannot create the dump folder (" + ec.message() + ")");
  }
  Staging(const Staging&) = delete;
  Staging& operator=(const Staging&) = delete;
  ~Staging() {
    std::error_code ec;
    if (!committed_) fs::remove_all(staging_, ec);
  }
  const fs::path& Dir() const { return staging_; }
  void Commit() {
    std::error_code ec;
    if (fs::is_directory(final_, ec)) fs::remove(final_, ec);  // empty: checked before
    fs::rename(staging_, final_, ec);
    if (ec)
      throw InputError(final_.string() + ": cannot move the dump into place (" + ec.message() +
                       ")");
    committed_ = true;
  }

 private:
  fs::path final_, staging_;
  bool committed_ = false;
};

// A file, or a folder with files in it, is refused; the absolute path is where the dump goes.
fs::path CheckOut(const std::string& out_dir) {
  CheckNewFolder(out_dir, "OUT");
  fs::path out = fs::absolute(fs::path(out_dir)).lexically_normal();
  if (out.filename().empty()) out = out.parent_path();  // "out/" is the folder "out"
  return out;
}

// Whether to write colour records: the rule every source follows (SequenceColourCamera), and a
// camera fakenect can replay, checked before anything is written.
bool ExportsColour(const Sequence& sequence, const fs::path& dataset, bool rgb) {
  if (!rgb) return false;
  const std::optional<CameraIntrinsics> camera = SequenceColourCamera(sequence, dataset.string());
  if (!camera) return false;
  if (camera->width != kFakenectWidth || camera->height != kFakenectHeight) {
    throw InputError((dataset / "sequence.json").string() + ": the RGB camera is " +
                     std::to_string(camera->width) + "x" + std::to_string(camera->height) +
                     "; a fakenect dump holds only 640x480 colour (export it with --no-rgb)");
  }
  return true;
}

// Seconds from frame 0 to each frame: 1/fps a frame when fps is given, else the frames' time_s,
// which must increase for the replay's clock to run forward.
std::vector<double> FrameTimes(const Sequence& sequence, const std::optional<double>& fps,
                               const fs::path& dataset) {
  std::vector<double> times;
  times.reserve(sequence.frames.size());
  for (std::size_t i = 0; i < sequence.frames.size(); ++i) {
    if (fps) {
      times.push_back(static_cast<double>(i) / *fps);
      continue;
    }
    const double t = sequence.frames[i].time_s - sequence.frames[0].time_s;
    if (i > 0 && !(t > times.back())) {
      char why[160];
      std::snprintf(why, sizeof why,
                    ": frames[%zu].time_s (%g s) is not after frames[%zu]'s (%g s); give --fps to "
                    "space the replay evenly",
                    i, sequence.frames[i].time_s, i - 1, sequence.frames[i - 1].time_s);
      throw InputError((dataset / "sequence.json").string() + why);
    }
    times.push_back(t);
  }
  return times;
}

}  // namespace

void FakenectExportOptions::Check() const {
  if (fps && !(*fps > 0 && *fps <= 1000)) throw OptionError("fps", "must be in (0, 1000]");
}

FakenectExportSummary ExportFakenect(const std::string& dataset_dir, const std::string& out_dir,
                                     const FakenectExportOptions& options) {
  options.Check();
  const fs::path dataset(dataset_dir);
  if (!fs::is_directory(dataset)) throw InputError(dataset_dir + ": no such dataset folder");
  const Sequence sequence = ReadSequence((dataset / "sequence.json").string());
  const CameraIntrinsics& k = sequence.depth_camera;
  if (k.width != kFakenectWidth || k.height != kFakenectHeight) {
    throw InputError((dataset / "sequence.json").string() + ": depth_camera is " +
                     std::to_string(k.width) + "x" + std::to_string(k.height) +
                     "; a fakenect dump holds only 640x480 (the Kinect's medium resolution)");
  }
  if (sequence.frames.empty()) throw InputError(dataset_dir + ": the dataset has no frames");
  const fs::path out = CheckOut(out_dir);
  const bool colour = ExportsColour(sequence, dataset, options.rgb);
  const std::vector<double> times = FrameTimes(sequence, options.fps, dataset);
  Staging staging(out);
  FakenectExportSummary summary;
  std::string index;
  for (std::size_t i = 0; i < sequence.frames.size(); ++i) {
    const std::string name = FrameFileName(sequence.frames[i].index);
    // fakenect sleeps the walltime differences: the replay runs at the dataset's pace.
    const double walltime = kFirstWalltime + times[i];
    // The 32-bit device clock wraps as a Kinect's does; the cast keeps the low 32 bits.
    const auto ticks = static_cast<std::uint64_t>(std::llround(times[i] * kKinectClockHz));
    const auto timestamp = static_cast<std::uint32_t>(options.first_timestamp + ticks);
    // Colour first: when the depth record arrives its own frame's colour is the newest.
    if (colour) {
      const cv::Mat3b rgb = ReadColourRgb((dataset / "rgb" / name).string());
      const std::string file = RecordName('r', walltime, timestamp, "ppm");
      WriteFile(staging.Dir() / file, kColourHeader, rgb, out_dir);
      index += file + "\n";
      ++summary.rgb_frames;
    }
    const cv::Mat1w raw = MillimetresToKinectRaw(ReadDepthMm((dataset / "depth" / name).string()));
    const std::string file = RecordName('d', walltime, timestamp, "pgm");
    WriteFile(staging.Dir() / file, kDepthHeader, raw, out_dir);
    index += file + "\n";
    ++summary.frames;
  }
  WriteFile(staging.Dir() / "INDEX.txt", index, cv::Mat(), out_dir);
  staging.Commit();
  summary.files = summary.frames + summary.rgb_frames + 1;
  summary.seconds = times.back();
  return summary;
}

}  // namespace floorbench::sim
