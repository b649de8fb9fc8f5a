// Shared types of floorbench's core: label encoding, statuses, errors.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <numbers>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace floorbench {

// Depth frames are CV_32F metres with 0 meaning "no reading"; rows count from the top.
using DepthImage = cv::Mat1f;
// Label images are CV_8U with the values of Label.
using LabelImage = cv::Mat1b;

// Degrees at the interfaces (options, reports, files), radians inside.
inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;
inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;

// A figure that does not exist: a rate over no pixels, a frame without a fit.
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The text with its ASCII letters lower-cased: file extensions, format names.
std::string AsciiLower(std::string text);

// Milliseconds on the steady clock since start: the timings results report.
double MillisecondsSince(std::chrono::steady_clock::time_point start);

// Freed image-sized buffers stay mapped for the next frame (glibc's mmap and trim thresholds):
// on some VMs each fresh page costs ~15 us, and a frame's labels, residual and histograms are
// hundreds of pages. Called once from main by the CLI and the benchmarks.
void KeepFreedMemoryMapped();

enum class Label : std::uint8_t {
  kInvalid = 0,   // no depth reading
  kGround = 1,    // within the band around the ground model
  kObstacle = 2,  // closer to the camera than the ground model
  kDropOff = 3,   // farther than the ground model: holes, stairs down, table edges
};

constexpr std::uint8_t ToByte(Label label) { return static_cast<std::uint8_t>(label); }

// The one spelling of each label in files and reports: invalid, ground, obstacle, drop_off.
std::string_view LabelName(Label label);
// The label a name spells (LabelName's names only), or nullopt.
std::optional<Label> ParseLabelName(std::string_view name);

// Expected outcomes of a detector, reported in its result rather than thrown.
enum class Status {
  kOk,
  kNoValidDepth,   // every pixel is invalid
  kTooFewPoints,   // not enough valid data to fit a model
  kFitFailed,      // the solver did not converge or returned a non-finite model
  kNoGroundFound,  // no model consistent with a ground plane
  kDegenerate,     // data present but geometrically degenerate
};

std::string_view StatusName(Status status);

// I/O or user-input error at the boundary: the message names the file and the problem. It is one
// line whatever it quotes: control characters of a hostile name or key are shown escaped (\n).
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message);
  explicit InputError(const char* message) : InputError(std::string(message)) {}
};

// What is at `path`: std::filesystem::file_type::not_found when nothing is. Throws InputError
// "PATH: REASON" when the name cannot even be looked up (longer than the file system allows, a
// folder on the way not readable), which std::filesystem's throwing calls report as a
// filesystem_error; every reader of a user's path asks through these.
std::filesystem::file_type PathType(const std::filesystem::path& path);
inline bool PathExists(const std::filesystem::path& path) {
  return PathType(path) != std::filesystem::file_type::not_found;
}
inline bool IsRegularFile(const std::filesystem::path& path) {
  return PathType(path) == std::filesystem::file_type::regular;
}
inline bool IsFolder(const std::filesystem::path& path) {
  return PathType(path) == std::filesystem::file_type::directory;
}

// What every Options::Check() throws: the offending field's key and the problem, never where the
// value came from. The boundary that read the value (a file, a JSON path, a flag) names it, with
// CheckAt or by catching this; uncaught, it is a programmer error.
class OptionError : public std::invalid_argument {
 public:
  OptionError(std::string key, std::string problem)
      : std::invalid_argument(key + ": " + problem),
        key_(std::move(key)),
        problem_(std::move(problem)) {}
  const std::string& key() const { return key_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string key_, problem_;
};

// options.Check(args...), with a failure turned into an InputError that names `source` first.
template <typename Options, typename... Args>
void CheckAt(const Options& options, const std::string& source, const Args&... args) {
  try {
    options.Check(args...);
  } catch (const OptionError& e) {
    throw InputError(source + ": " + e.what());
  }
}

}  // namespace floorbench
