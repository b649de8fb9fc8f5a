// Scenes for the simulator: triangle meshes in the world frame (glTF's: y up, metres) with
// per-triangle ground-truth labels and the material properties a depth sensor cares about.
// sim/gltf_loader.h reads them from glTF files.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/types.h"

namespace floorbench::sim {

struct Material {
  Eigen::Vector4f base_color = Eigen::Vector4f::Ones();  // linear RGBA factor
  int texture = -1;                                      // index into Scene::textures, or -1
  bool no_return = false;  // IR-absorbing or specular: the depth sensor sees nothing
  std::string name;
};

struct Mesh {
  std::string name;                        // of the glTF node it came from
  std::vector<Eigen::Vector3f> vertices;   // world frame
  std::vector<Eigen::Vector2f> uvs;        // empty, or one per vertex
  std::vector<Eigen::Vector3i> triangles;  // indices into vertices
  std::vector<Label> labels;               // one per triangle
  int material = -1;                       // index into Scene::materials, or -1 (default)
};

// A KHR_lights_punctual light placed in the world. Units are glTF's: a directional light's
// intensity is illuminance (lux), a point or spot light's luminous intensity (candela).
struct Light {
  enum class Type { kDirectional, kPoint, kSpot };
  Type type = Type::kDirectional;
  Eigen::Vector3d color = Eigen::Vector3d::Ones();  // linear RGB
  double intensity = 1.0;
  Eigen::Vector3d position_in_world = Eigen::Vector3d::Zero();  // point and spot
  Eigen::Vector3d direction_in_world{0, -1, 0};  // where the light travels (unit); not point
  double range_m = 0.0;                          // 0: unlimited
  double inner_cone_rad = 0.0, outer_cone_rad = 0.7853981633974483;  // spot
  std::string name;
};

struct Scene {
  std::vector<Mesh> meshes;
  std::vector<Light> lights;  // empty: the renderer's default lights
  std::vector<Material> materials;
  std::vector<cv::Mat3b> textures;    // BGR, as OpenCV
  double floor_y = 0.0;               // the floor plane's height in the world
  bool labelled = false;              // some node carried extras.label
  std::vector<std::string> warnings;  // e.g. textures that did not decode
  std::size_t TriangleCount() const;
};

}  // namespace floorbench::sim
