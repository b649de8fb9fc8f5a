// Datasets and recordings as sources: the frames a run recorded or the simulator rendered, served
// in order with their timestamps, so that recorded runs are segmented like live ones.
#include <filesystem>

#include "core/depth_io.h"
#include "core/image_io.h"
#include "core/sequence.h"
#include "hw/depth_source.h"
#include "hw/recorder.h"

namespace floorbench::hw {
namespace {

namespace fs = std::filesystem;

struct FolderFrame {
  std::int64_t source_index = -1;
  double timestamp_s = 0;
  std::string depth, rgb;  // absolute paths; rgb empty without colour
};

class FolderSource : public DepthSource {
 public:
  // Refuses, before anyone writes anything, intrinsics of another size than the frames'.
  FolderSource(SourceInfo info, std::vector<FolderFrame> frames)
      : info_(std::move(info)), frames_(std::move(frames)) {
    info_.frames = static_cast<int>(frames_.size());
    if (frames_.empty()) return;
    const cv::Mat1w first = ReadDepthCounts(frames_[0].depth);
    CheckDepthSize(cv::Mat1f(first.size()), info_.depth_intrinsics,
                   frames_[0].depth + " (intrinsics from " + info_.intrinsics_from + ")");
  }
  const SourceInfo& Info() const override { return info_; }

  ReadStatus Read(Frame* frame, std::string* /*message*/) override {
    if (next_ >= frames_.size()) return ReadStatus::kEnd;
    const FolderFrame& f = frames_[next_];
    frame->index = static_cast<int>(next_++);
    frame->source_index = f.source_index;
    frame->timestamp_s = f.timestamp_s;
    frame->depth_mm = ReadDepthCounts(f.depth);
    CheckDepthSize(cv::Mat1f(frame->depth_mm.size()), info_.depth_intrinsics, f.depth);
    frame->colour.release();
    if (!f.rgb.empty()) frame->colour = ReadColourImage(f.rgb);
    return ReadStatus::kFrame;
  }

 private:
  SourceInfo info_;
  std::vector<FolderFrame> frames_;
  std::size_t next_ = 0;
};

// A calibration file given by the user wins over what the folder says.
void OverrideIntrinsics(const SourceOptions& options, SourceInfo* info) {
  if (options.intrinsics_path.empty()) return;
  info->depth_intrinsics = ReadIntrinsics(options.intrinsics_path);
  info->intrinsics_from = options.intrinsics_path;
}

std::string FrameFile(const fs::path& folder, const char* sub, int i) {
  return (folder / sub / FrameFileName(i)).string();
}

std::unique_ptr<DepthSource> OpenDataset(const fs::path& folder, const SourceOptions& options) {
  const Sequence sequence = ReadSequence((folder / "sequence.json").string());
  SourceInfo info;
  info.kind = "dataset";
  info.name = folder.string();
  info.depth_intrinsics = sequence.depth_camera;
  info.intrinsics_from = (folder / "sequence.json").string();
  if (options.colour) info.colour_intrinsics = SequenceColourCamera(sequence, folder.string());
  const bool rgb = info.colour_intrinsics.has_value();
  if (sequence.frames.size() > 1) {
    info.fps = 1.0 / (sequence.frames[1].time_s - sequence.frames[0].time_s);
  }
  std::vector<FolderFrame> frames;
  for (const SequenceFrame& f : sequence.frames) {
    frames.push_back({f.index, f.time_s, FrameFile(folder, "depth", f.index),
                      rgb ? FrameFile(folder, "rgb", f.index) : ""});
  }
  OverrideIntrinsics(options, &info);
  return std::make_unique<FolderSource>(info, std::move(frames));
}

std::unique_ptr<DepthSource> OpenRecording(const fs::path& folder, const SourceOptions& options) {
  Recording recording = ReadRecording(folder.string());
  SourceInfo info = recording.source;
  info.kind = "recording";
  info.name = folder.string();
  info.intrinsics_from = (folder / "intrinsics.yaml").string();
  if (!options.colour) info.colour_intrinsics.reset();
  std::vector<FolderFrame> frames;
  for (const RecordedFrame& f : recording.frames) {
    frames.push_back({f.source_index, f.timestamp_s, (folder / f.depth).string(),
                      f.rgb.empty() || !info.colour_intrinsics ? "" : (folder / f.rgb).string()});
  }
  OverrideIntrinsics(options, &info);
  return std::make_unique<FolderSource>(info, std::move(frames));
}

}  // namespace

std::unique_ptr<DepthSource> OpenFolder(const std::string& folder, const SourceOptions& options) {
  const fs::path path(folder);
  if (!PathExists(path)) throw InputError(folder + ": not found");
  if (!IsFolder(path)) {
    throw InputError(folder + ": not a folder (a recording or dataset folder, or an .oni file)");
  }
  std::unique_ptr<DepthSource> source;
  if (PathExists(path / "sequence.json")) {
    source = OpenDataset(path, options);
  } else if (PathExists(path / "recording.json")) {
    source = OpenRecording(path, options);
  } else {
    throw InputError(folder +
                     ": neither a dataset (sequence.json) nor a recording (recording.json); "
                     "for a folder of depth images use floorbench segment --depth");
  }
  if (source->Info().frames == 0) throw InputError(folder + ": holds no frames");
  return source;
}

}  // namespace floorbench::hw
