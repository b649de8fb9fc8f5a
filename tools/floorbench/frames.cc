#include "tools/floorbench/frames.h"

#include "core/depth_io.h"

namespace floorbench::cli {

CameraIntrinsics LoadIntrinsics(const std::string& path) {
  return path.empty() ? KinectV1DepthIntrinsics() : ReadIntrinsics(path);
}

// Reads and checks one frame: readable, the intrinsics' size, some valid depth. Intrinsics
// without a size take the first frame's.
DepthImage LoadFrame(const std::string& path, CameraIntrinsics* k, double depth_scale,
                     bool explicit_intrinsics) {
  const DepthImage depth = ReadDepth(path, DepthReadOptions{depth_scale});
  if (k->width == 0 && k->height == 0) {
    k->width = depth.cols;
    k->height = depth.rows;
  }
  if (depth.cols != k->width || depth.rows != k->height) {
    CheckDepthSize(depth, *k,
                   explicit_intrinsics ? path : path + " (default Kinect v1; pass --intrinsics)");
  }
  if (CountValid(depth) == 0) throw InputError(path + ": no valid depth (every pixel is 0 or NaN)");
  return depth;
}

}  // namespace floorbench::cli
