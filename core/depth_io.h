// Reading depth frames and writing images without leaving half-written files.
#pragma once

#include <cstddef>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/camera.h"
#include "core/types.h"

namespace floorbench {

struct DepthReadOptions {
  // Counts per metre of a 16-bit PNG: 1000 for millimetres (Kinect, REP 118), 5000 for TUM RGB-D.
  double depth_scale = 1000.0;
  void Check() const;  // throws OptionError naming depth_scale
};

// Reads a 16-bit single-channel PNG (0 = invalid) or a float32 OpenEXR in metres (NaN, inf, 0 or
// negative = invalid) into metres with 0 = invalid. Throws InputError naming the file and the
// problem: missing, unreadable, 8-bit, multi-channel, wrong type.
DepthImage ReadDepth(const std::string& path, const DepthReadOptions& options = {});

// Reads a 16-bit single-channel depth PNG as its counts (millimetres for the Kinect), unscaled:
// what recorders and simulated devices pass on bit for bit. Same errors as ReadDepth.
cv::Mat1w ReadDepthCounts(const std::string& path);

// Depth in metres as 16-bit counts (0 = invalid), rounding; values beyond 65535 counts become 0.
cv::Mat1w DepthToCounts(const DepthImage& depth, double depth_scale = 1000.0);

// "000042.png": frame `index`'s file name in the folders of datasets and recordings.
std::string FrameFileName(int index, const std::string& extension = "png");

// Outputs never mix with old files: throws InputError ("FOLDER: WHAT must name a new or empty
// folder") unless `folder` is absent or an empty folder.
void CheckNewFolder(const std::string& folder, const std::string& what);

// Whether a and b, both non-empty, name the same file (existing or not): an output must not
// overwrite an input.
bool SamePath(const std::string& a, const std::string& b);

// Reads a label PNG (8-bit, one channel, values 0-3 as in types.h). Throws InputError naming the
// file: missing, unreadable, wrong type, or a value above 3.
LabelImage ReadLabels(const std::string& path);

// Throws InputError when the frame's size differs from the intrinsics'.
void CheckDepthSize(const DepthImage& depth, const CameraIntrinsics& intrinsics,
                    const std::string& path);

int CountValid(const DepthImage& depth);

// Writes depth as 16-bit PNG millimetres (0 = invalid), rounding; values beyond 65.535 m become 0.
void WriteDepthPng(const DepthImage& depth, const std::string& path, double depth_scale = 1000.0);

// Throws InputError naming `path` unless it is a non-empty regular file of text: OpenCV 4.6's
// FileStorage parsers crash on some files with NUL bytes (tests/fuzz), so none reach them.
void CheckTextFile(const std::string& path);

// A YAML, XML or JSON file (by its extension, as OpenCV FileStorage reads them), checked as text
// first; InputError "PATH: cannot be parsed as WHAT (line N: problem)" when it does not parse.
cv::FileStorage OpenStorageFile(const std::string& path, const std::string& what);

// Opens a JSON file with OpenCV's FileStorage, as core's JSON readers do (sequence.json, R1.json).
// Throws InputError naming the file: not found, empty, or not valid JSON (with the line).
cv::FileStorage OpenJsonFile(const std::string& path);

// Outputs appear whole or not at all; this is the one primitive every writer uses. write(i, temp)
// writes output i to `temp`, a hidden name beside paths[i] with its extension (writers that pick a
// format by the extension see the target's), and returns false (or throws InputError) when it
// cannot. Only when every output is written are they renamed into place, so a reader never sees a
// partial file, and an output that cannot be written leaves none of them (and no temporary file).
// Throws InputError "PATH: cannot be written" with the reason (no such folder, is a folder, ...).
void WriteFilesAtomic(const std::vector<std::string>& paths,
                      const std::function<bool(std::size_t i, const std::string& temp)>& write);
// One output.
void WriteFileAtomic(const std::string& path,
                     const std::function<bool(const std::string& temp)>& write);

// Any image WriteImageFile writes (image_io.h), and several that belong together (labels and
// overlay).
void WriteImageAtomic(const cv::Mat& image, const std::string& path);
void WriteImagesAtomic(const std::vector<std::pair<cv::Mat, std::string>>& images);
// Bytes (text, a .glb), and several files that belong together (a scene and its spec): pairs are
// (bytes, path).
void WriteTextAtomic(const std::string& bytes, const std::string& path);
void WriteTextsAtomic(const std::vector<std::pair<std::string, std::string>>& files);

// Depth frames in a folder: those its TUM RGB-D `depth.txt` lists, in its order, when it has one
// (names must stay inside the folder); else its .png and .exr files sorted by name, hidden files
// skipped. Throws InputError if it is not a folder or depth.txt is malformed.
std::vector<std::string> ListDepthFrames(const std::string& folder);
// A TUM RGB-D style folder: it has a depth.txt (its PNGs then count 5000 per metre).
bool IsTumFolder(const std::string& folder);

// A timestamped frame of a TUM RGB-D list (depth.txt, rgb.txt).
struct TimedFrame {
  double stamp_s = 0;
  std::string path;
};
// Reads FOLDER/list_name; names must stay inside the folder. Throws InputError.
std::vector<TimedFrame> ReadTumList(const std::string& folder, const std::string& list_name);

struct FramePair {
  TimedFrame depth, rgb;
};
// Pairs each depth frame with an RGB frame as TUM's associate.py does: candidate pairs closer
// than max_difference_s, taken greedily from the closest, each frame used once; in depth order.
std::vector<FramePair> AssociateTumFrames(const std::string& folder,
                                          double max_difference_s = 0.02);

}  // namespace floorbench
