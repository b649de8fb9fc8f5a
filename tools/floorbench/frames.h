// Reading the depth frames the subcommands work on, with one set of checks.
#pragma once

#include <string>

#include "core/camera.h"
#include "core/types.h"

namespace floorbench::cli {

// The intrinsics file, or Kinect v1's without one.
CameraIntrinsics LoadIntrinsics(const std::string& path);

// Reads and checks one frame: readable, the intrinsics' size, some valid depth. Intrinsics
// without a size take the first frame's. Throws InputError naming the file.
DepthImage LoadFrame(const std::string& path, CameraIntrinsics* k, double depth_scale,
                     bool explicit_intrinsics);

}  // namespace floorbench::cli
