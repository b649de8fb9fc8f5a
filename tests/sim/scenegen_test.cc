// The scene generator against its spec: generated .glb files go through the real loader and the
// ray caster, and what they hit (height, label, depth, texture colour) is checked against the
// numbers in the spec and the conventions of docs/scenegen.md.
#include "sim/scenegen/scenegen.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/depth_io.h"
#include "core/types.h"
#include "sim/gltf_loader.h"
#include "sim/raycaster.h"
#include "tests/testing/temp_dir_test.h"

namespace floorbench::sim {
namespace {

using nlohmann::json;
constexpr double kDeg = std::numbers::pi / 180.0;

template <typename T>
const T& FindBlock(const SceneSpec& spec) {
  for (const Block& block : spec.objects) {
    if (const T* b = std::get_if<T>(&block)) return *b;
  }
  throw std::logic_error(std::string("no ") + T::kType + " block in " + spec.name);
}

const Mesh& FindMesh(const Scene& scene, const std::string& name) {
  for (const Mesh& mesh : scene.meshes) {
    if (mesh.name == name) return mesh;
  }
  throw std::logic_error("no mesh " + name);
}

bool StartsWith(const std::string& text, const std::string& prefix) {
  return text.compare(0, prefix.size(), prefix) == 0;
}

// The JSON chunk of a .glb.
json GlbJson(const std::string& glb) {
  std::uint32_t length = 0;
  std::memcpy(&length, glb.data() + 12, 4);
  return json::parse(glb.substr(20, length));
}

// What a ray straight down from (x, from_y, z) hits first.
struct Hit {
  double y = 0;  // height of the hit (only when depth returned)
  bool depth = false;
  Label label = Label::kInvalid;
  bool no_return = false;
};

Hit Down(const RayCaster& caster, double x, double z, double from_y = 4.0) {
  CameraIntrinsics k;
  k.width = k.height = 3;
  k.cx = k.cy = 1;
  k.fx = k.fy = 100;
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  // Camera x = world x, image down = world +z, optical axis = world -y.
  world_from_camera.linear() << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  world_from_camera.translation() = Eigen::Vector3d(x, from_y, z);
  const CastResult r = caster.Cast(k, world_from_camera);
  Hit hit;
  hit.depth = r.depth(1, 1) > 0;
  hit.y = from_y - r.depth(1, 1);
  hit.label = static_cast<Label>(r.labels(1, 1));
  hit.no_return = r.no_return(1, 1) != 0;
  return hit;
}

class ScenegenTest : public test::TempDirTest {
 protected:
  Scene Load(const std::string& glb, const std::string& name = "scene.glb") {
    WriteTextAtomic(glb, Path(name));
    Scene scene = LoadGltfScene(Path(name));
    EXPECT_TRUE(scene.warnings.empty()) << scene.warnings.front();
    return scene;
  }
  Scene Generate(const SceneSpec& spec, std::uint32_t seed = 1) {
    return Load(GenerateGlb(spec, seed));
  }
  static SceneSpec Spec(const json& j) { return ParseSceneSpec(j, "test"); }
};

TEST_F(ScenegenTest, EveryPresetLoadsWithoutWarningsWithTexturesAndModestSize) {
  ASSERT_EQ(PresetNames().size(), 8u);
  for (const std::string& name : PresetNames()) {
    const SceneSpec spec = PresetSpec(name);
    EXPECT_EQ(spec.name, name);
    EXPECT_FALSE(spec.description.empty()) << name;
    const GeneratedScene generated = GenerateScene(spec, 1);
    EXPECT_LT(generated.glb.size(), 2u << 20) << name;
    EXPECT_LT(generated.triangles, 5000u) << name;
    const Scene scene = Load(generated.glb, name + ".glb");
    EXPECT_TRUE(scene.labelled) << name;
    EXPECT_FALSE(scene.textures.empty()) << name;
    EXPECT_EQ(scene.TriangleCount(), generated.triangles) << name;
    EXPECT_EQ(scene.floor_y, spec.floor_y) << name;
    for (const Mesh& mesh : scene.meshes) {
      EXPECT_EQ(mesh.uvs.size(), mesh.vertices.size()) << name << " " << mesh.name;
      ASSERT_GE(mesh.material, 0) << name << " " << mesh.name;
    }
    for (const cv::Mat3b& texture : scene.textures) {
      EXPECT_LE(std::max(texture.cols, texture.rows), 512) << name;
    }
  }
}

TEST_F(ScenegenTest, EveryNodeIsLabelledAndEveryPrimitiveHasNormalsAndUvs) {
  for (const std::string& name : PresetNames()) {
    const json gltf = GlbJson(GenerateGlb(PresetSpec(name), 1));
    int meshes = 0;
    for (const json& node : gltf["nodes"]) {
      if (!node.contains("mesh")) continue;
      ++meshes;
      const std::string label = node["extras"]["label"];
      const std::optional<Label> parsed = ParseLabelName(label);
      EXPECT_TRUE(parsed.has_value() && *parsed != Label::kInvalid) << label;
      for (const json& primitive : gltf["meshes"][node["mesh"].get<int>()]["primitives"]) {
        for (const char* attribute : {"POSITION", "NORMAL", "TEXCOORD_0"}) {
          EXPECT_TRUE(primitive["attributes"].contains(attribute)) << name << " " << attribute;
        }
      }
    }
    EXPECT_GT(meshes, 0);
    for (const json& image : gltf["images"]) {
      EXPECT_TRUE(image.contains("bufferView")) << name;
      EXPECT_EQ(image["mimeType"], "image/png");
      EXPECT_FALSE(image.contains("uri"));
    }
    for (const json& sampler : gltf["samplers"]) {
      EXPECT_EQ(sampler["wrapS"], 10497);
      EXPECT_EQ(sampler["wrapT"], 10497);
    }
  }
}

TEST_F(ScenegenTest, FloorIsGroundAtFloorYAndOnlyFloorsMatsAndRampsAreGround) {
  for (const std::string& name : PresetNames()) {
    const SceneSpec spec = PresetSpec(name);
    const Scene scene = Generate(spec);
    const RayCaster caster(scene);
    // Around the robot's start, which every preset keeps clear.
    for (const auto& [x, z] : {std::pair{0.0, 0.3}, {0.3, -0.3}, {-0.4, 0.2}, {0.0, 0.0}}) {
      const Hit hit = Down(caster, x, z);
      ASSERT_TRUE(hit.depth) << name;
      EXPECT_EQ(hit.label, Label::kGround) << name << " at " << x << ", " << z;
      EXPECT_NEAR(hit.y, spec.floor_y, 1e-4) << name;
    }
    for (const Mesh& mesh : scene.meshes) {
      for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        if (mesh.labels[t] != Label::kGround || StartsWith(mesh.name, "ramp")) continue;
        for (int i = 0; i < 3; ++i) {
          const float y = mesh.vertices[static_cast<std::size_t>(mesh.triangles[t][i])].y();
          ASSERT_NEAR(y, spec.floor_y, 0.01) << name << " " << mesh.name;
        }
      }
    }
  }
}

TEST_F(ScenegenTest, TexturesHaveCornersAndUvsArePhysical) {
  const Scene scene = Generate(PresetSpec("lab_clutter"));
  for (const cv::Mat3b& texture : scene.textures) {
    cv::Mat1b gray;
    cv::cvtColor(texture, gray, cv::COLOR_BGR2GRAY);
    if (cv::countNonZero(gray != gray(0, 0)) == 0) continue;  // none expected, but say so
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(gray, corners, 500, 0.01, 3, cv::noArray(), 3, true);
    EXPECT_GE(corners.size(), 20u) << texture.cols << "x" << texture.rows;
  }
  // Floor tiles repeat every 1.2 m: a UV step of 1 is 1.2 m on the floor.
  const Mesh& floor = FindMesh(scene, "room0/floor");
  for (const Eigen::Vector3i& t : floor.triangles) {
    for (int i = 0; i < 3; ++i) {
      const auto a = static_cast<std::size_t>(t[i]), b = static_cast<std::size_t>(t[(i + 1) % 3]);
      EXPECT_NEAR((floor.uvs[b] - floor.uvs[a]).norm() * 1.2,
                  (floor.vertices[b] - floor.vertices[a]).norm(), 1e-4);
    }
  }
  // A shelf face (wood, 1.2 m): the same on vertical faces.
  const Mesh& shelf = FindMesh(scene, "shelf/body");
  for (const Eigen::Vector3i& t : shelf.triangles) {
    const auto a = static_cast<std::size_t>(t[0]), b = static_cast<std::size_t>(t[1]);
    EXPECT_NEAR((shelf.uvs[b] - shelf.uvs[a]).norm() * 1.2,
                (shelf.vertices[b] - shelf.vertices[a]).norm(), 1e-4);
  }
}

TEST_F(ScenegenTest, StairTreadSeenFromTheTopLandingIsDropAtItsDepth) {
  const SceneSpec spec = PresetSpec("stairs_down");
  const StairsDownBlock& stairs = FindBlock<StairsDownBlock>(spec);
  const Scene scene = Generate(spec);
  const RayCaster caster(scene);
  CameraPose pose = CameraPose::FromRig(0.6, 55);
  pose.z_m = stairs.position.z() - 0.2;
  const Eigen::Isometry3d world_from_camera = pose.WorldFromCamera();
  const Eigen::Vector3d c = world_from_camera.translation();
  const CameraIntrinsics k = KinectV1DepthIntrinsics();
  const CastResult r = caster.Cast(k, world_from_camera);
  const double z0 = stairs.position.z(), rise = stairs.rise_m, run = stairs.run_m;
  int checked = 0;
  for (int i = 0; i < stairs.steps; ++i) {
    // Tread i: y = -(i + 1) rise over z in [z0 + i run, z0 + (i + 1) run]. A point 3/4 along it
    // is in view if the sight line clears the nosing of the tread above it by 2 cm.
    const Eigen::Vector3d middle(0, -(i + 1) * rise, z0 + (i + 0.75) * run);
    const double nosing_z = z0 + i * run;
    const double sight_y = c.y() + (middle.y() - c.y()) * (nosing_z - c.z()) / (middle.z() - c.z());
    if (sight_y < -i * rise + 0.02) continue;
    const Eigen::Vector2d uv = k.Project(world_from_camera.inverse() * middle);
    const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
    if (u < 0 || v < 0 || u >= k.width || v >= k.height) continue;
    // Where that pixel's ray meets the tread's plane, and its z-depth.
    const Eigen::Vector3d ray = world_from_camera.linear() * k.Ray(u, v);
    const double depth = (middle.y() - c.y()) / ray.y();
    const Eigen::Vector3d p = c + depth * ray;
    ASSERT_GT(p.z(), nosing_z + 0.01);
    ASSERT_LT(p.z(), nosing_z + run - 0.01);
    EXPECT_NEAR(r.depth(v, u), depth, 1e-3) << "tread " << i;
    EXPECT_EQ(r.labels(v, u), ToByte(Label::kDropOff)) << "tread " << i;
    ++checked;
  }
  EXPECT_GE(checked, 3);
}

TEST_F(ScenegenTest, OpeningsHaveNoFloorOverThemAndFloorAllAround) {
  const SceneSpec spec = PresetSpec("stairs_down");
  const StairsDownBlock& stairs = FindBlock<StairsDownBlock>(spec);
  const Scene scene = Generate(spec);
  const RayCaster caster(scene);
  const double x0 = stairs.position.x() - stairs.width_m / 2, x1 = x0 + stairs.width_m;
  const double z0 = stairs.position.z(), z1 = z0 + stairs.steps * stairs.run_m;
  for (double x = x0 + 0.02; x < x1; x += 0.1) {
    for (double z = z0 + 0.02; z < z1; z += 0.1) {
      const Hit hit = Down(caster, x, z);
      ASSERT_TRUE(hit.depth);
      EXPECT_EQ(hit.label, Label::kDropOff) << x << ", " << z;
      EXPECT_LT(hit.y, -0.1) << x << ", " << z;
    }
  }
  for (const auto& [x, z] : {std::pair{x0 - 0.02, 0.5 * (z0 + z1)},
                             {x1 + 0.02, z0 + 0.3},
                             {0.0, z0 - 0.02},
                             {0.3, z1 + 0.02}}) {
    const Hit hit = Down(caster, x, z);
    EXPECT_EQ(hit.label, Label::kGround) << x << ", " << z;
    EXPECT_NEAR(hit.y, 0.0, 1e-4);
  }
  // Pits and holes, also where two openings share a floor.
  const Scene pits = Generate(Spec({{"objects",
                                     {{{"type", "room"}},
                                      {{"type", "pit"}, {"position", {-1, 2}}, {"depth_m", 0.25}},
                                      {{"type", "hole"}, {"position", {1, 3}}}}}}));
  const RayCaster pit_caster(pits);
  const Hit pit = Down(pit_caster, -1, 2), hole = Down(pit_caster, 1.2, 3.1);
  EXPECT_EQ(pit.label, Label::kDropOff);
  EXPECT_NEAR(pit.y, -0.25, 1e-4);
  EXPECT_EQ(hole.label, Label::kDropOff);
  EXPECT_NEAR(hole.y, -HoleBlock().depth_m, 1e-4);
  EXPECT_EQ(Down(pit_caster, -1.42, 2).label, Label::kGround);
  EXPECT_EQ(Down(pit_caster, 1, 3.32).label, Label::kGround);
}

TEST_F(ScenegenTest, BoxAndTableTopsAreObstaclesAtTheirSpecHeights) {
  const Scene scene = Generate(Spec(
      {{"objects",
        {{{"type", "floor"}},
         {{"type", "box"}, {"position", {1, 2}}, {"size", {0.4, 0.7, 0.4}}, {"yaw_deg", 30}},
         {{"type", "box"}, {"position", {-1, 0.2, 2}}, {"size", {0.3, 0.3, 0.3}}},
         {{"type", "table"}, {"position", {0, 4}}, {"height_m", 0.8}},
         {{"type", "cylinder"}, {"position", {2, 1}}, {"radius_m", 0.25}, {"height_m", 0.6}}}}}));
  const RayCaster caster(scene);
  // Yaw turns local (x, z) into world (c x + s z, -s x + c z). Local (0.19, 0.19) is inside the
  // turned footprint but outside the unturned one; world offset (0.19, -0.19) is the other way
  // round (its local x is 0.26).
  const double c = std::cos(30 * kDeg), s = std::sin(30 * kDeg);
  for (const auto& [x, z] :
       {std::pair{1.0, 2.0}, {1 + 0.19 * c + 0.19 * s, 2 - 0.19 * s + 0.19 * c}}) {
    const Hit hit = Down(caster, x, z);
    EXPECT_EQ(hit.label, Label::kObstacle) << x << ", " << z;
    EXPECT_NEAR(hit.y, 0.7, 1e-4);
  }
  const Hit outside = Down(caster, 1.19, 2 - 0.19);
  EXPECT_EQ(outside.label, Label::kGround);
  EXPECT_NEAR(Down(caster, -1, 2).y, 0.5, 1e-4);  // raised: 0.2 + 0.3
  const Hit table = Down(caster, 0.1, 4.1);
  EXPECT_EQ(table.label, Label::kObstacle);
  EXPECT_NEAR(table.y, 0.8, 1e-4);
  const Hit cylinder = Down(caster, 2.1, 1.1);
  EXPECT_EQ(cylinder.label, Label::kObstacle);
  EXPECT_NEAR(cylinder.y, 0.6, 1e-4);
}

TEST_F(ScenegenTest, AbsorbingAndSpecularObjectsReturnNoDepth) {
  const Scene scene = Generate(Spec(
      {{"objects",
        {{{"type", "floor"}},
         {{"type", "box"}, {"name", "cloth"}, {"position", {-1, 2}}, {"material", "absorbing"}},
         {{"type", "cylinder"}, {"name", "steel"}, {"position", {1, 2}}, {"material", "specular"}},
         {{"type", "box"}, {"name", "plain"}, {"position", {0, 3}}}}}}));
  for (const char* name : {"cloth/body", "steel/body"}) {
    const Mesh& mesh = FindMesh(scene, name);
    EXPECT_TRUE(scene.materials[static_cast<std::size_t>(mesh.material)].no_return) << name;
  }
  EXPECT_FALSE(
      scene.materials[static_cast<std::size_t>(FindMesh(scene, "plain/body").material)].no_return);
  const RayCaster caster(scene);
  for (const auto& [x, z] : {std::pair{-1.0, 2.0}, {1.0, 2.0}}) {
    const Hit hit = Down(caster, x, z);
    EXPECT_FALSE(hit.depth);
    EXPECT_TRUE(hit.no_return);
    EXPECT_EQ(hit.label, Label::kObstacle);
  }
  const Hit plain = Down(caster, 0, 3);
  EXPECT_TRUE(plain.depth);
  EXPECT_FALSE(plain.no_return);
}

// Samples the board texture at a world point on the mat through the squares' mesh UVs.
int BoardGrayAt(const Scene& scene, const Mesh& mesh, const Eigen::Vector3d& p) {
  for (const Eigen::Vector3i& t : mesh.triangles) {
    Eigen::Vector2d v[3];
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3f& q = mesh.vertices[static_cast<std::size_t>(t[i])];
      v[i] = {q.x(), q.z()};
    }
    Eigen::Matrix2d m;
    m << v[1] - v[0], v[2] - v[0];
    const Eigen::Vector2d w = m.inverse() * (Eigen::Vector2d(p.x(), p.z()) - v[0]);
    if (w.x() < -1e-9 || w.y() < -1e-9 || w.sum() > 1 + 1e-9) continue;
    const Eigen::Vector2f uv = mesh.uvs[static_cast<std::size_t>(t[0])] * (1 - w.sum()) +
                               mesh.uvs[static_cast<std::size_t>(t[1])] * w.x() +
                               mesh.uvs[static_cast<std::size_t>(t[2])] * w.y();
    const int material_texture = scene.materials[static_cast<std::size_t>(mesh.material)].texture;
    const cv::Mat3b& image = scene.textures[static_cast<std::size_t>(material_texture)];
    const int col = static_cast<int>(std::floor(uv.x() * image.cols));
    const int row = static_cast<int>(std::floor(uv.y() * image.rows));
    const cv::Vec3b bgr = image(row, col);
    return (bgr[0] + bgr[1] + bgr[2]) / 3;
  }
  return -1;
}

TEST_F(ScenegenTest, CheckerboardCornersLieWhereTheDocsSay) {
  const json rotated = {{"type", "checkerboard"}, {"name", "turned"}, {"position", {1.5, 0.0, 3}},
                        {"yaw_deg", 30},          {"rows", 4},        {"cols", 5},
                        {"square_m", 0.08}};
  SceneSpec spec = PresetSpec("checkerboard_floor");
  spec.objects.push_back(Spec({{"objects", {rotated}}}).objects[0]);
  const Scene scene = Generate(spec);
  for (const CheckerboardBlock* board : {&std::get<CheckerboardBlock>(spec.objects[1]),
                                         &std::get<CheckerboardBlock>(spec.objects[2])}) {
    const Mesh& mesh = FindMesh(scene, board->name + "/squares");
    const Eigen::Matrix3d turn =
        Eigen::AngleAxisd(board->yaw_deg * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const double sq = board->square_m;
    // The documented corner (r, c) in the world.
    auto corner = [&](double r, double c) {
      const Eigen::Vector3d local((c - board->cols / 2.0) * sq, board->thickness_m,
                                  (r - board->rows / 2.0) * sq);
      return Eigen::Vector3d(board->position + turn * local);
    };
    // The squares' face spans exactly corners (0, 0) to (rows, cols) at the mat's top.
    for (const Eigen::Vector3f& v : mesh.vertices) {
      bool on_a_corner = false;
      for (int r : {0, board->rows}) {
        for (int c : {0, board->cols})
          on_a_corner |= (v.cast<double>() - corner(r, c)).norm() < 1e-5;
      }
      EXPECT_TRUE(on_a_corner) << v.transpose();
    }
    EXPECT_EQ(Down(RayCaster(scene), corner(0.5, 0.5).x(), corner(0.5, 0.5).z()).label,
              Label::kGround);
    // Around each inner corner, the four squares alternate: (r, c) is black when r + c is even.
    int checked = 0;
    for (int r = 1; r < board->rows; ++r) {
      for (int c = 1; c < board->cols; ++c) {
        for (const double dr : {-0.25, 0.25}) {
          for (const double dc : {-0.25, 0.25}) {
            const int sr = dr < 0 ? r - 1 : r, sc = dc < 0 ? c - 1 : c;
            const int gray = BoardGrayAt(scene, mesh, corner(r + dr, c + dc));
            ASSERT_GE(gray, 0);
            if ((sr + sc) % 2 == 0) {
              ASSERT_LT(gray, 40) << board->name << " square " << sr << "," << sc;
            } else {
              ASSERT_GT(gray, 215) << board->name << " square " << sr << "," << sc;
            }
            ++checked;
          }
        }
      }
    }
    EXPECT_EQ(checked, 4 * (board->rows - 1) * (board->cols - 1));
  }
}

TEST_F(ScenegenTest, TableEdgeTopIsGroundAndTheRoomFloorBelowIsDrop) {
  const SceneSpec spec = PresetSpec("table_edge");
  EXPECT_EQ(GlbJson(GenerateGlb(spec, 1))["scenes"][0]["extras"]["floor_y"], 0.75);
  EXPECT_FALSE(
      GlbJson(GenerateGlb(PresetSpec("office"), 1))["scenes"][0]["extras"].contains("floor_y"));
  const TableBlock& table = FindBlock<TableBlock>(spec);
  const Scene scene = Generate(spec);
  const RayCaster caster(scene);
  const Hit top = Down(caster, 0.5, table.top_size.y() / 2 - 0.05);
  EXPECT_EQ(top.label, Label::kGround);
  EXPECT_NEAR(top.y, 0.75, 1e-4);
  const Hit below = Down(caster, -0.5, table.top_size.y() / 2 + 0.3);
  EXPECT_EQ(below.label, Label::kDropOff);
  EXPECT_NEAR(below.y, 0.0, 1e-4);
}

TEST_F(ScenegenTest, RampSurfaceRisesAndCarriesTheLabelItsSpecGives) {
  const SceneSpec spec = PresetSpec("ramp");
  const RampBlock& ramp = FindBlock<RampBlock>(spec);
  const Scene scene = Generate(spec);
  const RayCaster caster(scene);
  for (const double f : {0.25, 0.5, 0.9}) {
    const Hit hit = Down(caster, 0.1, ramp.position.z() + f * ramp.length_m);
    EXPECT_EQ(hit.label, Label::kGround);
    EXPECT_NEAR(hit.y, f * ramp.rise_m, 1e-4);
  }
  const Scene obstacle = Generate(
      Spec({{"objects", {{{"type", "floor"}}, {{"type", "ramp"}, {"label", "obstacle"}}}}}));
  EXPECT_EQ(Down(RayCaster(obstacle), 0, RampBlock().position.z() + 0.5).label, Label::kObstacle);
  // drop_off, and "drop" as older specs spell it; written back as drop_off.
  for (const char* name : {"drop_off", "drop"}) {
    const SceneSpec drop =
        Spec({{"objects", {{{"type", "floor"}}, {{"type", "ramp"}, {"label", name}}}}});
    EXPECT_EQ(FindBlock<RampBlock>(drop).label, Label::kDropOff) << name;
    EXPECT_EQ(SpecToJson(drop)["objects"][1]["label"], "drop_off") << name;
    EXPECT_EQ(Down(RayCaster(Generate(drop)), 0, RampBlock().position.z() + 0.5).label,
              Label::kDropOff)
        << name;
  }
  EXPECT_THROW(Spec({{"objects", {{{"type", "ramp"}, {"label", "invalid"}}}}}), InputError);
}

TEST_F(ScenegenTest, LightsAreWrittenAsStandardKhrLightsPunctual) {
  const SceneSpec spec =
      Spec({{"objects", {{{"type", "floor"}}}},
            {"lights",
             {{{"type", "directional"}, {"direction", {0.3, -1, 0.4}}, {"intensity", 2}},
              {{"type", "point"}, {"position", {1, 2, 3}}, {"color", {1, 0.9, 0.8}}},
              {{"type", "spot"},
               {"position", {0, 2, 1}},
               {"direction", {0, 0, 1}},
               {"outer_cone_deg", 30},
               {"inner_cone_deg", 10}}}}});
  const json gltf = GlbJson(GenerateGlb(spec, 1));
  const auto& used = gltf["extensionsUsed"];
  EXPECT_NE(std::find(used.begin(), used.end(), "KHR_lights_punctual"), used.end());
  const json& lights = gltf["extensions"]["KHR_lights_punctual"]["lights"];
  ASSERT_EQ(lights.size(), 3u);
  EXPECT_EQ(lights[0]["type"], "directional");
  EXPECT_EQ(lights[0]["intensity"], 2.0);
  EXPECT_EQ(lights[1]["color"], json({1.0, 0.9, 0.8}));
  EXPECT_NEAR(lights[2]["spot"]["outerConeAngle"].get<double>(), 30 * kDeg, 1e-12);
  EXPECT_NEAR(lights[2]["spot"]["innerConeAngle"].get<double>(), 10 * kDeg, 1e-12);
  std::set<int> referenced;
  for (const json& node : gltf["nodes"]) {
    if (!node.contains("extensions")) continue;
    const int index = node["extensions"]["KHR_lights_punctual"]["light"];
    referenced.insert(index);
    const LightSpec& light = spec.lights[static_cast<std::size_t>(index)];
    if (light.type != "point") {  // the node's -z turned onto the direction
      const json& q = node["rotation"];
      const Eigen::Quaterniond rotation(q[3], q[0], q[1], q[2]);
      EXPECT_LT((rotation * Eigen::Vector3d(0, 0, -1) - light.direction.normalized()).norm(), 1e-9);
    }
    if (light.type != "directional") {
      EXPECT_EQ(node["translation"],
                json({light.position.x(), light.position.y(), light.position.z()}));
    }
  }
  EXPECT_EQ(referenced, (std::set<int>{0, 1, 2}));
}

TEST_F(ScenegenTest, SameSeedSameBytesOtherSeedOtherTexturesAndPlacements) {
  for (const std::string& name : PresetNames()) {
    const SceneSpec spec = PresetSpec(name);
    const std::string glb = GenerateGlb(spec, 7);
    EXPECT_EQ(glb, GenerateGlb(spec, 7)) << name;
    // The written spec regenerates the same scene.
    EXPECT_EQ(glb, GenerateGlb(ParseSceneSpec(SpecToJson(spec), "round trip"), 7)) << name;
  }
  const SceneSpec spec = PresetSpec("lab_clutter");
  const Scene a = Load(GenerateGlb(spec, 1), "a.glb"), b = Load(GenerateGlb(spec, 2), "b.glb");
  ASSERT_EQ(a.textures.size(), b.textures.size());
  int different_textures = 0;
  for (std::size_t i = 0; i < a.textures.size(); ++i) {
    if (a.textures[i].size() != b.textures[i].size() ||
        cv::norm(a.textures[i], b.textures[i], cv::NORM_L1) > 0) {
      ++different_textures;
    }
  }
  EXPECT_GT(different_textures, 0);
  auto scattered = [](const Scene& scene) {
    std::vector<float> xs;
    for (const Mesh& mesh : scene.meshes) {
      if (StartsWith(mesh.name, "clutter/")) xs.push_back(mesh.vertices[0].x());
    }
    return xs;
  };
  EXPECT_NE(scattered(a), scattered(b));
}

// Distance between two convex polygons that do not overlap: the least vertex-to-edge distance.
double PolygonGap(const std::vector<cv::Point2d>& a, const std::vector<cv::Point2d>& b) {
  double gap = 1e9;
  for (const auto* p : {&a, &b}) {
    const auto& q = p == &a ? b : a;
    for (const cv::Point2d& v : *p) {
      for (std::size_t i = 0; i < q.size(); ++i) {
        const Eigen::Vector2d s0(q[i].x, q[i].y),
            s1(q[(i + 1) % q.size()].x, q[(i + 1) % q.size()].y);
        const Eigen::Vector2d x(v.x, v.y), d = s1 - s0;
        const double t = std::clamp((x - s0).dot(d) / d.squaredNorm(), 0.0, 1.0);
        gap = std::min(gap, (s0 + t * d - x).norm());
      }
    }
  }
  return gap;
}

TEST_F(ScenegenTest, ScatterKeepsItsGapsAndLeavesTheStartClear) {
  const SceneSpec spec = PresetSpec("lab_clutter");
  const ScatterBlock& scatter = FindBlock<ScatterBlock>(spec);
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    const GeneratedScene generated = GenerateScene(spec, seed);
    EXPECT_GE(generated.scattered, scatter.count * 3 / 4) << seed;
    const Scene scene = Load(generated.glb);
    // Each scattered object's footprint on the floor, as a convex polygon.
    std::vector<std::vector<cv::Point2d>> footprints;
    for (const Mesh& mesh : scene.meshes) {
      if (!StartsWith(mesh.name, "clutter/")) continue;
      std::vector<cv::Point2f> points, hull;
      for (const Eigen::Vector3f& v : mesh.vertices) points.emplace_back(v.x(), v.z());
      cv::convexHull(points, hull);
      footprints.emplace_back(hull.begin(), hull.end());
      for (const cv::Point2f& p : hull) {
        EXPECT_GE(std::hypot(p.x, p.y), scatter.keep_clear_m - 1e-4) << mesh.name;
      }
    }
    EXPECT_EQ(static_cast<int>(footprints.size()), generated.scattered);
    for (std::size_t i = 0; i < footprints.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        EXPECT_GE(PolygonGap(footprints[i], footprints[j]), scatter.min_gap_m - 1e-4)
            << i << " " << j;
      }
    }
  }
}

TEST_F(ScenegenTest, SpecJsonFillsEveryDefaultAndParsesBackTheSame) {
  const SceneSpec spec =
      Spec({{"objects", {{{"type", "box"}}, {{"type", "wall"}, {"position", {0, 3}}}}}});
  const json j = SpecToJson(spec);
  const json& box = j["objects"][0];
  EXPECT_EQ(box["type"], "box");
  EXPECT_EQ(box["name"], "box0");
  EXPECT_EQ(box["size"], json({0.5, 0.5, 0.5}));
  EXPECT_EQ(box["position"], json({0.0, 0.0, 2.0}));
  EXPECT_EQ(box["texture"], "printed");
  EXPECT_EQ(box["texture_size_m"], 0.6);
  EXPECT_EQ(box["material"], "default");
  EXPECT_EQ(j["objects"][1]["position"], json({0.0, 0.0, 3.0}));
  EXPECT_EQ(SpecToJson(ParseSceneSpec(j, "again")), j);
  // [x, z] positions sit on floor_y.
  const SceneSpec raised =
      Spec({{"floor_y", 0.4}, {"objects", {{{"type", "box"}, {"position", {1, 2}}}}}});
  EXPECT_EQ(std::get<BoxBlock>(raised.objects[0]).position, Eigen::Vector3d(1, 0.4, 2));
}

TEST_F(ScenegenTest, BadSpecsThrowInputErrorNamingTheKey) {
  auto expect_error = [](const json& j, const std::vector<std::string>& parts) {
    try {
      ParseSceneSpec(j, "bad.json");
      ADD_FAILURE() << "no error for " << j.dump();
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_TRUE(StartsWith(what, "bad.json: ")) << what;
      for (const std::string& part : parts) EXPECT_NE(what.find(part), std::string::npos) << what;
    }
  };
  expect_error({{"objects", {{{"type", "sofa"}}}}}, {"objects[0].type", "sofa"});
  expect_error({{"objects", {{{"type", "box"}, {"size", {0.5, -1, 0.5}}}}}},
               {"objects[0].size", "must be in (0, 1000]"});
  expect_error({{"objects", {{{"type", "room"}}, {{"type", "box"}, {"yaw_deg", "ten"}}}}},
               {"objects[1].yaw_deg", "must be a number"});
  expect_error({{"objects", {{{"type", "box"}, {"heigth", 1}}}}},
               {"objects[0].heigth", "unknown key"});
  expect_error({{"objects", {{{"type", "box"}, {"position", {1}}}}}}, {"objects[0].position"});
  expect_error({{"objects", {{{"type", "stairs_down"}, {"yaw_deg", 45}}}}},
               {"objects[0].yaw_deg", "multiple of 90"});
  expect_error({{"objects", {{{"type", "stairs_down"}, {"steps", 2.5}}}}}, {"objects[0].steps"});
  expect_error({{"objects", {{{"type", "table"}, {"overhang_m", 0.6}}}}},
               {"objects[0].overhang_m"});
  expect_error({{"objects", {{{"type", "box"}, {"material", "glass"}}}}},
               {"objects[0].material", "glass"});
  expect_error({{"objects", {{{"type", "rug"}, {"thickness_m", 0.05}}}}},
               {"objects[0].thickness_m"});
  expect_error({{"objects", {{{"type", "scatter"}, {"area", {2, 1, -2, 4}}}}}},
               {"objects[0].area"});
  expect_error({{"objects", {{{"type", "box"}, {"color", {1.5, 0, 0}}}}}}, {"objects[0].color"});
  expect_error({{"objects", json::array()}, {"lights", {{{"type", "laser"}}}}}, {"lights[0].type"});
  expect_error({{"objects", {{{"size", 1}}}}}, {"objects[0].type"});
  expect_error({{"objects", {1}}}, {"objects[0]"});
  expect_error({{"floor_y", "high"}, {"objects", json::array()}}, {"floor_y"});
  expect_error({{"object", json::array()}}, {"objects"});
  expect_error({{"objects", json::array()}, {"extra", 1}}, {"extra", "unknown key"});
  expect_error({{"objects", {{{"type", "box"}, {"name", "a"}}, {{"type", "wall"}, {"name", "a"}}}}},
               {"objects[1].name", "'a'"});
  expect_error({{"objects", {{{"type", "box"}}, {{"type", "box"}, {"name", "box0"}}}}},
               {"objects[1].name", "'box0'"});
  try {
    PresetSpec("nope");
    ADD_FAILURE();
  } catch (const OptionError& e) {
    EXPECT_EQ(e.key(), "preset");
    EXPECT_NE(e.problem().find("nope"), std::string::npos);
  }
  EXPECT_THROW(ReadSceneSpec(Path("missing.json")), InputError);
  try {
    ReadSceneSpec(WriteText("broken.json", "{\"objects\": ["));
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_TRUE(StartsWith(e.what(), Path("broken.json") + ": not valid JSON")) << e.what();
  }
  try {
    ReadSceneSpec(WriteText("neg.json", R"({"objects": [{"type": "cylinder", "radius_m": -1}]})"));
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_TRUE(StartsWith(e.what(), Path("neg.json") + ": objects[0].radius_m")) << e.what();
  }
}

TEST_F(ScenegenTest, SpecsBuiltInCodeGetTheParsersChecksAndDefaults) {
  SceneSpec spec;
  spec.objects.push_back(FloorBlock{});
  BoxBlock box;  // no name, texture_size_m 0
  box.position = {0.5, 0, 2};
  spec.objects.push_back(box);
  const Scene scene = Generate(spec);
  const Mesh& mesh = FindMesh(scene, "box1/body");  // the default name
  const auto a = static_cast<std::size_t>(mesh.triangles[0][0]);
  const auto b = static_cast<std::size_t>(mesh.triangles[0][1]);
  EXPECT_NEAR((mesh.uvs[b] - mesh.uvs[a]).norm() * 0.6,  // printed repeats every 0.6 m
              (mesh.vertices[b] - mesh.vertices[a]).norm(), 1e-4);
  box.size.y() = -1;
  spec.objects[1] = box;
  try {
    GenerateGlb(spec, 1);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("objects[1].size"), std::string::npos) << e.what();
  }
}

TEST_F(ScenegenTest, AGeneratedSceneIsWrittenWholeOrNotAtAll) {
  const std::string glb = GenerateGlb(PresetSpec("wall_only"), 1);
  WriteTextAtomic(glb, Path("out.glb"));
  std::ifstream in(Path("out.glb"), std::ios::binary);
  const std::string read((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(read, glb);
  EXPECT_THROW(WriteTextAtomic(glb, Path("no_such_folder/out.glb")), InputError);
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir_)) {
    ++files;
    EXPECT_EQ(entry.path().filename(), "out.glb");
  }
  EXPECT_EQ(files, 1);
}

}  // namespace
}  // namespace floorbench::sim
