// What the scene generator's files share: parts (one labelled mesh node each), the mesh builder,
// the texture requests and the seeded random numbers. Not part of the public API.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/types.h"
#include "sim/scenegen/scenegen.h"

namespace floorbench::sim::scenegen {

// Mats and floors within this of floor_y are ground (the loader's default floor tolerance).
constexpr double kFloorToleranceM = 0.01;
constexpr int kMaxBoardSquares = 32;
constexpr int kCylinderSegments = 24;
constexpr int kMaxOpenings = 100;  // stairs, pits and holes in one scene

// The texture's physical size (metres per repeat) when the spec gives none; 0 for plain.
double DefaultTextureSize(const std::string& texture);

// --- Random numbers that do not depend on the standard library's distributions ---

inline std::uint64_t SplitMix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// FNV-1a, to derive a stream's seed from a name.
inline std::uint64_t HashString(const std::string& text) {
  std::uint64_t h = 0xCBF29CE484222325ull;
  for (unsigned char c : text) h = (h ^ c) * 0x100000001B3ull;
  return h;
}

class Random {
 public:
  Random(std::uint64_t seed, const std::string& stream) : state_(seed ^ HashString(stream)) {
    SplitMix64(state_);
  }
  std::uint64_t Next() { return SplitMix64(state_); }
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  int Int(int n) { return static_cast<int>(Next() % static_cast<std::uint64_t>(n)); }  // [0, n)

 private:
  std::uint64_t state_;
};

// --- Textures ---

// One image to generate: a procedural kind in a colour, or the calibration board.
struct TextureRequest {
  std::string kind;  // tiles | carpet | wood | printed | checker | board
  Eigen::Vector3d color = Eigen::Vector3d::Ones();
  int rows = 0, cols = 0;  // board
  std::string Key() const;
};

// BGR pixels of the texture; the same request, seed and options give the same pixels.
cv::Mat3b MakeTexture(const TextureRequest& request, std::uint64_t seed,
                      const ScenegenOptions& options);
// Pixels per board square for a rows x cols board (the image is at most 512 a side).
int BoardPixelsPerSquare(int rows, int cols);

// --- Geometry ---

struct MeshData {
  std::vector<Eigen::Vector3f> positions, normals;  // world frame
  std::vector<Eigen::Vector2f> uvs;
  std::vector<std::uint32_t> indices;  // triangles, counter-clockwise seen from the front
  std::size_t Triangles() const { return indices.size() / 3; }
};

// How a part looks: the texture (none for plain), the colour and the sensor material.
struct PartLook {
  TextureRequest texture;  // kind empty: plain
  Eigen::Vector3d color = Eigen::Vector3d::Ones();
  std::string sensor;  // "", absorbing, specular
};

struct Part {
  std::string name;    // node name: OBJECT/PART
  std::string object;  // the block's name
  std::string type;    // the block's type
  Label label = Label::kObstacle;
  PartLook look;
  MeshData mesh;
};

// Builds faces in a block's local frame, stored in the world frame. UVs are the world position
// projected on the face's plane divided by the texture size: horizontal faces use u = -x,
// v = -z; vertical faces u along the face to the viewer's right, v = -y.
class MeshBuilder {
 public:
  MeshBuilder(const Eigen::Isometry3d& world_from_local, double texture_size_m);
  // A planar quad, corners counter-clockwise seen from its front.
  void Quad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
            const Eigen::Vector3d& d);
  void QuadWithUvs(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                   const Eigen::Vector3d& d, const Eigen::Vector2f uv[4]);
  void Triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c);
  // An axis-aligned box in the local frame: 12 triangles facing out, less the bottom or top
  // face when not wanted.
  void Box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, bool bottom = true,
           bool top = true);
  // A vertical cylinder standing on the local origin, smooth sides, flat caps.
  void Cylinder(double radius, double height, int segments);
  MeshData Take() { return std::move(mesh_); }

 private:
  Eigen::Vector2f Uv(const Eigen::Vector3d& p_world, const Eigen::Vector3d& n_world) const;
  std::uint32_t Vertex(const Eigen::Vector3d& p_world, const Eigen::Vector3d& n_world,
                       const Eigen::Vector2f& uv);

  Eigen::Isometry3d world_from_local_;
  double texture_size_m_;
  MeshData mesh_;
};

// Every part of the scene, in the spec's order; scatter blocks placed from the seed. `placed`
// gets the number of scattered objects.
std::vector<Part> BuildParts(const SceneSpec& spec, std::uint64_t seed, int* placed);

}  // namespace floorbench::sim::scenegen
