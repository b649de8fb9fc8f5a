// Generated parts to a .glb with tinygltf's writer: one buffer (meshes and PNG images), one
// labelled node per part, materials shared by look, KHR_lights_punctual lights.
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>

#include "core/depth_io.h"
#include "core/image_io.h"
#include "sim/scenegen/internal.h"

namespace floorbench::sim {
namespace {

using scenegen::Part;

constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;

double SrgbToLinear(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

class GltfWriter {
 public:
  GltfWriter(std::uint64_t seed, const ScenegenOptions& options) : seed_(seed), options_(options) {
    model_.asset.version = "2.0";
    model_.asset.generator = "floorbench scenegen";
    model_.buffers.emplace_back();
    // 0: tiling textures; 1: the calibration board, sampled without blurring its corners.
    for (const int filter : {TINYGLTF_TEXTURE_FILTER_LINEAR, TINYGLTF_TEXTURE_FILTER_NEAREST}) {
      tinygltf::Sampler sampler;
      sampler.magFilter = filter;
      sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
      sampler.wrapS = sampler.wrapT = TINYGLTF_TEXTURE_WRAP_REPEAT;
      model_.samplers.push_back(sampler);
    }
    model_.scenes.emplace_back();
    model_.defaultScene = 0;
  }

  void AddPart(const Part& part) {
    tinygltf::Primitive primitive;
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    primitive.material = MaterialFor(part.look);
    const scenegen::MeshData& m = part.mesh;
    primitive.attributes["POSITION"] = Attribute(m.positions, TINYGLTF_TYPE_VEC3, true);
    primitive.attributes["NORMAL"] = Attribute(m.normals, TINYGLTF_TYPE_VEC3, false);
    primitive.attributes["TEXCOORD_0"] = Attribute(m.uvs, TINYGLTF_TYPE_VEC2, false);
    primitive.indices = Indices(m.indices, m.positions.size());
    tinygltf::Mesh mesh;
    mesh.name = part.name;
    mesh.primitives.push_back(std::move(primitive));
    model_.meshes.push_back(std::move(mesh));

    tinygltf::Node node;
    node.name = part.name;
    node.mesh = static_cast<int>(model_.meshes.size() - 1);
    tinygltf::Value::Object extras;
    extras["label"] = tinygltf::Value(std::string(LabelName(part.label)));
    extras["object"] = tinygltf::Value(part.object);
    extras["block"] = tinygltf::Value(part.type);
    node.extras = tinygltf::Value(std::move(extras));
    AddRootNode(std::move(node));
  }

  // A light shines along its node's -z: rotate -z onto the light's direction.
  void AddLight(const LightSpec& spec) {
    tinygltf::Light light;
    light.name = spec.name;
    light.type = spec.type;
    light.color = {spec.color.x(), spec.color.y(), spec.color.z()};
    light.intensity = spec.intensity;
    light.range = spec.range_m;
    if (spec.type == "spot") {
      light.spot.innerConeAngle = spec.inner_cone_deg * kRadPerDeg;
      light.spot.outerConeAngle = spec.outer_cone_deg * kRadPerDeg;
    }
    model_.lights.push_back(std::move(light));
    tinygltf::Node node;
    node.name = spec.name;
    if (spec.type != "directional") {
      node.translation = {spec.position.x(), spec.position.y(), spec.position.z()};
    }
    if (spec.type != "point") {
      const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d(0, 0, -1),
                                                                      spec.direction.normalized());
      node.rotation = {q.x(), q.y(), q.z(), q.w()};
    }
    tinygltf::Value::Object ref;
    ref["light"] = tinygltf::Value(static_cast<int>(model_.lights.size() - 1));
    node.extensions["KHR_lights_punctual"] = tinygltf::Value(std::move(ref));
    AddRootNode(std::move(node));
  }

  void SetSceneExtras(const SceneSpec& spec, std::uint32_t seed) {
    tinygltf::Value::Object extras;
    if (spec.floor_y != 0.0) extras["floor_y"] = tinygltf::Value(spec.floor_y);
    extras["spec"] = tinygltf::Value(spec.name);
    extras["seed"] = tinygltf::Value(static_cast<double>(seed));
    model_.scenes[0].name = spec.name;
    model_.scenes[0].extras = tinygltf::Value(std::move(extras));
  }

  std::string Glb() {
    model_.buffers[0].data = std::move(bin_);
    tinygltf::TinyGLTF gltf;
    std::ostringstream out;
    if (!gltf.WriteGltfSceneToStream(&model_, out, false, true)) {
      throw std::runtime_error("scenegen: tinygltf could not write the scene");
    }
    return out.str();
  }

  int Images() const { return static_cast<int>(model_.images.size()); }

 private:
  void AddRootNode(tinygltf::Node node) {
    model_.nodes.push_back(std::move(node));
    model_.scenes[0].nodes.push_back(static_cast<int>(model_.nodes.size() - 1));
  }

  int AddView(const void* data, std::size_t bytes, int target) {
    while (bin_.size() % 4 != 0) bin_.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = bin_.size();
    view.byteLength = bytes;
    view.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    bin_.insert(bin_.end(), p, p + bytes);
    model_.bufferViews.push_back(view);
    return static_cast<int>(model_.bufferViews.size() - 1);
  }

  template <typename Vec>
  int Attribute(const std::vector<Vec>& values, int type, bool bounds) {
    tinygltf::Accessor a;
    a.bufferView = AddView(values.data(), values.size() * sizeof(Vec), kArrayBuffer);
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.type = type;
    a.count = values.size();
    if (bounds && !values.empty()) {  // POSITION needs min and max (glTF 2.0 spec)
      Vec lo = values[0], hi = values[0];
      for (const Vec& v : values) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
      for (int i = 0; i < lo.size(); ++i) {
        a.minValues.push_back(lo[i]);
        a.maxValues.push_back(hi[i]);
      }
    }
    model_.accessors.push_back(a);
    return static_cast<int>(model_.accessors.size() - 1);
  }

  int Indices(const std::vector<std::uint32_t>& indices, std::size_t vertices) {
    tinygltf::Accessor a;
    if (vertices <= 65535) {
      const std::vector<std::uint16_t> small(indices.begin(), indices.end());
      a.bufferView = AddView(small.data(), small.size() * 2, kElementArrayBuffer);
      a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
    } else {
      a.bufferView = AddView(indices.data(), indices.size() * 4, kElementArrayBuffer);
      a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    }
    a.type = TINYGLTF_TYPE_SCALAR;
    a.count = indices.size();
    model_.accessors.push_back(a);
    return static_cast<int>(model_.accessors.size() - 1);
  }

  // The texture of a request, generated and encoded once per scene.
  int TextureFor(const scenegen::TextureRequest& request) {
    const std::string key = request.Key();
    const auto it = textures_.find(key);
    if (it != textures_.end()) return it->second;
    const cv::Mat3b pixels = scenegen::MakeTexture(request, seed_, options_);
    const std::vector<std::uint8_t> png = EncodePng(pixels, options_.png_compression);
    tinygltf::Image image;
    image.name = key;
    image.mimeType = "image/png";
    image.bufferView = AddView(png.data(), png.size(), 0);
    image.width = pixels.cols;
    image.height = pixels.rows;
    model_.images.push_back(std::move(image));
    tinygltf::Texture texture;
    texture.source = static_cast<int>(model_.images.size() - 1);
    texture.sampler = request.kind == "board" ? 1 : 0;
    model_.textures.push_back(texture);
    return textures_[key] = static_cast<int>(model_.textures.size() - 1);
  }

  int MaterialFor(const scenegen::PartLook& look) {
    const bool textured = !look.texture.kind.empty();
    const int texture = textured ? TextureFor(look.texture) : -1;
    std::ostringstream key;
    key << texture << ' ' << look.sensor;
    if (!textured) key << ' ' << look.color.transpose();
    const auto it = materials_.find(key.str());
    if (it != materials_.end()) return it->second;
    tinygltf::Material m;
    m.name =
        (textured ? look.texture.Key() : "plain") + (look.sensor.empty() ? "" : " " + look.sensor);
    auto& pbr = m.pbrMetallicRoughness;
    pbr.baseColorFactor = {1.0, 1.0, 1.0, 1.0};
    if (!textured) {
      for (int i = 0; i < 3; ++i) pbr.baseColorFactor[i] = SrgbToLinear(look.color[i]);
    }
    pbr.baseColorTexture.index = texture;
    const bool specular = look.sensor == "specular";
    pbr.metallicFactor = specular ? 1.0 : 0.0;
    pbr.roughnessFactor = specular ? 0.05 : 0.8;
    if (!look.sensor.empty()) {
      tinygltf::Value::Object extras;
      extras["sensor"] = tinygltf::Value(look.sensor);
      m.extras = tinygltf::Value(std::move(extras));
    }
    model_.materials.push_back(std::move(m));
    return materials_[key.str()] = static_cast<int>(model_.materials.size() - 1);
  }

  std::uint64_t seed_;
  const ScenegenOptions& options_;
  tinygltf::Model model_;
  std::vector<unsigned char> bin_;
  std::map<std::string, int> textures_, materials_;
};

}  // namespace

void ScenegenOptions::Check() const {
  if (texture_px < 16 || texture_px > 512 || texture_px % 16 != 0) {
    throw OptionError("texture_px", "must be a multiple of 16 in [16, 512]");
  }
  if (png_compression < 0 || png_compression > 9) {
    throw OptionError("png_compression", "must be in [0, 9]");
  }
  if (max_triangles == 0) throw OptionError("max_triangles", "must be positive");
}

GeneratedScene GenerateScene(const SceneSpec& spec, std::uint32_t seed,
                             const ScenegenOptions& options) {
  options.Check();
  // A spec built in code gets the checks and defaults (names, texture sizes) of a parsed one.
  const SceneSpec checked = ParseSceneSpec(SpecToJson(spec), "spec '" + spec.name + "'");
  GeneratedScene out;
  const std::vector<Part> parts = scenegen::BuildParts(checked, seed, &out.scattered);
  for (const Part& part : parts) out.triangles += part.mesh.Triangles();
  if (out.triangles > options.max_triangles) {
    throw InputError("spec '" + spec.name + "': " + std::to_string(out.triangles) +
                     " triangles exceed the limit of " + std::to_string(options.max_triangles));
  }
  GltfWriter writer(seed, options);
  for (const Part& part : parts) {
    if (part.mesh.Triangles() == 0) continue;
    writer.AddPart(part);
    ++out.nodes;
  }
  for (const LightSpec& light : checked.lights) writer.AddLight(light);
  writer.SetSceneExtras(checked, seed);
  out.textures = writer.Images();
  out.glb = writer.Glb();
  return out;
}

std::string GenerateGlb(const SceneSpec& spec, std::uint32_t seed) {
  return GenerateScene(spec, seed).glb;
}

}  // namespace floorbench::sim
