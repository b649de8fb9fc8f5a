// Loading glTF 2.0 files (.gltf, .glb) into Scenes: labels from extras.label or from geometry,
// materials, textures and KHR_lights_punctual lights (docs/scenes.md).
#pragma once

#include <cstddef>
#include <string>

#include "sim/scene.h"

namespace floorbench::sim {

struct SceneLoadOptions {
  // Bounds on untrusted input.
  std::size_t max_file_bytes = std::size_t{512} << 20;
  std::size_t max_triangles = 20'000'000;
  int max_node_depth = 64;
  // Geometric labelling where the scene has no extras.label: a triangle whose normal is within
  // this angle of up and lies within floor_tolerance_m of the floor is ground; one below the floor
  // by more than that is a drop-off; anything else is an obstacle.
  double ground_normal_tolerance_deg = 10.0;
  double floor_tolerance_m = 0.01;
  void Check() const;  // throws OptionError naming the field
};

// Loads a glTF 2.0 file (.gltf with its .bin and images, or .glb). External URIs resolve only
// inside the file's folder; sizes, counts and every index and accessor are validated before use.
// Throws InputError naming the file and the problem.
Scene LoadGltfScene(const std::string& path, const SceneLoadOptions& options = {});

}  // namespace floorbench::sim
