#include "sim/gltf_loader.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "core/types.h"
#include "tests/testing/cli.h"
#include "tests/testing/temp_dir_test.h"

namespace floorbench::sim {
namespace {

using nlohmann::json;

constexpr int kUByte = 5121;
constexpr int kUShort = 5123;
constexpr int kUInt = 5125;
constexpr int kFloat = 5126;

template <typename T>
std::vector<unsigned char> Bytes(const std::vector<T>& values) {
  std::vector<unsigned char> out(values.size() * sizeof(T));
  std::memcpy(out.data(), values.data(), out.size());
  return out;
}

// A glTF document under construction: JSON plus one binary buffer.
class Gltf {
 public:
  Gltf() {
    doc_ = {{"asset", {{"version", "2.0"}}},
            {"scenes", json::array({{{"nodes", json::array()}}})},
            {"scene", 0}};
  }

  int AddView(const std::vector<unsigned char>& bytes, int stride = 0) {
    while (bin_.size() % 4 != 0) bin_.push_back(0);
    json view = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", bytes.size()}};
    if (stride != 0) view["byteStride"] = stride;
    bin_.insert(bin_.end(), bytes.begin(), bytes.end());
    return Append("bufferViews", view);
  }

  int AddAccessor(int view, int component_type, const std::string& type, int count,
                  int byte_offset = 0) {
    return Append("accessors", {{"bufferView", view},
                                {"componentType", component_type},
                                {"type", type},
                                {"count", count},
                                {"byteOffset", byte_offset}});
  }

  int AddPositions(const std::vector<float>& xyz) {
    return AddAccessor(AddView(Bytes(xyz)), kFloat, "VEC3", static_cast<int>(xyz.size() / 3));
  }

  template <typename T>
  int AddIndices(const std::vector<T>& indices, int component_type) {
    return AddAccessor(AddView(Bytes(indices)), component_type, "SCALAR",
                       static_cast<int>(indices.size()));
  }

  int AddMesh(int positions, int indices = -1, int mode = -1, int material = -1) {
    json primitive = {{"attributes", {{"POSITION", positions}}}};
    if (indices != -1) primitive["indices"] = indices;
    if (mode != -1) primitive["mode"] = mode;
    if (material != -1) primitive["material"] = material;
    return Append("meshes", {{"primitives", json::array({primitive})}});
  }

  int AddNode(json node, bool root = true) {
    const int index = Append("nodes", std::move(node));
    if (root) doc_["scenes"][0]["nodes"].push_back(index);
    return index;
  }

  json& doc() { return doc_; }
  std::vector<unsigned char>& bin() { return bin_; }

  std::string WriteGltf(const std::filesystem::path& dir, const std::string& name) {
    const std::string bin_name = name + ".bin";
    doc_["buffers"] = json::array({{{"uri", bin_name}, {"byteLength", bin_.size()}}});
    WriteFile(dir / bin_name, bin_);
    const std::string text = doc_.dump(1);
    WriteFile(dir / (name + ".gltf"), std::vector<unsigned char>(text.begin(), text.end()));
    return (dir / (name + ".gltf")).string();
  }

  std::string WriteGlb(const std::filesystem::path& dir, const std::string& name) {
    doc_["buffers"] = json::array({{{"byteLength", bin_.size()}}});
    std::string text = doc_.dump();
    while (text.size() % 4 != 0) text.push_back(' ');
    std::vector<unsigned char> bin = bin_;
    while (bin.size() % 4 != 0) bin.push_back(0);
    std::vector<unsigned char> out;
    auto u32 = [&out](std::uint32_t v) {
      for (int i = 0; i < 4; ++i) out.push_back(static_cast<unsigned char>(v >> (8 * i)));
    };
    u32(0x46546C67);  // "glTF"
    u32(2);
    u32(static_cast<std::uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
    u32(static_cast<std::uint32_t>(text.size()));
    u32(0x4E4F534A);  // "JSON"
    out.insert(out.end(), text.begin(), text.end());
    u32(static_cast<std::uint32_t>(bin.size()));
    u32(0x004E4942);  // "BIN\0"
    out.insert(out.end(), bin.begin(), bin.end());
    WriteFile(dir / (name + ".glb"), out);
    return (dir / (name + ".glb")).string();
  }

  static void WriteFile(const std::filesystem::path& file, const std::vector<unsigned char>& b) {
    std::ofstream(file, std::ios::binary)
        .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  }

 private:
  int Append(const std::string& key, json value) {
    if (!doc_.contains(key)) doc_[key] = json::array();
    doc_[key].push_back(std::move(value));
    return static_cast<int>(doc_[key].size()) - 1;
  }

  json doc_;
  std::vector<unsigned char> bin_;
};

// Unit square in the local XZ plane at height y, facing +y (counter-clockwise from above).
int AddLevelQuad(Gltf* gltf, float y) {
  const int positions = gltf->AddPositions({0, y, 0, 0, y, 1, 1, y, 1, 1, y, 0});
  return gltf->AddMesh(positions, gltf->AddIndices<std::uint16_t>({0, 1, 2, 0, 2, 3}, kUShort));
}

// Axis-aligned unit cube with its lowest corner at (0, y0, 0), faces wound outwards.
int AddCube(Gltf* gltf, float y0) {
  std::vector<float> xyz;
  for (int i = 0; i < 8; ++i) {
    xyz.insert(xyz.end(), {float(i & 1), y0 + float((i >> 1) & 1), float((i >> 2) & 1)});
  }
  const std::vector<std::uint16_t> indices = {0, 1, 5, 0, 5, 4, 2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2,
                                              1, 3, 7, 1, 7, 5, 0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6};
  return gltf->AddMesh(gltf->AddPositions(xyz), gltf->AddIndices(indices, kUShort));
}

std::vector<Label> Labels(const Scene& scene, std::size_t mesh) {
  return scene.meshes.at(mesh).labels;
}

class GltfSceneTest : public test::TempDirTest {
 protected:
  // Loads, expecting an InputError that names the file.
  void ExpectInputError(const std::string& path, const std::string& fragment = "") {
    try {
      LoadGltfScene(path);
      ADD_FAILURE() << path << " loaded";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }

  // A one-quad document for the error cases to spoil.
  Gltf Floor() {
    Gltf gltf;
    gltf.AddNode({{"mesh", AddLevelQuad(&gltf, 0.0f)}});
    return gltf;
  }
};

TEST_F(GltfSceneTest, TrsNodePlacesQuadOnTheFloorAsGround) {
  Gltf gltf;
  // Square in the local XY plane facing +z; rotating -90 degrees about x turns +z into +y.
  const int positions = gltf.AddPositions({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
  const int mesh =
      gltf.AddMesh(positions, gltf.AddIndices<std::uint16_t>({0, 1, 2, 0, 2, 3}, kUShort));
  const double s = std::sqrt(0.5);
  gltf.AddNode({{"mesh", mesh},
                {"name", "floor"},
                {"translation", {3, 0, -1}},
                {"rotation", {-s, 0, 0, s}},
                {"scale", {2, 2, 2}}});
  const Scene scene = LoadGltfScene(gltf.WriteGltf(dir_, "trs"));
  ASSERT_EQ(scene.meshes.size(), 1u);
  const Mesh& m = scene.meshes[0];
  EXPECT_EQ(m.name, "floor");
  EXPECT_EQ(m.material, -1);
  ASSERT_EQ(m.vertices.size(), 4u);
  EXPECT_TRUE(m.vertices[1].isApprox(Eigen::Vector3f(5, 0, -1), 1e-6f));
  EXPECT_TRUE(m.vertices[2].isApprox(Eigen::Vector3f(5, 0, -3), 1e-6f));
  EXPECT_TRUE(m.vertices[3].isApprox(Eigen::Vector3f(3, 0, -3), 1e-6f));
  EXPECT_EQ(m.labels, std::vector<Label>(2, Label::kGround));
  EXPECT_EQ(scene.TriangleCount(), 2u);
  EXPECT_FALSE(scene.labelled);
  EXPECT_EQ(scene.floor_y, 0.0);
}

TEST_F(GltfSceneTest, GeometricLabels) {
  Gltf gltf;
  gltf.AddNode({{"mesh", AddLevelQuad(&gltf, 0.0f)}});
  gltf.AddNode({{"mesh", AddCube(&gltf, 0.5f)}});
  gltf.AddNode({{"mesh", AddLevelQuad(&gltf, -0.5f)}});
  gltf.AddNode({{"mesh", AddCube(&gltf, 0.0f)}});  // standing on the floor
  const Scene scene = LoadGltfScene(gltf.WriteGltf(dir_, "geometric"));
  ASSERT_EQ(scene.meshes.size(), 4u);
  EXPECT_EQ(scene.meshes[2].name, "node2");
  EXPECT_EQ(Labels(scene, 0), std::vector<Label>(2, Label::kGround));
  EXPECT_EQ(Labels(scene, 1), std::vector<Label>(12, Label::kObstacle));
  EXPECT_EQ(Labels(scene, 2), std::vector<Label>(2, Label::kDropOff));
  // Its bottom lies on the floor but faces down.
  EXPECT_EQ(Labels(scene, 3), std::vector<Label>(12, Label::kObstacle));
}

TEST_F(GltfSceneTest, FloorHeightFromSceneExtras) {
  Gltf gltf;
  gltf.AddNode({{"mesh", AddLevelQuad(&gltf, 0.5f)}});
  gltf.AddNode({{"mesh", AddLevelQuad(&gltf, 0.0f)}});
  gltf.doc()["scenes"][0]["extras"] = {{"floor_y", 0.5}};
  const Scene scene = LoadGltfScene(gltf.WriteGltf(dir_, "floor_y"));
  EXPECT_DOUBLE_EQ(scene.floor_y, 0.5);
  EXPECT_EQ(Labels(scene, 0), std::vector<Label>(2, Label::kGround));
  EXPECT_EQ(Labels(scene, 1), std::vector<Label>(2, Label::kDropOff));
}

TEST_F(GltfSceneTest, DropOffLabelAndItsLegacyName) {
  for (const std::string name : {"drop_off", "drop"}) {
    Gltf gltf;
    gltf.AddNode({{"mesh", AddLevelQuad(&gltf, 0.0f)}, {"extras", {{"label", name}}}});
    const Scene scene = LoadGltfScene(gltf.WriteGltf(dir_, "label_" + name));
    EXPECT_EQ(Labels(scene, 0), std::vector<Label>(2, Label::kDropOff)) << name;
  }
}

TEST_F(GltfSceneTest, ExtrasLabelsApplyToSubtrees) {
  Gltf gltf;
  const int quad = AddLevelQuad(&gltf, 0.0f);
  const int labelled_child = gltf.AddNode({{"mesh", quad}, {"name", "child"}}, false);
  gltf.AddNode({{"children", {labelled_child}}, {"extras", {{"label", "obstacle"}}}});
  const int kept =
      gltf.AddNode({{"mesh", quad}, {"name", "kept"}, {"extras", {{"label", "drop"}}}}, false);
  const int dropped = gltf.AddNode({{"mesh", quad}, {"name", "dropped"}}, false);
  gltf.AddNode({{"children", {kept, dropped}}, {"extras", {{"label", "ignore"}}}});
  const Scene scene = LoadGltfScene(gltf.WriteGltf(dir_, "labels"));
  EXPECT_TRUE(scene.labelled);
  ASSERT_EQ(scene.meshes.size(), 2u);
  EXPECT_EQ(scene.meshes[0].name, "child");
  EXPECT_EQ(Labels(scene, 0), std::vector<Label>(2, Label::kObstacle));
  EXPECT_EQ(scene.meshes[1].name, "kept");
  EXPECT_EQ(Labels(scene, 1), std::vector<Label>(2, Label::kDropOff));
}

TEST_F(GltfSceneTest, MatrixTransformAndMirroring) {
  Gltf gltf;
  const int quad = AddLevelQuad(&gltf, 0.0f);
  // Column-major: translation in elements 12..14.
  gltf.AddNode({{"mesh", quad}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 2, 0.25, 3, 1}}});
  // Mirrored in x: the winding reverses, so the quad still faces up.
  gltf.AddNode({{"mesh", quad}, {"matrix", {-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}}});
  const Scene scene = LoadGltfScene(gltf.WriteGltf(dir_, "matrix"));
  ASSERT_EQ(scene.meshes.size(), 2u);
  EXPECT_TRUE(scene.meshes[0].vertices[2].isApprox(Eigen::Vector3f(3, 0.25f, 4)));
  EXPECT_EQ(Labels(scene, 0), std::vector<Label>(2, Label::kObstacle));
  EXPECT_TRUE(scene.meshes[1].vertices[2].isApprox(Eigen::Vector3f(-1, 0, 1)));
  EXPECT_EQ(Labels(scene, 1), std::vector<Label>(2, Label::kGround));
}

TEST_F(GltfSceneTest, ChildTransformsCompose) {
  Gltf gltf;
  const int child =
      gltf.AddNode({{"mesh", AddLevelQuad(&gltf, 0.0f)}, {"translation", {1, 0, 0}}}, false);
  gltf.AddNode({{"children", {child}}, {"translation", {0, 2, 0}}, {"scale", {2, 1, 1}}});
  const Scene scene = LoadGltfScene(gltf.WriteGltf(dir_, "compose"));
  ASSERT_EQ(scene.meshes.size(), 1u);
  EXPECT_TRUE(scene.meshes[0].vertices[2].isApprox(Eigen::Vector3f(4, 2, 1)));
}

TEST_F(GltfSceneTest, GlbAndGltfLoadTheSame) {
  Gltf gltf;
  gltf.AddNode({{"mesh", AddCube(&gltf, 0.5f)}});
  const Scene text = LoadGltfScene(gltf.WriteGltf(dir_, "cube"));
  const Scene binary = LoadGltfScene(gltf.WriteGlb(dir_, "cube"));
  ASSERT_EQ(binary.meshes.size(), 1u);
  EXPECT_EQ(binary.meshes[0].vertices, text.meshes[0].vertices);
  EXPECT_EQ(binary.meshes[0].triangles, text.meshes[0].triangles);
  EXPECT_EQ(binary.TriangleCount(), 12u);
  std::filesystem::copy_file(dir_ / "cube.glb", dir_ / "CUBE.GLB");
  EXPECT_EQ(LoadGltfScene(Path("CUBE.GLB")).TriangleCount(), 12u);
}

TEST_F(GltfSceneTest, IndexTypesAndNonIndexed) {
  Gltf gltf;
  const int positions = gltf.AddPositions({0, 0, 0, 0, 0, 1, 1, 0, 1, 1, 0, 0});
  gltf.AddNode({{"mesh", gltf.AddMesh(positions,
                                      gltf.AddIndices<std::uint8_t>({0, 1, 2, 0, 2, 3}, kUByte))}});
  gltf.AddNode(
      {{"mesh", gltf.AddMesh(positions, gltf.AddIndices<std::uint32_t>({0, 1, 2}, kUInt))}});
  gltf.AddNode({{"mesh", gltf.AddMesh(gltf.AddPositions({0, 0, 0, 0, 0, 1, 1, 0, 1}))}});
  // Strip and fan over the square: two triangles each, both facing up.
  gltf.AddNode({{"mesh", gltf.AddMesh(positions,
                                      gltf.AddIndices<std::uint16_t>({1, 2, 0, 3}, kUShort), 5)}});
  gltf.AddNode({{"mesh", gltf.AddMesh(positions, -1, 6)}});
  gltf.AddNode({{"mesh", gltf.AddMesh(positions, -1, 0)}});  // points: skipped
  const Scene scene = LoadGltfScene(gltf.WriteGlb(dir_, "indices"));
  ASSERT_EQ(scene.meshes.size(), 5u);
  EXPECT_EQ(scene.meshes[0].triangles[1], Eigen::Vector3i(0, 2, 3));
  EXPECT_EQ(scene.meshes[1].triangles.size(), 1u);
  EXPECT_EQ(scene.meshes[2].triangles[0], Eigen::Vector3i(0, 1, 2));
  EXPECT_EQ(scene.meshes[3].triangles[1], Eigen::Vector3i(0, 2, 3));
  EXPECT_EQ(scene.meshes[4].triangles[1], Eigen::Vector3i(2, 3, 0));
  for (const Mesh& mesh : scene.meshes) {
    EXPECT_EQ(mesh.labels, std::vector<Label>(mesh.triangles.size(), Label::kGround));
  }
}

TEST_F(GltfSceneTest, InterleavedPositionsAndUvs) {
  Gltf gltf;
  // Per vertex: x y z u v as floats, 20 bytes apart.
  const std::vector<float> data = {0, 0, 0, 0, 0, 0, 0, 1, 0, 1, 1, 0, 1, 1, 1};
  const int view = gltf.AddView(Bytes(data), 20);
  const int positions = gltf.AddAccessor(view, kFloat, "VEC3", 3);
  const int uvs = gltf.AddAccessor(view, kFloat, "VEC2", 3, 12);
  const int mesh = gltf.AddMesh(positions);
  gltf.doc()["meshes"][mesh]["primitives"][0]["attributes"]["TEXCOORD_0"] = uvs;
  gltf.AddNode({{"mesh", mesh}});
  const Scene scene = LoadGltfScene(gltf.WriteGltf(dir_, "interleaved"));
  ASSERT_EQ(scene.meshes.size(), 1u);
  EXPECT_EQ(scene.meshes[0].vertices[2], Eigen::Vector3f(1, 0, 1));
  ASSERT_EQ(scene.meshes[0].uvs.size(), 3u);
  EXPECT_EQ(scene.meshes[0].uvs[2], Eigen::Vector2f(1, 1));
}

TEST_F(GltfSceneTest, NormalizedUnsignedShortUvs) {
  Gltf gltf;
  const int positions = gltf.AddPositions({0, 0, 0, 0, 0, 1, 1, 0, 1});
  const int uvs = gltf.AddAccessor(gltf.AddView(Bytes<std::uint16_t>({0, 0, 65535, 0, 0, 65535})),
                                   kUShort, "VEC2", 3);
  gltf.doc()["accessors"][uvs]["normalized"] = true;
  const int mesh = gltf.AddMesh(positions);
  gltf.doc()["meshes"][mesh]["primitives"][0]["attributes"]["TEXCOORD_0"] = uvs;
  gltf.AddNode({{"mesh", mesh}});
  const Scene scene = LoadGltfScene(gltf.WriteGltf(dir_, "uv16"));
  EXPECT_EQ(scene.meshes[0].uvs[1], Eigen::Vector2f(1, 0));
}

TEST_F(GltfSceneTest, DegenerateTrianglesAreDropped) {
  Gltf gltf;
  const int positions = gltf.AddPositions({0, 0, 0, 0, 0, 1, 1, 0, 1, 2, 0, 2});
  gltf.AddNode({{"mesh", gltf.AddMesh(positions, gltf.AddIndices<std::uint16_t>(
                                                     {0, 1, 2, 0, 0, 1, 0, 2, 3}, kUShort))}});
  const Scene scene = LoadGltfScene(gltf.WriteGltf(dir_, "degenerate"));
  EXPECT_EQ(scene.TriangleCount(), 1u);
  EXPECT_EQ(scene.meshes[0].labels.size(), 1u);
}

TEST_F(GltfSceneTest, MaterialsAndTextures) {
  cv::Mat3b pixels(1, 2);
  pixels(0, 0) = cv::Vec3b(255, 0, 0);  // blue, as BGR
  pixels(0, 1) = cv::Vec3b(0, 0, 255);  // red
  ASSERT_TRUE(cv::imwrite(Path("texture.png"), pixels));
  WriteText("broken.png", "not a png");
  // A PNG whose IDAT claims 2 GB (stb_image would reserve it), and a BMP (no glTF format).
  std::string claims = test::Slurp(Path("texture.png"));
  const std::size_t idat = claims.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  claims.replace(idat - 4, 4, std::string("\x7f\xff\xff\xf0", 4));
  WriteText("claims.png", claims);
  WriteText("bitmap.bmp", std::string("BM") + std::string(60, '\0'));
  Gltf gltf;
  gltf.doc()["images"] = json::array({{{"uri", "texture.png"}},
                                      {{"uri", "broken.png"}},
                                      {{"uri", "claims.png"}},
                                      {{"uri", "bitmap.bmp"}}});
  gltf.doc()["textures"] = json::array({{{"source", 0}}, {{"source", 1}}});
  gltf.doc()["materials"] = json::array(
      {{{"name", "painted"},
        {"pbrMetallicRoughness",
         {{"baseColorFactor", {0.5, 0.25, 1, 1}}, {"baseColorTexture", {{"index", 0}}}}}},
       {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 1}}}}},
        {"extras", {{"no_return", true}}}},
       {{"extras", {{"sensor", "specular"}}}}});
  const int positions = gltf.AddPositions({0, 0, 0, 0, 0, 1, 1, 0, 1});
  gltf.AddNode({{"mesh", gltf.AddMesh(positions, -1, -1, 2)}});
  const Scene scene = LoadGltfScene(gltf.WriteGltf(dir_, "materials"));
  ASSERT_EQ(scene.materials.size(), 3u);
  EXPECT_EQ(scene.materials[0].name, "painted");
  EXPECT_TRUE(scene.materials[0].base_color.isApprox(Eigen::Vector4f(0.5f, 0.25f, 1, 1)));
  EXPECT_FALSE(scene.materials[0].no_return);
  ASSERT_EQ(scene.materials[0].texture, 0);
  ASSERT_EQ(scene.textures.size(), 1u);
  EXPECT_EQ(scene.textures[0](0, 0), cv::Vec3b(255, 0, 0));
  EXPECT_EQ(scene.textures[0](0, 1), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(scene.materials[1].texture, -1);  // did not decode: not fatal
  EXPECT_TRUE(scene.materials[1].no_return);
  EXPECT_TRUE(scene.materials[2].no_return);
  EXPECT_EQ(scene.meshes[0].material, 2);
  const std::string warnings = ::testing::PrintToString(scene.warnings);
  EXPECT_NE(warnings.find("image 2: corrupt PNG (chunk 'IDAT' claims 2147483632 bytes"),
            std::string::npos)
      << warnings;
  EXPECT_NE(warnings.find("image 3: not a PNG or JPEG"), std::string::npos) << warnings;
}

TEST_F(GltfSceneTest, NoScenesUsesRootNodes) {
  Gltf gltf;
  const int quad = AddLevelQuad(&gltf, 0.0f);
  const int child = gltf.AddNode({{"mesh", quad}}, false);
  gltf.AddNode({{"children", {child}}}, false);
  gltf.doc().erase("scenes");
  gltf.doc().erase("scene");
  EXPECT_EQ(LoadGltfScene(gltf.WriteGltf(dir_, "no_scenes")).TriangleCount(), 2u);
}

TEST_F(GltfSceneTest, OptionsAreChecked) {
  SceneLoadOptions options;
  EXPECT_NO_THROW(options.Check());
  options.max_triangles = 0;
  EXPECT_THROW(options.Check(), std::invalid_argument);
  options = {};
  options.floor_tolerance_m = -1;
  EXPECT_THROW(LoadGltfScene(Path("x.gltf"), options), std::invalid_argument);
}

TEST_F(GltfSceneTest, TriangleLimit) {
  Gltf gltf = Floor();
  SceneLoadOptions options;
  options.max_triangles = 1;
  try {
    LoadGltfScene(gltf.WriteGltf(dir_, "limit"), options);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("triangles"), std::string::npos) << e.what();
  }
}

TEST_F(GltfSceneTest, FileErrors) {
  ExpectInputError(Path("missing.gltf"), "no such file");
  ExpectInputError(WriteText("scene.obj", "v 0 0 0"), ".gltf or .glb");
  ExpectInputError(WriteText("garbage.gltf", "{ not json ]"));
  ExpectInputError(WriteText("garbage.glb", "glTF but not really"));
  ExpectInputError(WriteText("empty.gltf", ""));
  ExpectInputError(WriteText("deep.gltf", std::string(100000, '[')), "nested");
  SceneLoadOptions small;
  small.max_file_bytes = 16;
  const std::string big = Floor().WriteGltf(dir_, "big");
  EXPECT_THROW(LoadGltfScene(big, small), InputError);
}

TEST_F(GltfSceneTest, TruncatedBuffers) {
  Gltf gltf = Floor();
  const std::string path = gltf.WriteGltf(dir_, "truncated");
  std::filesystem::resize_file(dir_ / "truncated.bin", 20);
  ExpectInputError(path);
  // The buffer is whole but a view claims more than it holds.
  Gltf view = Floor();
  view.doc()["bufferViews"][0]["byteLength"] = 4096;
  ExpectInputError(view.WriteGltf(dir_, "long_view"), "bufferView 0");
  ExpectInputError(view.WriteGlb(dir_, "long_view"), "bufferView 0");
}

TEST_F(GltfSceneTest, AccessorErrors) {
  Gltf count = Floor();
  count.doc()["accessors"][0]["count"] = 1000000000;
  ExpectInputError(count.WriteGltf(dir_, "count"), "accessor 0");
  Gltf offset = Floor();
  offset.doc()["accessors"][1]["byteOffset"] = 4;
  ExpectInputError(offset.WriteGlb(dir_, "offset"), "accessor 1");
  Gltf vec2 = Floor();
  vec2.doc()["accessors"][0]["type"] = "VEC2";
  ExpectInputError(vec2.WriteGltf(dir_, "vec2"), "accessor 0");
  Gltf dbl = Floor();
  dbl.doc()["accessors"][0]["componentType"] = 5130;
  ExpectInputError(dbl.WriteGltf(dir_, "double"));
  Gltf float_indices = Floor();
  float_indices.doc()["accessors"][1]["componentType"] = kFloat;
  ExpectInputError(float_indices.WriteGltf(dir_, "float_indices"), "accessor 1");
  Gltf sparse = Floor();
  sparse.doc()["accessors"][0]["sparse"] = {
      {"count", 1},
      {"indices", {{"bufferView", 1}, {"componentType", kUShort}}},
      {"values", {{"bufferView", 0}}}};
  ExpectInputError(sparse.WriteGltf(dir_, "sparse"), "sparse");
  Gltf stride = Floor();
  stride.doc()["bufferViews"][0]["byteStride"] = 4;
  ExpectInputError(stride.WriteGltf(dir_, "stride"), "byteStride");
}

TEST_F(GltfSceneTest, IndexErrors) {
  Gltf vertex = Floor();
  vertex.bin()[12 * 4] = 7;  // first index of the quad
  ExpectInputError(vertex.WriteGlb(dir_, "vertex"), "index 7");
  const std::vector<std::pair<std::string, json::json_pointer>> bad = {
      {"node", json::json_pointer("/scenes/0/nodes/0")},
      {"mesh", json::json_pointer("/nodes/0/mesh")},
      {"accessor", json::json_pointer("/meshes/0/primitives/0/indices")},
      {"bufferView", json::json_pointer("/accessors/0/bufferView")},
      {"buffer", json::json_pointer("/bufferViews/0/buffer")},
      {"material", json::json_pointer("/meshes/0/primitives/0/material")},
      {"scene", json::json_pointer("/scene")}};
  for (const auto& [what, pointer] : bad) {
    Gltf gltf = Floor();
    gltf.doc()[pointer] = 9;
    ExpectInputError(gltf.WriteGltf(dir_, "bad_" + what));
  }
  Gltf texture = Floor();
  texture.doc()["materials"] =
      json::array({{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 3}}}}}}});
  ExpectInputError(texture.WriteGltf(dir_, "bad_texture"), "texture");
}

TEST_F(GltfSceneTest, UrisMustStayInTheSceneFolder) {
  std::filesystem::create_directories(dir_ / "scene");
  Gltf source = Floor();
  source.WriteGltf(dir_, "secret");  // dir_/secret.bin is outside dir_/scene
  for (const std::string& uri : {std::string("../secret.bin"), (dir_ / "secret.bin").string(),
                                 std::string("%2e%2e/secret.bin")}) {
    Gltf gltf = Floor();
    const std::string path = gltf.WriteGltf(dir_ / "scene", "escape");
    json doc = json::parse(std::ifstream(path));
    doc["buffers"][0]["uri"] = uri;
    WriteText("scene/escape.gltf", doc.dump());
    ExpectInputError(path);
  }
}

TEST_F(GltfSceneTest, LabelAndHierarchyErrors) {
  Gltf label = Floor();
  label.doc()["nodes"][0]["extras"] = {{"label", "lava"}};
  ExpectInputError(label.WriteGltf(dir_, "label"), "lava");
  Gltf cycle = Floor();
  cycle.AddNode({{"children", {0}}}, false);
  cycle.doc()["nodes"][0]["children"] = {1};
  ExpectInputError(cycle.WriteGltf(dir_, "cycle"), "cycle");
  Gltf deep = Floor();
  for (int i = 0; i < 80; ++i) deep.AddNode({{"children", {i}}}, false);
  deep.doc()["scenes"][0]["nodes"] = {80};
  ExpectInputError(deep.WriteGltf(dir_, "deep"), "deeper");
  Gltf shared = Floor();
  shared.doc()["scenes"][0]["nodes"] = {0, 0};
  ExpectInputError(shared.WriteGltf(dir_, "shared"));
  Gltf quaternion = Floor();
  quaternion.doc()["nodes"][0]["rotation"] = {0, 0, 0};
  ExpectInputError(quaternion.WriteGltf(dir_, "quaternion"));
}

TEST_F(GltfSceneTest, PunctualLightsArePlacedByTheirNodes) {
  Gltf gltf = Floor();
  gltf.doc()["extensionsUsed"] = {"KHR_lights_punctual"};
  gltf.doc()["extensions"]["KHR_lights_punctual"]["lights"] = {
      {{"type", "point"}, {"intensity", 40}, {"color", {1, 0.5, 0.25}}, {"range", 8}},
      {{"type", "spot"},
       {"intensity", 200},
       {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.5}}}},
      {{"type", "directional"}, {"intensity", 3}}};
  const auto uses = [](int light) { return json{{"KHR_lights_punctual", {{"light", light}}}}; };
  gltf.AddNode({{"translation", {1, 2.5, 3}}, {"extensions", uses(0)}});
  // Rotated -90 degrees about x, its -z (the way a light shines) points down.
  gltf.AddNode({{"translation", {0, 3, 1}},
                {"rotation", {-std::sqrt(0.5), 0, 0, std::sqrt(0.5)}},
                {"extensions", uses(1)}});
  gltf.AddNode({{"extensions", uses(2)}});
  const Scene scene = LoadGltfScene(gltf.WriteGltf(dir_, "lights"));
  ASSERT_EQ(scene.lights.size(), 3u);
  const Light& point = scene.lights[0];
  EXPECT_EQ(point.type, Light::Type::kPoint);
  EXPECT_TRUE(point.position_in_world.isApprox(Eigen::Vector3d(1, 2.5, 3)));
  EXPECT_TRUE(point.color.isApprox(Eigen::Vector3d(1, 0.5, 0.25)));
  EXPECT_EQ(point.intensity, 40);
  EXPECT_EQ(point.range_m, 8);
  const Light& spot = scene.lights[1];
  EXPECT_EQ(spot.type, Light::Type::kSpot);
  EXPECT_TRUE(spot.direction_in_world.isApprox(Eigen::Vector3d(0, -1, 0), 1e-9));
  EXPECT_EQ(spot.inner_cone_rad, 0.2);
  EXPECT_EQ(spot.outer_cone_rad, 0.5);
  const Light& sun = scene.lights[2];
  EXPECT_EQ(sun.type, Light::Type::kDirectional);
  EXPECT_TRUE(sun.direction_in_world.isApprox(Eigen::Vector3d(0, 0, -1)));  // glTF's default
}

TEST_F(GltfSceneTest, LightErrors) {
  auto with_light = [&](const json& light, const json& reference) {
    Gltf gltf = Floor();
    gltf.doc()["extensionsUsed"] = {"KHR_lights_punctual"};
    gltf.doc()["extensions"]["KHR_lights_punctual"]["lights"] =
        json::array({light});  // clang reads a bare {light} as light itself
    gltf.AddNode({{"extensions", {{"KHR_lights_punctual", reference}}}});
    return gltf;
  };
  const json point = {{"type", "point"}, {"intensity", 1}};
  ExpectInputError(with_light(point, {{"light", 3}}).WriteGltf(dir_, "index"), "light index 3");
  ExpectInputError(with_light(point, {{"light", "zero"}}).WriteGltf(dir_, "ref"), "light");
  ExpectInputError(with_light({{"type", "area"}}, {{"light", 0}}).WriteGltf(dir_, "type"), "area");
  ExpectInputError(with_light({{"type", "point"}, {"intensity", -1}}, {{"light", 0}})
                       .WriteGltf(dir_, "negative"),
                   "intensity");
  ExpectInputError(
      with_light({{"type", "point"}, {"color", {1, 1}}}, {{"light", 0}}).WriteGltf(dir_, "color"),
      "color");
  ExpectInputError(with_light({{"type", "directional"}, {"intensity", 1e39}}, {{"light", 0}})
                       .WriteGltf(dir_, "blinding"),
                   "intensity");
  Gltf hard =
      with_light({{"type", "spot"}, {"spot", {{"innerConeAngle", 0.5}, {"outerConeAngle", 0.5}}}},
                 {{"light", 0}});
  EXPECT_EQ(LoadGltfScene(hard.WriteGltf(dir_, "hard")).lights.size(), 1u);  // a hard-edged spot
  ExpectInputError(
      with_light({{"type", "spot"}, {"spot", {{"innerConeAngle", 0.6}, {"outerConeAngle", 0.5}}}},
                 {{"light", 0}})
          .WriteGltf(dir_, "cone"),
      "ConeAngle");
}

}  // namespace
}  // namespace floorbench::sim
