#include "core/sequence.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/core.hpp>

#include "core/depth_io.h"
#include "core/types.h"

namespace floorbench {
namespace {

// Reads typed fields of one file's JSON; every failure names the file and the field's JSON path.
class Reader {
 public:
  explicit Reader(const std::string& file) : file_(file) {}

  [[noreturn]] void Fail(const std::string& where, const std::string& problem) const {
    throw InputError(file_ + ": " + (where.empty() ? "" : where + ": ") + problem);
  }

  static std::string Join(const std::string& where, const std::string& key) {
    return where.empty() ? key : where + "." + key;
  }

  // object[key], which must be there; object must be a JSON object.
  cv::FileNode Get(const cv::FileNode& object, const std::string& where, const char* key) const {
    if (!object.isMap()) Fail(where, "must be a JSON object");
    const cv::FileNode node = object[key];
    if (node.empty()) Fail(Join(where, key), "missing");
    return node;
  }

  double Number(const cv::FileNode& object, const std::string& where, const char* key) const {
    return NumberAt(Get(object, where, key), Join(where, key));
  }

  double NumberAt(const cv::FileNode& node, const std::string& where) const {
    if (!node.isInt() && !node.isReal()) Fail(where, "must be a number");
    const double value = static_cast<double>(node);
    if (!std::isfinite(value)) Fail(where, "must be finite");
    return value;
  }

  // A whole number in [lo, hi].
  double Whole(const cv::FileNode& object, const std::string& where, const char* key, double lo,
               double hi) const {
    const double value = Number(object, where, key);
    if (value != std::floor(value) || value < lo || value > hi) {
      Fail(Join(where, key), "must be a whole number in [" + Text(lo) + ", " + Text(hi) + "]");
    }
    return value;
  }

  int Int(const cv::FileNode& object, const std::string& where, const char* key) const {
    return static_cast<int>(Whole(object, where, key, 0, std::numeric_limits<int>::max()));
  }

  // An optional true or false (FileStorage reads JSON's true and false as 1 and 0).
  bool Flag(const cv::FileNode& object, const std::string& where, const char* key,
            bool fallback) const {
    if (!object.isMap()) Fail(where, "must be a JSON object");
    const cv::FileNode node = object[key];
    if (node.empty()) return fallback;
    if (!node.isInt() || (static_cast<int>(node) != 0 && static_cast<int>(node) != 1)) {
      Fail(Join(where, key), "must be true or false");
    }
    return static_cast<int>(node) == 1;
  }

  std::string String(const cv::FileNode& object, const std::string& where, const char* key) const {
    const cv::FileNode node = Get(object, where, key);
    if (!node.isString()) Fail(Join(where, key), "must be a string");
    return node.string();
  }

  // N numbers in a JSON array.
  template <int N>
  Eigen::Matrix<double, N, 1> Numbers(const cv::FileNode& object, const std::string& where,
                                      const char* key) const {
    const cv::FileNode node = Get(object, where, key);
    const std::string path = Join(where, key);
    if (!node.isSeq() || node.size() != N) {
      Fail(path, "must be an array of " + std::to_string(N) + " numbers");
    }
    Eigen::Matrix<double, N, 1> out;
    int i = 0;
    for (const cv::FileNode& item : node) {
      out[i] = NumberAt(item, path + "[" + std::to_string(i) + "]");
      ++i;
    }
    return out;
  }

  // A 4x4 transform, row-major.
  Eigen::Isometry3d Transform(const cv::FileNode& object, const std::string& where,
                              const char* key) const {
    const Eigen::Matrix<double, 16, 1> m = Numbers<16>(object, where, key);
    Eigen::Isometry3d transform;
    transform.matrix() = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(m.data());
    return transform;
  }

  // fx, fy, cx, cy, width, height, checked as intrinsics with a size.
  CameraIntrinsics Intrinsics(const cv::FileNode& object, const std::string& where) const {
    CameraIntrinsics k;
    k.fx = Number(object, where, "fx");
    k.fy = Number(object, where, "fy");
    k.cx = Number(object, where, "cx");
    k.cy = Number(object, where, "cy");
    k.width = Int(object, where, "width");
    k.height = Int(object, where, "height");
    CheckAt(k, file_ + ": " + where);
    return k;
  }

 private:
  static std::string Text(double x) { return std::to_string(static_cast<long long>(x)); }

  const std::string& file_;
};

SequenceShot ReadShot(const Reader& r, const cv::FileNode& node, const std::string& where) {
  SequenceShot shot;
  shot.scene = r.String(node, where, "scene");
  shot.floor_y = r.Number(node, where, "floor_y");
  const cv::FileNode rig = r.Get(node, where, "rig");
  const std::string at = Reader::Join(where, "rig");
  shot.rig = {r.Number(rig, at, "height_m"), r.Number(rig, at, "pitch_deg"),
              r.Number(rig, at, "roll_deg"), r.Number(rig, at, "yaw_offset_deg")};
  shot.first_frame = r.Int(node, where, "first_frame");
  shot.frames = r.Int(node, where, "frames");
  if (!node["rgb_camera"].empty()) {
    const cv::FileNode camera = node["rgb_camera"];
    const std::string in = Reader::Join(where, "rgb_camera");
    SequenceRgbCamera rgb;
    rgb.intrinsics = r.Intrinsics(camera, in);
    rgb.depth_from_rgb = r.Transform(camera, in, "depth_from_rgb");
    rgb.exposure_used = r.Number(camera, in, "exposure_used");
    rgb.grey = r.Flag(camera, in, "grey", false);  // datasets before it are colour
    shot.rgb_camera = rgb;
  }
  return shot;
}

SequenceFrame ReadFrame(const Reader& r, const cv::FileNode& node, const std::string& where,
                        int shots) {
  SequenceFrame frame;
  frame.index = r.Int(node, where, "index");
  frame.shot = r.Int(node, where, "shot");
  // Datasets rendered before time_s ran at the trajectories' default 30 fps.
  frame.time_s = node["time_s"].empty() ? frame.index / 30.0 : r.Number(node, where, "time_s");
  if (frame.shot >= shots) {
    r.Fail(Reader::Join(where, "shot"),
           std::to_string(frame.shot) + " is not one of the " + std::to_string(shots) + " shots");
  }
  const cv::FileNode robot = r.Get(node, where, "robot");
  const std::string at = Reader::Join(where, "robot");
  frame.robot = {r.Number(robot, at, "x_m"), r.Number(robot, at, "z_m"),
                 r.Number(robot, at, "yaw_deg")};
  frame.pitch_deg = r.Number(node, where, "pitch_deg");
  frame.roll_deg = r.Number(node, where, "roll_deg");
  frame.world_from_camera = r.Transform(node, where, "world_from_camera");
  if (!node["world_from_rgb"].empty()) {
    frame.world_from_rgb = r.Transform(node, where, "world_from_rgb");
  }
  const cv::FileNode plane = r.Get(node, where, "ground_plane_in_camera");
  const std::string in = Reader::Join(where, "ground_plane_in_camera");
  frame.ground_plane_in_camera = {r.Numbers<3>(plane, in, "up"), r.Number(plane, in, "height_m"),
                                  r.Numbers<3>(plane, in, "inverse_depth")};
  return frame;
}

// RGB truth is per-pixel truth of the RGB camera: it needs that camera's intrinsics and poses.
void CheckRgbTruth(const Reader& r, const Sequence& s) {
  for (std::size_t k = 0; k < s.shots.size(); ++k) {
    if (!s.shots[k].rgb_camera) {
      r.Fail("shots[" + std::to_string(k) + "]", "no rgb_camera, but rgb_truth is true");
    }
  }
  for (std::size_t i = 0; i < s.frames.size(); ++i) {
    if (!s.frames[i].world_from_rgb) {
      r.Fail("frames[" + std::to_string(i) + "]", "no world_from_rgb, but rgb_truth is true");
    }
  }
}

// root[key], which must be a JSON array.
cv::FileNode Array(const Reader& r, const cv::FileNode& root, const char* key) {
  const cv::FileNode node = r.Get(root, "", key);
  if (!node.isSeq()) r.Fail(key, "must be an array");
  return node;
}

}  // namespace

Sequence ReadSequence(const std::string& path) {
  const cv::FileStorage fs = OpenJsonFile(path);
  const Reader r(path);
  const cv::FileNode root = fs.root();
  if (!root.isMap()) r.Fail("", "not a JSON object");
  Sequence s;
  s.format = r.String(root, "", "format");
  if (s.format != kSequenceFormat) {
    r.Fail("format", "'" + s.format + "' is not " + kSequenceFormat);
  }
  s.scene = r.String(root, "", "scene");
  // FileStorage holds JSON integers as int: a uint32 seed above 2^31 comes back in int's bits.
  const cv::FileNode seed = r.Get(root, "", "seed");
  if (!seed.isInt()) r.Fail("seed", "must be a whole number");
  s.seed = static_cast<std::uint32_t>(static_cast<int>(seed));
  s.depth_camera = r.Intrinsics(r.Get(root, "", "depth_camera"), "depth_camera");
  s.floor_y = r.Number(root, "", "floor_y");
  s.sensor = r.String(r.Get(root, "", "sensor"), "sensor", "name");
  s.rgb_truth = r.Flag(root, "", "rgb_truth", false);  // datasets before it have none
  int i = 0;
  for (const cv::FileNode& shot : Array(r, root, "shots")) {
    s.shots.push_back(ReadShot(r, shot, "shots[" + std::to_string(i++) + "]"));
  }
  if (s.shots.empty()) r.Fail("shots", "must not be empty");
  i = 0;
  const int shots = static_cast<int>(s.shots.size());
  for (const cv::FileNode& frame : Array(r, root, "frames")) {
    s.frames.push_back(ReadFrame(r, frame, "frames[" + std::to_string(i++) + "]", shots));
  }
  if (s.rgb_truth) CheckRgbTruth(r, s);
  return s;
}

std::optional<CameraIntrinsics> SequenceColourCamera(const Sequence& sequence,
                                                     const std::string& folder) {
  if (!IsFolder(std::filesystem::path(folder) / "rgb")) return std::nullopt;
  std::optional<CameraIntrinsics> camera;
  for (const SequenceShot& shot : sequence.shots) {
    if (!shot.rgb_camera || shot.rgb_camera->grey) return std::nullopt;
    const CameraIntrinsics& k = shot.rgb_camera->intrinsics;
    if (camera && (k.width != camera->width || k.height != camera->height || k.fx != camera->fx ||
                   k.fy != camera->fy || k.cx != camera->cx || k.cy != camera->cy)) {
      throw InputError(folder + ": its shots' RGB cameras differ; one colour stream needs one");
    }
    camera = k;
  }
  return camera;
}

}  // namespace floorbench
