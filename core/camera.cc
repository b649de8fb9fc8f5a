#include "core/camera.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <opencv2/core.hpp>
#include <vector>

#include "core/depth_io.h"
#include "core/types.h"

namespace floorbench {
namespace {

constexpr int kMaxSide = 16384;

}  // namespace

void CameraIntrinsics::Check(bool require_size) const {
  auto finite_positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (!finite_positive(fx)) throw OptionError("fx", "focal length must be positive and finite");
  if (!finite_positive(fy)) throw OptionError("fy", "focal length must be positive and finite");
  if (!std::isfinite(cx)) throw OptionError("cx", "principal point must be finite");
  if (!std::isfinite(cy)) throw OptionError("cy", "principal point must be finite");
  if (!require_size && width == 0 && height == 0) return;
  const std::string range = "must be in 1.." + std::to_string(kMaxSide);
  if (width <= 0 || width > kMaxSide) throw OptionError("width", range);
  if (height <= 0 || height > kMaxSide) throw OptionError("height", range);
}

CameraPose CameraPose::FromRig(double height_m, double pitch_deg, double roll_deg) {
  CameraPose pose;
  pose.height_m = height_m;
  pose.pitch_deg = pitch_deg;
  pose.roll_deg = roll_deg;
  return pose;
}

Eigen::Isometry3d CameraPose::WorldFromCamera() const {
  // Level camera: x right = -X (world left is +X when Y is up and Z forward), y down = -Y, z = +Z.
  const Eigen::Matrix3d level = Eigen::Vector3d(-1, -1, 1).asDiagonal();
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(yaw_deg * kRadPerDeg, Eigen::Vector3d::UnitY()).toRotationMatrix() * level *
      Eigen::AngleAxisd(-pitch_deg * kRadPerDeg, Eigen::Vector3d::UnitX()).toRotationMatrix() *
      Eigen::AngleAxisd(roll_deg * kRadPerDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  world_from_camera.linear() = rotation;
  world_from_camera.translation() = Eigen::Vector3d(x_m, height_m, z_m);
  return world_from_camera;
}

CameraIntrinsics KinectV1DepthIntrinsics() { return CameraIntrinsics{}; }

CameraIntrinsics ScaledIntrinsics(const CameraIntrinsics& k, double scale) {
  CameraIntrinsics out = k;
  out.fx = k.fx * scale;
  out.fy = k.fy * scale;
  out.cx = (k.cx + 0.5) * scale - 0.5;
  out.cy = (k.cy + 0.5) * scale - 0.5;
  out.width = std::max(1, static_cast<int>(std::lround(k.width * scale)));
  out.height = std::max(1, static_cast<int>(std::lround(k.height * scale)));
  return out;
}

CameraIntrinsics ReadIntrinsics(const std::string& path) {
  if (!PathExists(path)) throw InputError(path + ": file not found");
  cv::FileStorage fs = OpenStorageFile(path, "OpenCV YAML/XML/JSON");
  CameraIntrinsics k;
  auto number = [&](const cv::FileNode& node, const std::string& key) {
    if (node.empty() || !(node.isReal() || node.isInt())) {
      throw InputError(path + ": missing or non-numeric key '" + key + "'");
    }
    return static_cast<double>(node);
  };
  if (!fs["fx"].empty()) {
    k.fx = number(fs["fx"], "fx");
    k.fy = number(fs["fy"], "fy");
    k.cx = number(fs["cx"], "cx");
    k.cy = number(fs["cy"], "cy");
  } else {
    // A 3x3 camera matrix as OpenCV's calibration tools and ROS camera_info files write it.
    const char* const matrix_keys[] = {"camera_matrix", "K", "IR_intrinsic_params"};
    cv::FileNode node;
    std::string key;
    for (const char* name : matrix_keys) {
      if (!fs[name].empty()) {
        node = fs[name];
        key = name;
        break;
      }
    }
    if (node.empty()) {
      throw InputError(path + ": needs fx, fy, cx, cy or a 3x3 camera_matrix (or K)");
    }
    std::vector<double> m;
    if (node.isMap() && !node["data"].empty() && node["data"].isSeq()) {
      for (const cv::FileNode& value : node["data"]) m.push_back(number(value, key + ".data"));
    } else {
      cv::Mat mat;
      try {
        node >> mat;
      } catch (const cv::Exception&) {
        mat.release();
      }
      if (mat.total() == 9)
        mat.convertTo(mat, CV_64F), m.assign(mat.begin<double>(), mat.end<double>());
    }
    if (m.size() != 9) throw InputError(path + ": '" + key + "' is not a 3x3 matrix");
    k.fx = m[0];
    k.cx = m[2];
    k.fy = m[4];
    k.cy = m[5];
  }
  // Width and height may be absent; 0 then means "the size of the frames".
  auto size = [&](const char* a, const char* b) {
    const cv::FileNode node = !fs[a].empty() ? fs[a] : fs[b];
    if (node.empty()) return 0;
    const double value = number(node, !fs[a].empty() ? a : b);
    if (value != std::floor(value) || value < 0 || value > kMaxSide) {  // before the cast
      throw InputError(path + ": '" + a + "' must be an integer in 0.." + std::to_string(kMaxSide));
    }
    return static_cast<int>(value);
  };
  k.width = size("width", "image_width");
  k.height = size("height", "image_height");
  if ((k.width == 0) != (k.height == 0)) throw InputError(path + ": give both width and height");
  CheckAt(k, path, /*require_size=*/false);
  return k;
}

void WriteIntrinsics(const CameraIntrinsics& k, const std::string& path) {
  WriteFileAtomic(path, [&](const std::string& temp) {
    cv::FileStorage fs(temp, cv::FileStorage::WRITE);
    if (!fs.isOpened()) return false;
    fs << "fx" << k.fx << "fy" << k.fy << "cx" << k.cx << "cy" << k.cy << "width" << k.width
       << "height" << k.height;
    fs.release();
    return true;
  });
}

}  // namespace floorbench
