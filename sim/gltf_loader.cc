#include "sim/gltf_loader.h"

#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "core/image_io.h"

namespace floorbench::sim {
namespace {

namespace fs = std::filesystem;

// tinygltf converts JSON to tinygltf::Value recursively: bound nesting so input cannot blow the
// stack.
constexpr int kMaxJsonNesting = 256;

// What the file-system and image callbacks need; tinygltf passes it back as user_data.
struct LoadContext {
  fs::path folder;  // canonical scene folder
  std::size_t max_file_bytes = 0;
  const tinygltf::Model* model = nullptr;
  std::vector<std::string>* warnings = nullptr;
};

bool ReadBounded(const fs::path& file, std::size_t max_bytes, std::vector<unsigned char>* out,
                 std::string* err) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) {
    *err = "no such file";
    return false;
  }
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec) {
    *err = "cannot stat: " + ec.message();
    return false;
  }
  if (size > max_bytes) {
    *err = "file of " + std::to_string(size) + " bytes exceeds the limit of " +
           std::to_string(max_bytes);
    return false;
  }
  std::ifstream in(file, std::ios::binary);
  out->resize(static_cast<std::size_t>(size));
  if (!in || !in.read(reinterpret_cast<char*>(out->data()), static_cast<std::streamsize>(size))) {
    *err = "cannot read file";
    return false;
  }
  return true;
}

// tinygltf joins folder + "/" + uri; the part after the folder is the URI as written.
std::string ProblemWithExternalPath(const LoadContext& ctx, const std::string& path) {
  std::string prefix = ctx.folder.string();
  if (prefix.empty() || prefix.back() != '/') prefix += '/';
  if (path.compare(0, prefix.size(), prefix) != 0) return "outside the scene folder";
  const std::string uri = path.substr(prefix.size());
  if (uri.empty() || uri.front() == '/') return "absolute URIs are not allowed";
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(fs::path(path), ec);
  if (ec) return "cannot resolve path: " + ec.message();
  const fs::path relative = canonical.lexically_relative(ctx.folder);
  if (relative.empty() || *relative.begin() == ".." || relative == ".") {
    return "outside the scene folder";
  }
  return "";
}

bool FsFileExists(const std::string& path, void*) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

std::string FsExpandFilePath(const std::string& path, void*) { return path; }

bool FsReadWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                     void* user_data) {
  const auto& ctx = *static_cast<const LoadContext*>(user_data);
  std::string problem = ProblemWithExternalPath(ctx, path);
  if (problem.empty() && ReadBounded(path, ctx.max_file_bytes, out, &problem)) return true;
  if (err != nullptr) *err = problem;
  return false;
}

bool FsWriteWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&,
                      void*) {
  if (err != nullptr) *err = "writing is disabled";
  return false;
}

// tinygltf does not check an image's bufferView against its buffer before handing us a pointer.
bool ImageBytesInBounds(const LoadContext& ctx, const tinygltf::Image& image) {
  const auto& views = ctx.model->bufferViews;
  if (image.bufferView < 0 || static_cast<std::size_t>(image.bufferView) >= views.size()) {
    return false;
  }
  const tinygltf::BufferView& view = views[static_cast<std::size_t>(image.bufferView)];
  if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= ctx.model->buffers.size()) {
    return false;
  }
  const std::size_t size = ctx.model->buffers[static_cast<std::size_t>(view.buffer)].data.size();
  return view.byteLength <= size && view.byteOffset <= size - view.byteLength;
}

void Warn(const LoadContext& ctx, const std::string& text) {
  if (ctx.warnings != nullptr) ctx.warnings->push_back(text);
}

// A texture that does not decode is a warning, not a failed scene: leave image->image empty.
bool LoadImage(tinygltf::Image* image, const int index, std::string* err, std::string* warn,
               int req_width, int req_height, const unsigned char* bytes, int size,
               void* user_data) {
  const auto& ctx = *static_cast<const LoadContext*>(user_data);
  const std::string name = "image " + std::to_string(index);
  if (image->bufferView != -1 && !ImageBytesInBounds(ctx, *image)) {
    if (err != nullptr) *err += name + ": bufferView outside its buffer";
    return false;
  }
  // glTF's formats only, checked as files are before stb_image sees them: a PNG's chunk may ask
  // it for gigabytes, and its other decoders (TGA, PSD, ...) read no glTF file.
  if (bytes != nullptr && size > 0) {
    const auto bytes_size = static_cast<std::size_t>(size);
    const std::optional<ImageFormat> format = ImageFormatOfBytes(bytes, bytes_size);
    try {
      if (!format || *format == ImageFormat::kExr) throw InputError(name + ": not a PNG or JPEG");
      CheckImageBytes(bytes, bytes_size, *format, name);
    } catch (const InputError& e) {
      Warn(ctx, e.what());
      image->image.clear();
      return true;
    }
  }
  std::string decode_err;
  if (bytes == nullptr || size <= 0 ||
      !tinygltf::LoadImageData(image, index, &decode_err, warn, req_width, req_height, bytes, size,
                               nullptr)) {
    Warn(ctx, name + ": cannot decode " + decode_err);
    image->image.clear();
    return true;
  }
  if (image->width > kMaxImageSide || image->height > kMaxImageSide) {
    Warn(ctx, name + ": larger than " + std::to_string(kMaxImageSide) + " pixels a side");
    std::vector<unsigned char>().swap(image->image);
  }
  return true;
}

// Deepest [ / { nesting in JSON text, counted outside strings.
int JsonNesting(const unsigned char* text, std::size_t size) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (std::size_t i = 0; i < size; ++i) {
    const unsigned char c = text[i];
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') in_string = true;
    if (c == '[' || c == '{') deepest = std::max(deepest, ++depth);
    if (c == ']' || c == '}') --depth;
  }
  return deepest;
}

int GlbJsonNesting(const std::vector<unsigned char>& data) {
  if (data.size() < 20) return 0;  // tinygltf rejects the header
  std::uint32_t length = 0;
  std::memcpy(&length, data.data() + 12, 4);
  return JsonNesting(data.data() + 20, std::min<std::size_t>(length, data.size() - 20));
}

std::string Trimmed(std::string text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  return text;
}

// --- Accessors ------------------------------------------------------------------------------

int ComponentBytes(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

int ComponentsInType(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    default:
      return 0;
  }
}

// A validated accessor: element i starts at data + i * stride.
struct AccessorView {
  const unsigned char* data = nullptr;
  std::size_t count = 0;
  std::size_t stride = 0;
  int component_type = 0;
  int components = 0;
  bool normalized = false;
};

double ReadComponent(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float value;
      std::memcpy(&value, p, sizeof value);
      return value;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? *p / 255.0 : *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t value;
      std::memcpy(&value, p, sizeof value);
      return normalized ? value / 65535.0 : value;
    }
    default: {
      std::uint32_t value;
      std::memcpy(&value, p, sizeof value);
      return value;
    }
  }
}

// What an accessor may hold for a given use.
enum class AccessorUse { kPosition, kTexcoord, kIndices };

bool AllowedFor(AccessorUse use, const tinygltf::Accessor& a) {
  const int ct = a.componentType;
  switch (use) {
    case AccessorUse::kPosition:
      return a.type == TINYGLTF_TYPE_VEC3 && ct == TINYGLTF_COMPONENT_TYPE_FLOAT;
    case AccessorUse::kTexcoord:
      return a.type == TINYGLTF_TYPE_VEC2 &&
             (ct == TINYGLTF_COMPONENT_TYPE_FLOAT ||
              (a.normalized && (ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                                ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT)));
    case AccessorUse::kIndices:
      return a.type == TINYGLTF_TYPE_SCALAR && !a.normalized &&
             (ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
              ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
              ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
  }
  return false;
}

const char* UseName(AccessorUse use) {
  switch (use) {
    case AccessorUse::kPosition:
      return "POSITION (VEC3 float)";
    case AccessorUse::kTexcoord:
      return "TEXCOORD_0 (VEC2 float or normalized unsigned byte/short)";
    case AccessorUse::kIndices:
      return "indices (unsigned byte/short/int scalars)";
  }
  return "";
}

// True if `count` elements of `element` bytes, `stride` apart, fit in `available` bytes.
bool ElementsFit(std::size_t count, std::size_t stride, std::size_t element,
                 std::size_t available) {
  if (count == 0) return true;
  if (element > available) return false;
  return count - 1 <= (available - element) / stride;
}

Eigen::Matrix4d NodeMatrixFromTrs(const tinygltf::Node& node) {
  Eigen::Affine3d transform = Eigen::Affine3d::Identity();
  if (!node.translation.empty()) {
    transform.translate(
        Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]));
  }
  if (!node.rotation.empty()) {
    // glTF stores x, y, z, w; Eigen's constructor takes w first.
    transform.rotate(
        Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2])
            .normalized());
  }
  if (!node.scale.empty()) {
    transform.scale(Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]));
  }
  return transform.matrix();
}

bool AllFinite(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

// Where a node's subtree gets its labels from.
enum class Tag { kGeometric, kGround, kObstacle, kDropOff, kIgnore };

// --- The loader ---------------------------------------------------------------------------

class SceneBuilder {
 public:
  SceneBuilder(const std::string& path, const SceneLoadOptions& options,
               const tinygltf::Model& model)
      : path_(path), options_(options), model_(model) {}

  Scene Build() {
    scene_.floor_y = FloorY();
    BuildMaterials();
    visiting_.assign(model_.nodes.size(), false);
    visited_.assign(model_.nodes.size(), false);
    for (int root : RootNodes()) Visit(root, Eigen::Matrix4d::Identity(), Tag::kGeometric, 1);
    return std::move(scene_);
  }

 private:
  [[noreturn]] void Fail(const std::string& problem) const {
    throw InputError(path_ + ": " + problem);
  }

  template <typename T>
  const T& At(const std::vector<T>& items, int index, const char* what) const {
    if (index < 0 || static_cast<std::size_t>(index) >= items.size()) {
      Fail(std::string(what) + " index " + std::to_string(index) + " out of range (" +
           std::to_string(items.size()) + " present)");
    }
    return items[static_cast<std::size_t>(index)];
  }

  double FloorY() const {
    const tinygltf::Value* extras = &model_.extras;
    if (!model_.scenes.empty()) {
      const tinygltf::Value& scene_extras = At(model_.scenes, SceneIndex(), "scene").extras;
      if (scene_extras.Has("floor_y")) extras = &scene_extras;
    }
    if (!extras->Has("floor_y")) return 0.0;
    const tinygltf::Value& value = extras->Get("floor_y");
    if (!value.IsNumber() || !std::isfinite(value.GetNumberAsDouble())) {
      Fail("extras.floor_y must be a finite number");
    }
    return value.GetNumberAsDouble();
  }

  int SceneIndex() const { return model_.defaultScene < 0 ? 0 : model_.defaultScene; }

  std::vector<int> RootNodes() const {
    if (!model_.scenes.empty()) return At(model_.scenes, SceneIndex(), "scene").nodes;
    // No scenes: every node that is nobody's child.
    std::vector<bool> is_child(model_.nodes.size(), false);
    for (const tinygltf::Node& node : model_.nodes) {
      for (int child : node.children) {
        At(model_.nodes, child, "node");
        is_child[static_cast<std::size_t>(child)] = true;
      }
    }
    std::vector<int> roots;
    for (std::size_t i = 0; i < is_child.size(); ++i) {
      if (!is_child[i]) roots.push_back(static_cast<int>(i));
    }
    return roots;
  }

  // --- Materials and textures ---

  void BuildMaterials() {
    image_texture_.assign(model_.images.size(), kNotConverted);
    for (std::size_t i = 0; i < model_.materials.size(); ++i) {
      scene_.materials.push_back(ConvertMaterial(model_.materials[i], static_cast<int>(i)));
    }
  }

  Material ConvertMaterial(const tinygltf::Material& in, int index) {
    Material out;
    out.name = in.name;
    const std::vector<double>& color = in.pbrMetallicRoughness.baseColorFactor;
    if (color.size() != 4 || !AllFinite(color)) {
      Fail("material " + std::to_string(index) + ": baseColorFactor must be 4 finite numbers");
    }
    out.base_color = Eigen::Vector4d(color[0], color[1], color[2], color[3]).cast<float>();
    const int texture = in.pbrMetallicRoughness.baseColorTexture.index;
    if (texture != -1) {
      const int source = At(model_.textures, texture, "texture").source;
      if (source != -1) out.texture = TextureForImage(source);
    }
    out.no_return = NoReturn(in.extras);
    return out;
  }

  static bool NoReturn(const tinygltf::Value& extras) {
    if (extras.Has("no_return")) {
      const tinygltf::Value& flag = extras.Get("no_return");
      if (flag.IsBool() && flag.Get<bool>()) return true;
    }
    if (!extras.Has("sensor")) return false;
    const tinygltf::Value& sensor = extras.Get("sensor");
    return sensor.IsString() &&
           (sensor.Get<std::string>() == "absorbing" || sensor.Get<std::string>() == "specular");
  }

  // Converts each image once, the first time a material needs it; -1 if it did not decode.
  int TextureForImage(int image_index) {
    const tinygltf::Image& image = At(model_.images, image_index, "image");
    int& texture = image_texture_[static_cast<std::size_t>(image_index)];
    if (texture != kNotConverted) return texture;
    cv::Mat3b bgr = ToBgr(image);
    texture = bgr.empty() ? -1 : static_cast<int>(scene_.textures.size());
    if (!bgr.empty()) scene_.textures.push_back(std::move(bgr));
    return texture;
  }

  // tinygltf's pixels are RGB(A), 8 or 16 bits, rows from the top; OpenCV wants BGR.
  static cv::Mat3b ToBgr(const tinygltf::Image& image) {
    const int channels = image.component;
    const int bytes = image.bits / 8;
    if (image.width < 1 || image.height < 1 || channels < 1 || channels > 4 ||
        (bytes != 1 && bytes != 2) ||
        image.image.size() != static_cast<std::size_t>(image.width) * image.height * channels *
                                  static_cast<std::size_t>(bytes)) {
      return {};
    }
    cv::Mat3b bgr(image.height, image.width);
    const unsigned char* p = image.image.data();
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x, p += channels * bytes) {
        auto channel = [&](int c) { return Channel8(p, std::min(c, channels - 1), bytes); };
        // Grey (with or without alpha) repeats its one colour channel.
        const bool grey = channels < 3;
        bgr(y, x) = cv::Vec3b(channel(grey ? 0 : 2), channel(grey ? 0 : 1), channel(0));
      }
    }
    return bgr;
  }

  static unsigned char Channel8(const unsigned char* pixel, int channel, int bytes) {
    if (bytes == 1) return pixel[channel];
    std::uint16_t value;
    std::memcpy(&value, pixel + 2 * channel, sizeof value);
    return static_cast<unsigned char>(value >> 8);
  }

  // --- Nodes ---

  void Visit(int index, const Eigen::Matrix4d& parent, Tag tag, int depth) {
    const tinygltf::Node& node = At(model_.nodes, index, "node");
    if (depth > options_.max_node_depth) {
      Fail("node hierarchy deeper than " + std::to_string(options_.max_node_depth));
    }
    const auto i = static_cast<std::size_t>(index);
    if (visiting_[i]) Fail("node " + std::to_string(index) + " is its own ancestor (cycle)");
    // glTF nodes form trees; sharing would also let a small file expand exponentially.
    if (visited_[i]) Fail("node " + std::to_string(index) + " has more than one parent");
    visiting_[i] = visited_[i] = true;
    const Eigen::Matrix4d world = parent * LocalMatrix(node, index);
    tag = NodeTag(node, index).value_or(tag);
    AddLight(node, index, world);
    if (node.mesh != -1) {
      const tinygltf::Mesh& mesh = At(model_.meshes, node.mesh, "mesh");
      if (tag != Tag::kIgnore) AddMesh(mesh, NodeName(node, index), world, tag);
    }
    for (int child : node.children) Visit(child, world, tag, depth + 1);
    visiting_[i] = false;
  }

  Eigen::Matrix4d LocalMatrix(const tinygltf::Node& node, int index) const {
    const std::string name = "node " + std::to_string(index);
    const bool trs_ok = (node.translation.empty() || node.translation.size() == 3) &&
                        (node.rotation.empty() || node.rotation.size() == 4) &&
                        (node.scale.empty() || node.scale.size() == 3);
    if (!trs_ok || !(node.matrix.empty() || node.matrix.size() == 16)) {
      Fail(name + ": matrix, translation, rotation or scale has the wrong length");
    }
    if (!AllFinite(node.matrix) || !AllFinite(node.translation) || !AllFinite(node.rotation) ||
        !AllFinite(node.scale)) {
      Fail(name + ": non-finite transform");
    }
    if (!node.matrix.empty()) return Eigen::Map<const Eigen::Matrix4d>(node.matrix.data());
    if (!node.rotation.empty() &&
        Eigen::Vector4d(node.rotation[0], node.rotation[1], node.rotation[2], node.rotation[3])
                .norm() == 0.0) {
      Fail(name + ": zero rotation quaternion");
    }
    return NodeMatrixFromTrs(node);
  }

  std::optional<Tag> NodeTag(const tinygltf::Node& node, int index) {
    if (!node.extras.IsObject() || !node.extras.Has("label")) return std::nullopt;
    scene_.labelled = true;
    const tinygltf::Value& value = node.extras.Get("label");
    const std::string label = value.IsString() ? value.Get<std::string>() : std::string();
    if (label == "ignore") return Tag::kIgnore;
    // "drop" is the legacy spelling of drop_off (scenes written before LabelName): still read.
    const std::optional<Label> named = label == "drop" ? Label::kDropOff : ParseLabelName(label);
    if (named == Label::kGround) return Tag::kGround;
    if (named == Label::kObstacle) return Tag::kObstacle;
    if (named == Label::kDropOff) return Tag::kDropOff;
    Fail("node " + std::to_string(index) + ": extras.label must be one of " +
         std::string(LabelName(Label::kGround)) + ", " + std::string(LabelName(Label::kObstacle)) +
         ", " + std::string(LabelName(Label::kDropOff)) + " (or its old name drop), ignore" +
         (value.IsString() ? ", not \"" + label + "\"" : ""));
  }

  static std::string NodeName(const tinygltf::Node& node, int index) {
    return node.name.empty() ? "node" + std::to_string(index) : node.name;
  }

  // --- Lights (KHR_lights_punctual) ---

  void AddLight(const tinygltf::Node& node, int index, const Eigen::Matrix4d& world) {
    const auto extension = node.extensions.find("KHR_lights_punctual");
    if (extension == node.extensions.end()) return;
    const std::string where = "node " + std::to_string(index) + ": KHR_lights_punctual";
    const tinygltf::Value& ref = extension->second;
    if (!ref.IsObject() || !ref.Has("light") || !ref.Get("light").IsInt()) {
      Fail(where + " needs an integer 'light'");
    }
    if (scene_.lights.size() >= kMaxLights)
      Fail("more than " + std::to_string(kMaxLights) + " lights");
    const tinygltf::Light& in = At(model_.lights, ref.Get("light").Get<int>(), "light");
    Light out;
    out.name = in.name;
    if (in.type == "directional") {
      out.type = Light::Type::kDirectional;
    } else if (in.type == "point") {
      out.type = Light::Type::kPoint;
    } else if (in.type == "spot") {
      out.type = Light::Type::kSpot;
    } else {
      Fail(where + ": light type must be directional, point or spot, not \"" + in.type + "\"");
    }
    if (!in.color.empty()) {
      if (in.color.size() != 3 || !AllFinite(in.color) ||
          *std::min_element(in.color.begin(), in.color.end()) < 0) {
        Fail(where + ": color must be 3 finite numbers >= 0");
      }
      out.color = Eigen::Vector3d(in.color[0], in.color[1], in.color[2]);
    }
    const double outer = in.spot.outerConeAngle, inner = in.spot.innerConeAngle;
    // inner == outer is a hard-edged spot (Blender writes it); the cone maths guards the division.
    if (!std::isfinite(in.intensity) || in.intensity < 0 || in.intensity > kMaxIntensity ||
        !std::isfinite(in.range) || in.range < 0 ||
        !(inner >= 0 && inner <= outer && outer <= std::numbers::pi / 2)) {
      Fail(where +
           ": intensity must be in [0, 1e12], range >= 0, and 0 <= innerConeAngle <= "
           "outerConeAngle <= pi/2");
    }
    out.intensity = in.intensity;
    out.range_m = in.range;
    out.inner_cone_rad = inner;
    out.outer_cone_rad = outer;
    // A light shines along its node's -z; scale does not apply to lights.
    out.position_in_world = world.topRightCorner<3, 1>();
    const Eigen::Vector3d direction = -world.block<3, 1>(0, 2);
    if (!(direction.norm() > 0)) Fail(where + ": the node's transform has no direction");
    out.direction_in_world = direction.normalized();
    scene_.lights.push_back(std::move(out));
  }

  // --- Meshes ---

  void AddMesh(const tinygltf::Mesh& mesh, const std::string& name, const Eigen::Matrix4d& world,
               Tag tag) {
    for (const tinygltf::Primitive& primitive : mesh.primitives) {
      const int mode = primitive.mode == -1 ? TINYGLTF_MODE_TRIANGLES : primitive.mode;
      if (mode >= TINYGLTF_MODE_POINTS && mode <= TINYGLTF_MODE_LINE_STRIP) continue;
      if (mode < TINYGLTF_MODE_POINTS || mode > TINYGLTF_MODE_TRIANGLE_FAN) {
        Fail("primitive mode " + std::to_string(primitive.mode) + " unknown");
      }
      Mesh out = ReadPrimitive(primitive, mode, world);
      out.name = name;
      LabelTriangles(&out, tag, world.topLeftCorner<3, 3>().determinant() < 0.0);
      if (!out.triangles.empty()) scene_.meshes.push_back(std::move(out));
    }
  }

  Mesh ReadPrimitive(const tinygltf::Primitive& primitive, int mode, const Eigen::Matrix4d& world) {
    Mesh out;
    if (primitive.material != -1) At(model_.materials, primitive.material, "material");
    out.material = primitive.material;
    const auto position = primitive.attributes.find("POSITION");
    if (position == primitive.attributes.end()) Fail("triangle primitive without POSITION");
    const AccessorView positions = View(position->second, AccessorUse::kPosition);
    out.triangles = Assemble(ReadIndices(primitive.indices, positions.count), mode);
    CountVertices(positions.count);
    out.vertices = ReadPositions(positions, position->second, world);
    const auto texcoord = primitive.attributes.find("TEXCOORD_0");
    if (texcoord != primitive.attributes.end()) {
      out.uvs = ReadTexcoords(texcoord->second, positions.count);
    }
    return out;
  }

  // Vertices of indexed meshes are not bounded by the triangle limit: bound them too.
  void CountVertices(std::size_t count) {
    const std::size_t limit =
        options_.max_triangles > SIZE_MAX / 3 ? SIZE_MAX : options_.max_triangles * 3;
    if (count > limit - std::min(limit, vertex_count_)) {
      Fail("more than " + std::to_string(limit) + " vertices");
    }
    vertex_count_ += count;
  }

  AccessorView View(int index, AccessorUse use) const {
    const tinygltf::Accessor& a = At(model_.accessors, index, "accessor");
    const std::string name = "accessor " + std::to_string(index);
    if (a.sparse.isSparse) Fail(name + ": sparse accessors are not supported");
    const int component_bytes = ComponentBytes(a.componentType);
    const int components = ComponentsInType(a.type);
    if (component_bytes == 0 || components == 0 || !AllowedFor(use, a)) {
      Fail(name + ": componentType " + std::to_string(a.componentType) + " with type " +
           std::to_string(a.type) + " is not valid for " + UseName(use));
    }
    if (a.bufferView == -1) Fail(name + ": no bufferView");
    const tinygltf::BufferView& view = At(model_.bufferViews, a.bufferView, "bufferView");
    const tinygltf::Buffer& buffer = At(model_.buffers, view.buffer, "buffer");
    if (view.byteLength > buffer.data.size() ||
        view.byteOffset > buffer.data.size() - view.byteLength) {
      Fail("bufferView " + std::to_string(a.bufferView) + " runs past the end of buffer " +
           std::to_string(view.buffer));
    }
    const std::size_t element = static_cast<std::size_t>(component_bytes) * components;
    const std::size_t stride = view.byteStride == 0 ? element : view.byteStride;
    if (stride < element) Fail(name + ": byteStride smaller than an element");
    if (a.byteOffset > view.byteLength ||
        !ElementsFit(a.count, stride, element, view.byteLength - a.byteOffset)) {
      Fail(name + ": " + std::to_string(a.count) + " elements run past the end of bufferView " +
           std::to_string(a.bufferView));
    }
    return {buffer.data.data() + view.byteOffset + a.byteOffset,
            a.count,
            stride,
            a.componentType,
            components,
            a.normalized};
  }

  std::vector<Eigen::Vector3f> ReadPositions(const AccessorView& v, int index,
                                             const Eigen::Matrix4d& world) const {
    std::vector<Eigen::Vector3f> out(v.count);
    for (std::size_t i = 0; i < v.count; ++i) {
      const unsigned char* p = v.data + i * v.stride;
      Eigen::Vector4d local(ReadComponent(p, v.component_type, false),
                            ReadComponent(p + 4, v.component_type, false),
                            ReadComponent(p + 8, v.component_type, false), 1.0);
      const Eigen::Vector3f point = (world * local).head<3>().cast<float>();
      if (!point.allFinite()) {
        Fail("accessor " + std::to_string(index) + ": non-finite position " + std::to_string(i));
      }
      out[i] = point;
    }
    return out;
  }

  std::vector<Eigen::Vector2f> ReadTexcoords(int index, std::size_t vertex_count) const {
    const AccessorView v = View(index, AccessorUse::kTexcoord);
    if (v.count != vertex_count) {
      Fail("accessor " + std::to_string(index) + ": TEXCOORD_0 count differs from POSITION's");
    }
    const int bytes = ComponentBytes(v.component_type);
    std::vector<Eigen::Vector2f> out(v.count);
    for (std::size_t i = 0; i < v.count; ++i) {
      const unsigned char* p = v.data + i * v.stride;
      out[i] = Eigen::Vector2d(ReadComponent(p, v.component_type, v.normalized),
                               ReadComponent(p + bytes, v.component_type, v.normalized))
                   .cast<float>();
      if (!out[i].allFinite()) Fail("accessor " + std::to_string(index) + ": non-finite uv");
    }
    return out;
  }

  // Indices of the primitive's vertices in drawing order; 0..n-1 when it has none.
  std::vector<std::uint32_t> ReadIndices(int index, std::size_t vertex_count) const {
    std::vector<std::uint32_t> out;
    if (index == -1) {
      if (vertex_count > UINT32_MAX) Fail("too many vertices in one primitive");
      out.resize(vertex_count);
      for (std::size_t i = 0; i < vertex_count; ++i) out[i] = static_cast<std::uint32_t>(i);
      return out;
    }
    const AccessorView v = View(index, AccessorUse::kIndices);
    if (v.count / 3 > options_.max_triangles) Fail("too many triangles");
    out.resize(v.count);
    for (std::size_t i = 0; i < v.count; ++i) {
      const double value = ReadComponent(v.data + i * v.stride, v.component_type, false);
      if (value >= static_cast<double>(vertex_count)) {
        Fail("accessor " + std::to_string(index) + ": index " +
             std::to_string(static_cast<std::uint64_t>(value)) + " not below the vertex count " +
             std::to_string(vertex_count));
      }
      out[i] = static_cast<std::uint32_t>(value);
    }
    return out;
  }

  // Triangle lists, strips and fans as the glTF spec orders their vertices.
  std::vector<Eigen::Vector3i> Assemble(const std::vector<std::uint32_t>& idx, int mode) {
    const std::size_t n = idx.size();
    std::size_t count = 0;
    if (mode == TINYGLTF_MODE_TRIANGLES) count = n / 3;
    if (mode != TINYGLTF_MODE_TRIANGLES && n >= 3) count = n - 2;
    if (count > options_.max_triangles - triangle_count_) {
      Fail("more than " + std::to_string(options_.max_triangles) + " triangles");
    }
    triangle_count_ += count;
    std::vector<Eigen::Vector3i> out(count);
    auto at = [&](std::size_t i) { return static_cast<int>(idx[i]); };
    for (std::size_t t = 0; t < count; ++t) {
      if (mode == TINYGLTF_MODE_TRIANGLES) {
        out[t] = {at(3 * t), at(3 * t + 1), at(3 * t + 2)};
      } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        out[t] = t % 2 == 0 ? Eigen::Vector3i(at(t), at(t + 1), at(t + 2))
                            : Eigen::Vector3i(at(t + 1), at(t), at(t + 2));
      } else {
        out[t] = {at(t + 1), at(t + 2), at(0)};
      }
    }
    return out;
  }

  // Drops zero-area triangles and labels the rest by tag or, without one, by geometry.
  void LabelTriangles(Mesh* mesh, Tag tag, bool mirrored) const {
    std::vector<Eigen::Vector3i> kept;
    kept.reserve(mesh->triangles.size());
    for (const Eigen::Vector3i& t : mesh->triangles) {
      const Eigen::Vector3d a = mesh->vertices[static_cast<std::size_t>(t[0])].cast<double>();
      const Eigen::Vector3d b = mesh->vertices[static_cast<std::size_t>(t[1])].cast<double>();
      const Eigen::Vector3d c = mesh->vertices[static_cast<std::size_t>(t[2])].cast<double>();
      Eigen::Vector3d normal = (b - a).cross(c - a);
      const double length = normal.norm();
      if (!(length > 0.0) || !std::isfinite(length)) continue;
      // A mirroring transform reverses the winding, so the front face's normal flips (glTF spec).
      if (mirrored) normal = -normal;
      kept.push_back(t);
      mesh->labels.push_back(TriangleLabel(tag, normal / length, a.y(), b.y(), c.y()));
    }
    mesh->triangles = std::move(kept);
  }

  Label TriangleLabel(Tag tag, const Eigen::Vector3d& unit_normal, double ya, double yb,
                      double yc) const {
    if (tag == Tag::kGround) return Label::kGround;
    if (tag == Tag::kObstacle) return Label::kObstacle;
    if (tag == Tag::kDropOff) return Label::kDropOff;
    const double floor = scene_.floor_y, tolerance = options_.floor_tolerance_m;
    const double cos_limit =
        std::cos(options_.ground_normal_tolerance_deg * std::numbers::pi / 180.0);
    const bool level = unit_normal.y() >= cos_limit;
    const bool on_floor = std::abs(ya - floor) <= tolerance && std::abs(yb - floor) <= tolerance &&
                          std::abs(yc - floor) <= tolerance;
    if (level && on_floor) return Label::kGround;
    if (std::max({ya, yb, yc}) < floor - tolerance) return Label::kDropOff;
    return Label::kObstacle;
  }

  static constexpr int kNotConverted = -2;
  static constexpr std::size_t kMaxLights = 256;
  static constexpr double kMaxIntensity = 1e12;  // beyond float range once squared and summed

  const std::string& path_;
  const SceneLoadOptions& options_;
  const tinygltf::Model& model_;
  Scene scene_;
  std::vector<int> image_texture_;  // glTF image -> Scene::textures index, -1, or kNotConverted
  std::vector<bool> visiting_;      // on the current root-to-node path
  std::vector<bool> visited_;
  std::size_t triangle_count_ = 0;
  std::size_t vertex_count_ = 0;
};

enum class Format { kGltf, kGlb };

Format FormatOf(const std::string& path) {
  const std::string extension = AsciiLower(fs::path(path).extension().string());
  if (extension == ".gltf") return Format::kGltf;
  if (extension == ".glb") return Format::kGlb;
  throw InputError(path + ": not a .gltf or .glb file");
}

// Reads the file ourselves (size limit, nesting check) and lets tinygltf parse the bytes.
tinygltf::Model ParseModel(const std::string& path, const SceneLoadOptions& options,
                           std::vector<std::string>* warnings) {
  const Format format = FormatOf(path);
  std::error_code ec;
  const fs::path file = fs::canonical(path, ec);
  std::vector<unsigned char> data;
  std::string err;
  if (ec || !ReadBounded(file, options.max_file_bytes, &data, &err)) {
    throw InputError(path + ": " + (ec ? "no such file" : err));
  }
  if (data.empty() || data.size() > UINT_MAX) throw InputError(path + ": empty or too large");
  const int nesting =
      format == Format::kGlb ? GlbJsonNesting(data) : JsonNesting(data.data(), data.size());
  if (nesting > kMaxJsonNesting) throw InputError(path + ": JSON nested too deeply");

  tinygltf::Model model;
  LoadContext context{file.parent_path(), options.max_file_bytes, &model, warnings};
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks(
      {&FsFileExists, &FsExpandFilePath, &FsReadWholeFile, &FsWriteWholeFile, &context});
  loader.SetImageLoader(&LoadImage, &context);
  std::string warn;
  const std::string folder = context.folder.string();
  const auto size = static_cast<unsigned int>(data.size());
  bool ok = false;
  try {
    ok = format == Format::kGlb
             ? loader.LoadBinaryFromMemory(&model, &err, &warn, data.data(), size, folder)
             : loader.LoadASCIIFromString(&model, &err, &warn,
                                          reinterpret_cast<const char*>(data.data()), size, folder);
  } catch (const std::exception& e) {  // tinygltf uses .at() on some malformed input
    throw InputError(path + ": malformed glTF: " + e.what());
  }
  if (!ok) throw InputError(path + ": " + Trimmed(err.empty() ? "cannot parse glTF" : err));
  if (!warn.empty()) warnings->push_back(Trimmed(warn));
  return model;
}

}  // namespace

void SceneLoadOptions::Check() const {
  if (max_file_bytes == 0) throw OptionError("max_file_bytes", "must be positive");
  if (max_triangles == 0) throw OptionError("max_triangles", "must be positive");
  if (max_node_depth <= 0) throw OptionError("max_node_depth", "must be positive");
  if (!(ground_normal_tolerance_deg >= 0.0) || !std::isfinite(ground_normal_tolerance_deg)) {
    throw OptionError("ground_normal_tolerance_deg", "must be finite and non-negative");
  }
  if (!(floor_tolerance_m >= 0.0) || !std::isfinite(floor_tolerance_m)) {
    throw OptionError("floor_tolerance_m", "must be finite and non-negative");
  }
}

Scene LoadGltfScene(const std::string& path, const SceneLoadOptions& options) {
  options.Check();
  std::vector<std::string> warnings;
  const tinygltf::Model model = ParseModel(path, options, &warnings);
  Scene scene = SceneBuilder(path, options, model).Build();
  scene.warnings = std::move(warnings);
  return scene;
}

}  // namespace floorbench::sim
