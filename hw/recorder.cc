#include "hw/recorder.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/depth_io.h"

namespace floorbench::hw {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

constexpr char kHeader[] = "index,source_index,timestamp_s,depth,rgb";

std::string FrameName(const char* sub, int i) { return std::string(sub) + "/" + FrameFileName(i); }

std::string NowIso() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

void CreateEmptyFolder(const std::string& folder) {
  CheckNewFolder(folder, "a recording");
  std::error_code ec;
  fs::create_directories(fs::path(folder) / "depth", ec);
  if (ec) throw InputError(folder + ": cannot create the recording folder: " + ec.message());
}

}  // namespace

FolderRecorder::FolderRecorder(const std::string& folder, const SourceInfo& source)
    : folder_(folder), source_(source), started_(NowIso()) {
  CreateEmptyFolder(folder);
  try {
    Start();
  } catch (...) {
    std::error_code ec;
    fs::remove_all(folder, ec);  // a recording that never started leaves nothing behind
    throw;
  }
}

void FolderRecorder::Start() {
  const std::string& folder = folder_;
  const SourceInfo& source = source_;
  if (source.colour_intrinsics) fs::create_directories(fs::path(folder) / "rgb");
  WriteIntrinsics(source.depth_intrinsics, (fs::path(folder) / "intrinsics.yaml").string());
  if (source.colour_intrinsics) {
    WriteIntrinsics(*source.colour_intrinsics, (fs::path(folder) / "rgb_intrinsics.yaml").string());
  }
  WriteManifest(false, "");
  // The header appears whole (a killed run never leaves a frames.csv without one); lines append.
  const std::string index = (fs::path(folder) / "frames.csv").string();
  WriteTextAtomic(std::string(kHeader) + "\n", index);
  index_ = std::fopen(index.c_str(), "a");
  if (index_ == nullptr) throw InputError(index + ": cannot be written: " + std::strerror(errno));
}

FolderRecorder::~FolderRecorder() {
  try {
    Close("interrupted");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "floorbench: %s: closing the recording: %s\n", folder_.c_str(), e.what());
  }
}

void FolderRecorder::Write(const Frame& frame) {
  if (closed_) throw std::logic_error("FolderRecorder::Write after Close");
  const std::string depth = FrameName("depth", frames_);
  std::vector<std::pair<cv::Mat, std::string>> images = {
      {frame.depth_mm, (fs::path(folder_) / depth).string()}};
  std::string rgb;
  if (!frame.colour.empty() && source_.colour_intrinsics) {
    rgb = FrameName("rgb", frames_);
    images.push_back({frame.colour, (fs::path(folder_) / rgb).string()});
  }
  WriteImagesAtomic(images);
  // The line goes out only once its files are whole: a reader never sees a listed, missing frame.
  std::fprintf(index_, "%d,%lld,%.6f,%s,%s\n", frames_, static_cast<long long>(frame.source_index),
               frame.timestamp_s, depth.c_str(), rgb.c_str());
  if (std::fflush(index_) != 0) {
    throw InputError(folder_ + "/frames.csv: cannot be written: " + std::strerror(errno));
  }
  ++frames_;
}

void FolderRecorder::Close(const std::string& end) {
  if (closed_) return;
  closed_ = true;
  if (index_ != nullptr) {
    std::fflush(index_);
    ::fdatasync(::fileno(index_));
    std::fclose(index_);
    index_ = nullptr;
  }
  WriteManifest(true, end);
}

void FolderRecorder::WriteManifest(bool complete, const std::string& end) const {
  Json manifest = {{"format", kRecordingFormat},
                   {"source", {{"kind", source_.kind}, {"name", source_.name}}},
                   {"intrinsics_from", source_.intrinsics_from},
                   {"colour_registered", source_.colour_registered},
                   {"fps", source_.fps},
                   {"started", started_},
                   {"complete", complete},
                   {"frames", frames_},
                   {"end", end}};
  WriteTextAtomic(manifest.dump(2) + "\n", (fs::path(folder_) / "recording.json").string());
}

namespace {

// One frames.csv line; throws InputError naming the line.
RecordedFrame ParseLine(const std::string& line, const std::string& where) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.push_back("");
  if (cells.size() != 5) throw InputError(where + ": expected 5 comma-separated fields");
  RecordedFrame f;
  try {
    std::size_t used[3] = {0, 0, 0};
    f.index = std::stoi(cells[0], &used[0]);
    f.source_index = std::stoll(cells[1], &used[1]);
    f.timestamp_s = std::stod(cells[2], &used[2]);
    for (int k = 0; k < 3; ++k) {
      if (used[k] != cells[k].size()) throw std::invalid_argument("trailing characters");
    }
  } catch (const std::exception&) {
    throw InputError(where + ": index, source_index and timestamp_s must be numbers");
  }
  f.depth = cells[3];
  f.rgb = cells[4];
  for (const std::string* path : {&f.depth, &f.rgb}) {
    const fs::path p(*path);
    if (p.is_absolute() || path->find("..") != std::string::npos) {
      throw InputError(where + ": " + *path + " leaves the recording folder");
    }
  }
  if (f.depth.empty()) throw InputError(where + ": no depth file");
  return f;
}

}  // namespace

Recording ReadRecording(const std::string& folder) {
  const std::string manifest_path = (fs::path(folder) / "recording.json").string();
  std::ifstream manifest_file(manifest_path);
  if (!manifest_file) throw InputError(manifest_path + ": not found (not a recording folder)");
  Recording recording;
  try {
    const Json m = Json::parse(manifest_file);
    if (m.at("format").get<std::string>() != kRecordingFormat) {
      throw InputError(manifest_path + ": format is not " + std::string(kRecordingFormat));
    }
    recording.source.kind = m.at("source").at("kind").get<std::string>();
    recording.source.name = m.at("source").at("name").get<std::string>();
    recording.source.intrinsics_from = m.value("intrinsics_from", "");
    recording.source.colour_registered = m.value("colour_registered", false);
    recording.source.fps = m.value("fps", 30.0);
    recording.complete = m.at("complete").get<bool>();
    recording.end = m.value("end", "");
  } catch (const Json::exception& e) {
    throw InputError(manifest_path + ": " + e.what());
  }
  recording.source.depth_intrinsics =
      ReadIntrinsics((fs::path(folder) / "intrinsics.yaml").string());
  const fs::path rgb_intrinsics = fs::path(folder) / "rgb_intrinsics.yaml";
  if (PathExists(rgb_intrinsics))
    recording.source.colour_intrinsics = ReadIntrinsics(rgb_intrinsics);
  const std::string index_path = (fs::path(folder) / "frames.csv").string();
  std::ifstream index(index_path, std::ios::binary);
  if (!index) throw InputError(index_path + ": not found");
  std::stringstream whole;
  whole << index.rdbuf();
  const std::string text = whole.str();
  std::size_t start = 0;
  int line_number = 0;
  while (start < text.size()) {
    const std::size_t newline = text.find('\n', start);
    if (newline == std::string::npos) break;  // the run ended while writing this line
    const std::string line = text.substr(start, newline - start);
    start = newline + 1;
    ++line_number;
    const std::string where = index_path + ":" + std::to_string(line_number);
    if (line_number == 1) {
      if (line != kHeader) throw InputError(where + ": header is not " + std::string(kHeader));
      continue;
    }
    RecordedFrame f = ParseLine(line, where);
    for (const std::string& file : {f.depth, f.rgb}) {
      if (!file.empty() && !IsRegularFile(fs::path(folder) / file)) {
        throw InputError(where + ": " + file + " is missing");
      }
    }
    recording.frames.push_back(std::move(f));
  }
  if (line_number == 0) throw InputError(index_path + ": empty (no header)");
  recording.source.frames = static_cast<int>(recording.frames.size());
  return recording;
}

}  // namespace floorbench::hw
