#include "core/depth_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "core/image_io.h"
#include "core/vectorise.h"

namespace floorbench {
namespace fs = std::filesystem;
namespace {

// (content, path) pairs through WriteFilesAtomic, each written by write(content, temp).
template <typename Content, typename Write>
void WriteEachAtomic(const std::vector<std::pair<Content, std::string>>& outputs, Write write) {
  std::vector<std::string> paths;
  for (const auto& output : outputs) paths.push_back(output.second);
  WriteFilesAtomic(
      paths, [&](std::size_t i, const std::string& temp) { return write(outputs[i].first, temp); });
}

}  // namespace

void DepthReadOptions::Check() const {
  if (!std::isfinite(depth_scale) || depth_scale <= 0.0) {
    throw OptionError("depth_scale", "must be a positive number of counts per metre");
  }
}

namespace {

// The file checks every depth reader makes, and the decoded image.
cv::Mat ReadDepthRaw(const std::string& path, std::string* ext) {
  if (!PathExists(path)) throw InputError(path + ": file not found");
  if (!IsRegularFile(path)) throw InputError(path + ": not a regular file");
  *ext = AsciiLower(fs::path(path).extension().string());
  if (*ext != ".png" && *ext != ".exr") {
    throw InputError(path + ": unsupported depth format (use 16-bit PNG or float32 EXR)");
  }
  const cv::Mat raw = ReadImage(path);
  if (raw.channels() != 1) {
    throw InputError(path + ": depth must have one channel, this image has " +
                     std::to_string(raw.channels()));
  }
  if (*ext == ".png" && raw.depth() != CV_16U) {
    throw InputError(path + ": depth PNG must be 16-bit, this one is " +
                     (raw.depth() == CV_8U ? std::string("8-bit") : std::string("not 16-bit")));
  }
  if (*ext == ".exr" && raw.depth() != CV_32F) {
    throw InputError(path + ": depth EXR must be float32 metres");
  }
  return raw;
}

}  // namespace

DepthImage ReadDepth(const std::string& path, const DepthReadOptions& options) {
  CheckAt(options, path);
  std::string ext;
  const cv::Mat raw = ReadDepthRaw(path, &ext);
  DepthImage depth(raw.rows, raw.cols);
  if (ext == ".png") {
    raw.convertTo(depth, CV_32F, 1.0 / options.depth_scale);
    return depth;
  }
  for (int r = 0; r < raw.rows; ++r) {
    const float* in = raw.ptr<float>(r);
    float* out = depth.ptr<float>(r);
    for (int c = 0; c < raw.cols; ++c) out[c] = (std::isfinite(in[c]) && in[c] > 0.f) ? in[c] : 0.f;
  }
  return depth;
}

cv::Mat1w ReadDepthCounts(const std::string& path) {
  std::string ext;
  const cv::Mat raw = ReadDepthRaw(path, &ext);
  if (ext != ".png") throw InputError(path + ": depth counts come from a 16-bit PNG, not " + ext);
  return raw;
}

LabelImage ReadLabels(const std::string& path) {
  if (!IsRegularFile(path)) throw InputError(path + ": label image not found");
  const cv::Mat raw = ReadImage(path);
  if (raw.type() != CV_8UC1) throw InputError(path + ": labels must be an 8-bit, 1-channel PNG");
  double max_value = 0;
  cv::minMaxLoc(raw, nullptr, &max_value);
  if (max_value > 3) {
    throw InputError(path + ": label " + std::to_string(static_cast<int>(max_value)) +
                     " is not one of 0 (no surface), 1 ground, 2 obstacle, 3 drop-off");
  }
  return raw;
}

void CheckDepthSize(const DepthImage& depth, const CameraIntrinsics& k, const std::string& path) {
  if (depth.cols != k.width || depth.rows != k.height) {
    throw InputError(path + ": frame is " + std::to_string(depth.cols) + "x" +
                     std::to_string(depth.rows) + " but the intrinsics say " +
                     std::to_string(k.width) + "x" + std::to_string(k.height));
  }
}

int CountValid(const DepthImage& depth) { return cv::countNonZero(depth > 0.f); }

cv::Mat1w DepthToCounts(const DepthImage& depth, double depth_scale) {
  cv::Mat1w out(depth.rows, depth.cols);
  for (int r = 0; r < depth.rows; ++r) {
    for (int c = 0; c < depth.cols; ++c) {
      const double counts = RoundHalfAway(depth(r, c) * depth_scale);
      out(r, c) = (counts > 0 && counts <= 65535) ? static_cast<std::uint16_t>(counts) : 0;
    }
  }
  return out;
}

void WriteDepthPng(const DepthImage& depth, const std::string& path, double depth_scale) {
  WriteImageAtomic(DepthToCounts(depth, depth_scale), path);
}

namespace {

// A hidden temporary name beside `path` with its extension (writers pick formats by it).
std::string TemporaryPathFor(const std::string& path) {
  const fs::path p(path);
  const std::string name =
      "." + p.stem().string() + ".tmp" + std::to_string(::getpid()) + p.extension().string();
  return (p.parent_path() / name).string();
}

}  // namespace

void WriteFilesAtomic(const std::vector<std::string>& paths,
                      const std::function<bool(std::size_t, const std::string&)>& write) {
  std::vector<std::string> temps;
  auto remove_temps = [&] {
    std::error_code ec;
    for (const std::string& tmp : temps) fs::remove(tmp, ec);
  };
  auto fail = [&](const std::string& path, const std::string& reason) {
    remove_temps();
    throw InputError(path + ": cannot be written" + (reason.empty() ? "" : " (" + reason + ")"));
  };
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const std::string& path = paths[i];
    const fs::path parent = fs::path(path).parent_path();
    std::error_code ec;
    if (!parent.empty() && !fs::is_directory(parent, ec)) fail(path, "no such folder");
    if (fs::is_directory(path, ec)) fail(path, "is a folder");
    temps.push_back(TemporaryPathFor(path));
    bool written = false;
    try {
      written = write(i, temps.back());
    } catch (...) {
      remove_temps();
      throw;
    }
    if (!written) fail(path, "");
  }
  for (std::size_t i = 0; i < paths.size(); ++i) {
    std::error_code ec;
    fs::rename(temps[i], paths[i], ec);
    if (ec) fail(paths[i], ec.message());
  }
}

void WriteFileAtomic(const std::string& path,
                     const std::function<bool(const std::string&)>& write) {
  WriteFilesAtomic({path}, [&](std::size_t, const std::string& temp) { return write(temp); });
}

void WriteImageAtomic(const cv::Mat& image, const std::string& path) {
  WriteImagesAtomic({{image, path}});
}

void WriteImagesAtomic(const std::vector<std::pair<cv::Mat, std::string>>& images) {
  for (const auto& [image, path] : images) {
    if (const auto problem = ImageWriteProblem(image, path)) {
      throw InputError(path + ": cannot be written (" + *problem + ")");
    }
  }
  WriteEachAtomic(images, [](const cv::Mat& image, const std::string& temp) {
    return WriteImageFile(image, temp);
  });
}

void WriteTextAtomic(const std::string& bytes, const std::string& path) {
  WriteTextsAtomic({{bytes, path}});
}

void WriteTextsAtomic(const std::vector<std::pair<std::string, std::string>>& files) {
  WriteEachAtomic(files, [](const std::string& bytes, const std::string& temp) {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    return static_cast<bool>(out);
  });
}

bool IsTumFolder(const std::string& folder) {
  return IsRegularFile(fs::path(folder) / "depth.txt");
}

// TUM RGB-D's lists: "timestamp filename" lines, '#' comments, names relative to the folder.
std::vector<TimedFrame> ReadTumList(const std::string& folder, const std::string& list_name) {
  const fs::path list = fs::path(folder) / list_name;
  std::ifstream in(list);
  if (!in) throw InputError(list.string() + ": cannot be read");
  const fs::path root = fs::weakly_canonical(folder);
  std::vector<TimedFrame> frames;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string name;
    double stamp = 0;
    if (!(fields >> stamp >> name) || !std::isfinite(stamp)) {
      throw InputError(list.string() + ": line " + std::to_string(number) +
                       " is not 'timestamp filename'");
    }
    std::error_code ec;  // a name too long for the file system is the list's fault, not ours
    const fs::path file = fs::weakly_canonical(root / name, ec);
    if (ec) {
      throw InputError(list.string() + ": line " + std::to_string(number) + " names '" +
                       name.substr(0, 60) + (name.size() > 60 ? "...'" : "'") + " (" +
                       ec.message() + ")");
    }
    const auto [end, unused] = std::mismatch(root.begin(), root.end(), file.begin(), file.end());
    if (end != root.end() || fs::path(name).is_absolute()) {
      throw InputError(list.string() + ": line " + std::to_string(number) + " names '" + name +
                       "' outside the folder");
    }
    frames.push_back({stamp, file.string()});
  }
  return frames;
}

std::vector<FramePair> AssociateTumFrames(const std::string& folder, double max_difference_s) {
  const std::vector<TimedFrame> depth = ReadTumList(folder, "depth.txt");
  std::vector<TimedFrame> rgb = ReadTumList(folder, "rgb.txt");
  std::stable_sort(rgb.begin(), rgb.end(),
                   [](const TimedFrame& a, const TimedFrame& b) { return a.stamp_s < b.stamp_s; });
  struct Candidate {
    double difference;
    std::size_t d, r;
  };
  std::vector<Candidate> candidates;
  for (std::size_t d = 0; d < depth.size(); ++d) {
    const double t = depth[d].stamp_s;
    auto it = std::lower_bound(rgb.begin(), rgb.end(), t - max_difference_s,
                               [](const TimedFrame& f, double s) { return f.stamp_s < s; });
    for (; it != rgb.end() && it->stamp_s < t + max_difference_s; ++it) {
      // Strictly closer than the limit, at both ends, as associate.py has it.
      const double difference = std::abs(it->stamp_s - t);
      if (difference < max_difference_s) {
        candidates.push_back({difference, d, static_cast<std::size_t>(it - rgb.begin())});
      }
    }
  }
  std::stable_sort(
      candidates.begin(), candidates.end(),
      [](const Candidate& a, const Candidate& b) { return a.difference < b.difference; });
  std::vector<bool> depth_used(depth.size()), rgb_used(rgb.size());
  std::vector<std::pair<std::size_t, std::size_t>> chosen;
  for (const Candidate& c : candidates) {
    if (depth_used[c.d] || rgb_used[c.r]) continue;
    depth_used[c.d] = rgb_used[c.r] = true;
    chosen.emplace_back(c.d, c.r);
  }
  std::sort(chosen.begin(), chosen.end());
  std::vector<FramePair> pairs;
  for (const auto& [d, r] : chosen) pairs.push_back({depth[d], rgb[r]});
  return pairs;
}

std::vector<std::string> ListDepthFrames(const std::string& folder) {
  if (!IsFolder(folder)) throw InputError(folder + ": not a folder");
  if (IsTumFolder(folder)) {
    std::vector<std::string> frames;
    for (TimedFrame& f : ReadTumList(folder, "depth.txt")) frames.push_back(std::move(f.path));
    return frames;
  }
  std::vector<std::string> frames;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string ext = AsciiLower(entry.path().extension().string());
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && !name.starts_with(".") && (ext == ".png" || ext == ".exr")) {
      frames.push_back(entry.path().string());
    }
  }
  std::sort(frames.begin(), frames.end());
  return frames;
}

std::string FrameFileName(int index, const std::string& extension) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d.", index);
  return name + extension;
}

bool SamePath(const std::string& a, const std::string& b) {
  std::error_code ec;
  return !a.empty() && !b.empty() && fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

void CheckNewFolder(const std::string& folder, const std::string& what) {
  std::error_code ec;
  if (!fs::exists(folder, ec)) return;
  if (!fs::is_directory(folder, ec) || !fs::is_empty(folder, ec)) {
    throw InputError(folder + ": " + what + " must name a new or empty folder");
  }
}

}  // namespace floorbench
