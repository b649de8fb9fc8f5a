#include "core/camera.h"

#include <cmath>
#include <filesystem>

#include <opencv2/core.hpp>

#include "core/types.h"

namespace floorbench {

void CameraIntrinsics::Check(const std::string& source) const {
  auto finite_positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  if (!finite_positive(fx) || !finite_positive(fy)) {
    throw InputError(source + ": focal lengths fx, fy must be positive and finite");
  }
  if (!std::isfinite(cx) || !std::isfinite(cy)) {
    throw InputError(source + ": principal point cx, cy must be finite");
  }
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384) {
    throw InputError(source + ": width and height must be in 1..16384");
  }
}

CameraIntrinsics KinectV1DepthIntrinsics() { return CameraIntrinsics{}; }

CameraIntrinsics ReadIntrinsics(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": file not found");
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) throw InputError(path + ": cannot be parsed");
  } catch (const cv::Exception& e) {
    throw InputError(path + ": cannot be parsed as OpenCV YAML/XML/JSON");
  }
  CameraIntrinsics k;
  auto read_double = [&](const char* key, double& out) {
    const cv::FileNode node = fs[key];
    if (node.empty() || !(node.isReal() || node.isInt())) {
      throw InputError(path + ": missing or non-numeric key '" + key + "'");
    }
    out = static_cast<double>(node);
  };
  auto read_int = [&](const char* key, int& out) {
    double value = 0;
    read_double(key, value);
    if (value != std::floor(value)) throw InputError(path + ": key '" + key + "' must be an integer");
    out = static_cast<int>(value);
  };
  read_double("fx", k.fx);
  read_double("fy", k.fy);
  read_double("cx", k.cx);
  read_double("cy", k.cy);
  read_int("width", k.width);
  read_int("height", k.height);
  k.Check(path);
  return k;
}

void WriteIntrinsics(const CameraIntrinsics& k, const std::string& path) {
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  if (!fs.isOpened()) throw InputError(path + ": cannot be written");
  fs << "fx" << k.fx << "fy" << k.fy << "cx" << k.cx << "cy" << k.cy << "width" << k.width
     << "height" << k.height;
}

}  // namespace floorbench
