// The procedural scene generator behind `floorbench scenegen`: labelled indoor glTF 2.0 scenes
// (.glb) built from a small JSON description or a named preset and a seed (docs/scenegen.md).
//
// World frame as glTF's: y up, metres, the floor at y = floor_y (0 unless the spec says). The
// robot starts at the origin facing +z; yaw turns +z towards +x (rotation about +y).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <variant>
#include <vector>

#include "core/types.h"

namespace floorbench::sim {

// What every block has. `material` is "default", "absorbing" or "specular"; the last two are
// written as the glTF material's extras.sensor, so the depth sensor returns nothing there.
struct BlockBase {
  std::string name;  // default: the type and the block's index, e.g. "box3"
  std::string material = "default";
};

// A procedural texture: tiles | carpet | wood | printed | checker | plain (colour only). Colours
// are sRGB in [0, 1]. UVs are world metres divided by texture_size_m (one repeat's size), so the
// texture's density is physical; 0 picks the texture's default size.
struct LookSpec {
  std::string texture = "plain";
  Eigen::Vector3d color{0.8, 0.8, 0.8};
  double texture_size_m = 0.0;
};

// Positions are world [x, y, z]; in JSON [x, z] puts y on the floor (floor_y).
struct FloorBlock : BlockBase {  // a floor quad, with holes where stairs and pits open
  static constexpr const char* kType = "floor";
  LookSpec look{"tiles", {0.72, 0.70, 0.66}, 0.0};
  Eigen::Vector2d center{0.0, 2.0};  // x, z
  Eigen::Vector2d size{8.0, 10.0};   // x, z
  double y = 0.0;                    // the floor's height; JSON default floor_y
};

struct RoomBlock : FloorBlock {  // a floor with four walls (thin boxes outside it), a ceiling
  static constexpr const char* kType = "room";
  RoomBlock() { size = {7.0, 9.0}; }
  LookSpec wall_look{"plain", {0.86, 0.85, 0.81}, 0.0};
  double wall_height_m = 2.5;
  double wall_thickness_m = 0.1;
  bool ceiling = false;
};

struct BoxBlock : BlockBase {
  static constexpr const char* kType = "box";
  LookSpec look{"printed", {0.62, 0.47, 0.31}, 0.0};
  Eigen::Vector3d position{0.0, 0.0, 2.0};  // centre of the base
  Eigen::Vector3d size{0.5, 0.5, 0.5};      // x, height, z before yaw
  double yaw_deg = 0.0;
};

struct PlatformBlock : BoxBlock {  // a raised platform (a low, wide box)
  static constexpr const char* kType = "platform";
  PlatformBlock() {
    look = {"wood", {0.50, 0.40, 0.30}, 0.0};
    position = {0.0, 0.0, 2.5};
    size = {1.2, 0.12, 1.0};
  }
};

struct CylinderBlock : BlockBase {  // 24 segments
  static constexpr const char* kType = "cylinder";
  LookSpec look{"printed", {0.30, 0.42, 0.62}, 0.0};
  Eigen::Vector3d position{0.8, 0.0, 2.0};  // centre of the base
  double radius_m = 0.2;
  double height_m = 0.7;
};

struct TableBlock : BlockBase {
  static constexpr const char* kType = "table";
  LookSpec look{"wood", {0.55, 0.38, 0.22}, 0.0};
  Eigen::Vector3d position{0.0, 0.0, 2.5};  // centre of the footprint, on the floor
  double yaw_deg = 0.0;
  Eigen::Vector2d top_size{1.2, 0.7};  // x, z before yaw
  double height_m = 0.75;              // of the top surface above position.y
  double top_thickness_m = 0.03;
  double leg_thickness_m = 0.04;
  double overhang_m = 0.05;  // from the top's edge to the legs' outer faces
};

struct ChairBlock : BlockBase {  // faces its local +z; the back is at local -z
  static constexpr const char* kType = "chair";
  LookSpec look{"wood", {0.35, 0.25, 0.18}, 0.0};
  Eigen::Vector3d position{0.0, 0.0, 1.8};
  double yaw_deg = 0.0;
  Eigen::Vector2d seat_size{0.45, 0.45};
  double seat_height_m = 0.45;
  double seat_thickness_m = 0.03;
  double back_height_m = 0.45;  // above the seat
  double leg_thickness_m = 0.03;
};

struct StairsDownBlock : BlockBase {  // descends along its local +z from position (the top edge)
  static constexpr const char* kType = "stairs_down";
  LookSpec look{"carpet", {0.55, 0.55, 0.53}, 0.0};
  Eigen::Vector3d position{0.0, 0.0, 1.5};  // centre of the top edge, on the floor
  double yaw_deg = 0.0;                     // a multiple of 90
  double width_m = 1.0;
  double rise_m = 0.17;
  double run_m = 0.28;
  int steps = 8;
};

struct PitBlock : BlockBase {  // an axis-aligned hole in the floor with walls and a bottom
  static constexpr const char* kType = "pit";
  LookSpec look{"carpet", {0.40, 0.38, 0.36}, 0.0};
  Eigen::Vector3d position{0.0, 0.0, 2.0};  // centre of the opening, at the rim's height
  Eigen::Vector2d size{0.8, 0.8};           // x, z
  double depth_m = 0.3;
};

struct HoleBlock : PitBlock {  // a pit with a deeper default
  static constexpr const char* kType = "hole";
  HoleBlock() {
    size = {0.6, 0.6};
    depth_m = 1.0;
  }
};

// An inclined floor from position (the low edge's centre) along local +z, with a vertical back
// face. It breaks the planar ground assumption on purpose: its label is a choice.
struct RampBlock : BlockBase {
  static constexpr const char* kType = "ramp";
  LookSpec look{"wood", {0.60, 0.55, 0.45}, 0.0};
  Eigen::Vector3d position{0.0, 0.0, 1.2};
  double yaw_deg = 0.0;
  double width_m = 1.0;
  double length_m = 1.5;
  double rise_m = 0.15;
  Label label = Label::kGround;  // of the inclined surface: ground | obstacle | drop_off
};

struct CorridorBlock : BlockBase {  // two parallel walls along local +z from position
  static constexpr const char* kType = "corridor";
  LookSpec look{"plain", {0.84, 0.84, 0.80}, 0.0};
  Eigen::Vector3d position{0.0, 0.0, -1.0};  // centre of the entrance
  double yaw_deg = 0.0;
  double width_m = 1.0;  // clear width between the walls' inner faces
  double length_m = 8.0;
  double wall_height_m = 2.2;
  double wall_thickness_m = 0.1;
};

struct WallBlock : BlockBase {  // a single wall; its near face (local -z side) is at position
  static constexpr const char* kType = "wall";
  LookSpec look{"printed", {0.80, 0.80, 0.76}, 0.0};
  Eigen::Vector3d position{0.0, 0.0, 1.0};
  double yaw_deg = 0.0;
  double width_m = 3.0;
  double height_m = 2.5;
  double thickness_m = 0.1;
};

struct RugBlock : BlockBase {  // a floor covering at most 1 cm thick: ground
  static constexpr const char* kType = "rug";
  LookSpec look{"carpet", {0.50, 0.22, 0.20}, 0.0};
  Eigen::Vector3d position{0.0, 0.0, 2.0};  // centre, on the floor
  Eigen::Vector2d size{1.6, 1.0};
  double yaw_deg = 0.0;
  double thickness_m = 0.005;
};

// A black and white calibration mat on the floor: rows x cols squares of square_m in a white
// margin, thickness_m thick (ground). In its local frame (origin at position, x along the
// columns, z along the rows) the corner between squares is at
//   x = (c - cols / 2) * square_m,  z = (r - rows / 2) * square_m,  y = thickness_m
// for c in 0..cols and r in 0..rows; square (r, c) (the one whose corner of least x and z is
// corner (r, c)) is black when r + c is even. World = position + R_y(yaw) * local.
struct CheckerboardBlock : BlockBase {
  static constexpr const char* kType = "checkerboard";
  Eigen::Vector3d position{0.0, 0.0, 1.6};
  double yaw_deg = 0.0;
  double square_m = 0.1;
  int rows = 6;
  int cols = 9;
  double thickness_m = 0.002;
  double margin_m = 0.05;  // white border around the squares
};

// Random boxes and cylinders placed from the seed in area = [x0, z0, x1, z1], their footprint
// circles at least min_gap_m apart and keep_clear_m from the origin (the robot's start).
struct ScatterBlock : BlockBase {
  static constexpr const char* kType = "scatter";
  std::string texture = "printed";
  int count = 12;
  Eigen::Vector4d area{-2.0, 1.0, 2.0, 4.0};
  double min_gap_m = 0.3;
  double keep_clear_m = 0.8;
  std::vector<std::string> kinds{"box", "cylinder"};
  double size_min_m = 0.15, size_max_m = 0.6;  // footprint: box sides, cylinder diameter
  double height_min_m = 0.1, height_max_m = 0.8;
  double absorbing_fraction = 0.0;  // of the objects, made absorbing
  double specular_fraction = 0.0;   // of the objects, made specular
};

using Block = std::variant<FloorBlock, RoomBlock, BoxBlock, PlatformBlock, CylinderBlock,
                           TableBlock, ChairBlock, StairsDownBlock, PitBlock, HoleBlock, RampBlock,
                           CorridorBlock, WallBlock, RugBlock, CheckerboardBlock, ScatterBlock>;

// A KHR_lights_punctual light; it shines along its node's -z, which the writer rotates onto
// `direction`.
struct LightSpec {
  std::string name;                           // default "light" and its index
  std::string type = "directional";           // directional | point | spot
  Eigen::Vector3d direction{0.3, -1.0, 0.4};  // where the light travels (directional, spot)
  Eigen::Vector3d position{0.0, 2.4, 2.0};    // point, spot
  Eigen::Vector3d color{1.0, 1.0, 1.0};       // linear RGB
  double intensity = 1.0;  // glTF units: lux (directional), candela (point, spot)
  double range_m = 0.0;    // 0: unlimited
  double inner_cone_deg = 0.0, outer_cone_deg = 45.0;  // spot
};

struct SceneSpec {
  std::string name = "custom";
  std::string description;
  double floor_y = 0.0;  // the driving surface's height; written to the scene's extras if not 0
  std::vector<Block> objects;
  std::vector<LightSpec> lights;
};

// Parses a spec (docs/scenegen.md). Missing fields take their defaults; unknown keys, unknown
// block types and out-of-range values throw InputError "SOURCE: objects[i].key: problem".
SceneSpec ParseSceneSpec(const nlohmann::json& spec, const std::string& source);
// Reads and parses a JSON spec file; InputError names the file.
SceneSpec ReadSceneSpec(const std::string& path);
// Every field written explicitly (defaults filled in): parsing it gives the same scene.
nlohmann::json SpecToJson(const SceneSpec& spec);

// The named presets, in a fixed order, and their specs; OptionError("preset", ...) for an unknown
// name (the caller names where the name came from).
std::vector<std::string> PresetNames();
SceneSpec PresetSpec(const std::string& name);

struct ScenegenOptions {
  int texture_px = 256;     // side of most textures (carpet and checker: half); <= 512
  int png_compression = 9;  // 0..9
  std::size_t max_triangles = 2'000'000;  // a spec beyond this is refused (InputError)
  void Check() const;                     // throws OptionError naming the field
};

struct GeneratedScene {
  std::string glb;  // the .glb file's bytes
  std::size_t triangles = 0;
  int nodes = 0;      // mesh nodes (one per labelled part)
  int textures = 0;   // images
  int scattered = 0;  // objects the scatter blocks placed (may be fewer than asked)
};

// Builds the scene. Same spec, seed and options give the same bytes; the seed drives textures
// and scatter placements. Throws InputError (naming the spec) for a scene that cannot be built.
GeneratedScene GenerateScene(const SceneSpec& spec, std::uint32_t seed,
                             const ScenegenOptions& options = {});
std::string GenerateGlb(const SceneSpec& spec, std::uint32_t seed);
// Write the bytes with core/depth_io.h's WriteTextAtomic (a scene and its spec: WriteTextsAtomic).

}  // namespace floorbench::sim
