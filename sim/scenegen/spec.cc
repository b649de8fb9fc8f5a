// Scene specs: JSON to SceneSpec and back. Each block's fields are listed once (Fields below) and
// walked by a reader (with defaults and checks) and by a writer, so the two cannot drift apart.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <variant>

#include "core/fields.h"
#include "core/types.h"
#include "sim/scenegen/internal.h"
#include "sim/scenegen/scenegen.h"

namespace floorbench::sim {
namespace {

using Json = nlohmann::json;
using Names = std::initializer_list<const char*>;

const Names kMaterials = {"default", "absorbing", "specular"};
const Names kTextures = {"tiles", "carpet", "wood", "printed", "checker", "plain"};
const Names kLightTypes = {"directional", "point", "spot"};
const Names kScatterKinds = {"box", "cylinder"};

// Allowed values of a number (core/fields.h, the options schema's ranges).
constexpr double kMaxLength = 1000.0;
const Range kLength = AboveUpTo(0.0, kMaxLength);  // a size: > 0
const Range kCoordinate = Between(-kMaxLength, kMaxLength);
const Range kAngle = Between(-3600.0, 3600.0);
const Range kFraction = Between(0.0, 1.0);

std::string Join(Names names) {
  std::string out;
  for (const char* name : names) out += (out.empty() ? "" : ", ") + std::string(name);
  return out;
}

// Walks fields of a JSON object: values present are checked and stored, absent ones keep the
// member's default. Finish() refuses keys no field asked for (typos).
class Reader {
 public:
  Reader(const Json& j, std::string where, const std::string& source, double floor_y)
      : j_(j), where_(std::move(where)), source_(source), floor_y_(floor_y) {
    if (!j_.is_object()) FailHere("must be a JSON object");
  }

  [[noreturn]] void Fail(const std::string& key, const std::string& problem) const {
    throw InputError(source_ + ": " + where_ + (where_.empty() ? "" : ".") + key + ": " + problem);
  }
  [[noreturn]] void FailHere(const std::string& problem) const {
    throw InputError(source_ + ": " + (where_.empty() ? "spec" : where_) + ": " + problem);
  }

  void Num(const std::string& key, double& x, const Range& r) {
    if (const Json* v = Get(key)) x = Number(key, *v, r);
  }

  void Int(const std::string& key, int& x, int lo, int hi) {
    const Json* v = Get(key);
    if (v == nullptr) return;
    const std::string problem =
        "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    if (!v->is_number()) Fail(key, problem);
    const double d = v->get<double>();
    if (!(d >= lo && d <= hi) || d != std::floor(d)) Fail(key, problem);
    x = static_cast<int>(d);
  }

  void Bool(const std::string& key, bool& x) {
    const Json* v = Get(key);
    if (v == nullptr) return;
    if (!v->is_boolean()) Fail(key, "must be true or false");
    x = v->get<bool>();
  }

  // Any string when `allowed` is empty.
  void Str(const std::string& key, std::string& x, Names allowed) {
    const Json* v = Get(key);
    if (v == nullptr) return;
    x = String(key, *v, allowed);
  }

  // ground, obstacle or drop_off; "drop", drop_off's name in older specs, is still read.
  void SurfaceLabel(const std::string& key, Label& x) {
    const Json* v = Get(key);
    if (v == nullptr) return;
    const std::string name = String(key, *v, {});
    const std::optional<Label> label = name == "drop" ? Label::kDropOff : ParseLabelName(name);
    if (!label || *label == Label::kInvalid) {
      Fail(key, "'" + name + "' is not one of " + std::string(LabelName(Label::kGround)) + ", " +
                    std::string(LabelName(Label::kObstacle)) + ", " +
                    std::string(LabelName(Label::kDropOff)));
    }
    x = *label;
  }

  void StrList(const std::string& key, std::vector<std::string>& x, Names allowed) {
    const Json* v = Get(key);
    if (v == nullptr) return;
    if (!v->is_array() || v->empty()) Fail(key, "must be a non-empty array of strings");
    x.clear();
    for (const Json& item : *v) x.push_back(String(key, item, allowed));
  }

  template <int N>
  void Vec(const std::string& key, Eigen::Matrix<double, N, 1>& x, const Range& r) {
    const Json* v = Get(key);
    if (v == nullptr) return;
    if (!v->is_array() || v->size() != N)
      Fail(key, "must be an array of " + std::to_string(N) + " numbers");
    for (int i = 0; i < N; ++i) x[i] = Number(key, (*v)[static_cast<std::size_t>(i)], r);
  }

  void Color(const std::string& key, Eigen::Vector3d& x) { Vec<3>(key, x, kFraction); }

  // [x, z] on the floor or [x, y, z]; absent, y is the floor too.
  void Position(const std::string& key, Eigen::Vector3d& x) {
    const Json* v = Get(key);
    x.y() = floor_y_;
    if (v == nullptr) return;
    if (!v->is_array() || (v->size() != 2 && v->size() != 3)) {
      Fail(key, "must be [x, z] (on the floor) or [x, y, z]");
    }
    const bool on_floor = v->size() == 2;
    x.x() = Number(key, (*v)[0], kCoordinate);
    if (!on_floor) x.y() = Number(key, (*v)[1], kCoordinate);
    x.z() = Number(key, (*v)[on_floor ? 1 : 2], kCoordinate);
  }

  // A height that defaults to the floor's.
  void FloorHeight(const std::string& key, double& x) {
    x = floor_y_;
    Num(key, x, kCoordinate);
  }

  // A texture repeat's size: the texture's default when absent or 0.
  void TextureSize(const std::string& key, double& x, const std::string& texture) {
    Num(key, x, Between(0.0, kMaxLength));
    if (x == 0.0) x = scenegen::DefaultTextureSize(texture);
  }

  // check(), its OptionError named at this object's path.
  template <typename F>
  void Checked(const F& check) const {
    try {
      check();
    } catch (const OptionError& e) {
      Fail(e.key(), e.problem());
    }
  }

  // A key read elsewhere: Finish() accepts it.
  void Known(const std::string& key) { seen_.insert(key); }

  void Finish() const {
    for (const auto& item : j_.items()) {
      if (seen_.count(item.key()) == 0) Fail(item.key(), "unknown key");
    }
  }

  const std::string& where() const { return where_; }

 private:
  const Json* Get(const std::string& key) {
    seen_.insert(key);
    const auto it = j_.find(key);
    return it == j_.end() ? nullptr : &*it;
  }

  double Number(const std::string& key, const Json& v, const Range& r) const {
    if (!v.is_number()) Fail(key, "must be a number");
    const double x = v.get<double>();
    if (!r.Contains(x)) Fail(key, "must be " + r.Text() + ", not " + v.dump());
    return x;
  }

  std::string String(const std::string& key, const Json& v, Names allowed) const {
    if (!v.is_string()) Fail(key, "must be a string");
    const std::string s = v.get<std::string>();
    if (allowed.size() == 0) return s;
    for (const char* a : allowed) {
      if (s == a) return s;
    }
    Fail(key, "'" + s + "' is not one of " + Join(allowed));
  }

  const Json& j_;
  std::string where_;
  const std::string& source_;
  double floor_y_;
  std::set<std::string> seen_;
};

// Writes every field.
class Writer {
 public:
  void Num(const std::string& key, double& x, const Range&) { j_[key] = x; }
  void Int(const std::string& key, int& x, int, int) { j_[key] = x; }
  void Bool(const std::string& key, bool& x) { j_[key] = x; }
  void Str(const std::string& key, std::string& x, Names) { j_[key] = x; }
  void StrList(const std::string& key, std::vector<std::string>& x, Names) { j_[key] = x; }
  void SurfaceLabel(const std::string& key, Label& x) { j_[key] = std::string(LabelName(x)); }
  template <int N>
  void Vec(const std::string& key, Eigen::Matrix<double, N, 1>& x, const Range&) {
    Json a = Json::array();
    for (int i = 0; i < N; ++i) a.push_back(x[i]);
    j_[key] = a;
  }
  void Color(const std::string& key, Eigen::Vector3d& x) { Vec<3>(key, x, kFraction); }
  void Position(const std::string& key, Eigen::Vector3d& x) { Vec<3>(key, x, kCoordinate); }
  void FloorHeight(const std::string& key, double& x) { j_[key] = x; }
  void TextureSize(const std::string& key, double& x, const std::string&) { j_[key] = x; }
  Json Take() { return std::move(j_); }

 private:
  Json j_ = Json::object();
};

// Cross-field checks, throwing OptionError naming the key; a no-op for blocks without any.
void Check(const BlockBase&) {}

// --- The fields of every block ------------------------------------------------------------

template <class V>
void Fields(V& v, BlockBase& b) {
  v.Str("name", b.name, {});
  v.Str("material", b.material, kMaterials);
}

template <class V>
void Fields(V& v, LookSpec& l, const std::string& prefix = "") {
  v.Str(prefix + "texture", l.texture, kTextures);
  v.Color(prefix + "color", l.color);
  v.TextureSize(prefix + "texture_size_m", l.texture_size_m, l.texture);
}

template <class V>
void Fields(V& v, FloorBlock& b) {
  Fields(v, static_cast<BlockBase&>(b));
  Fields(v, b.look);
  v.template Vec<2>("center", b.center, kCoordinate);
  v.template Vec<2>("size", b.size, kLength);
  v.FloorHeight("y", b.y);
}

template <class V>
void Fields(V& v, RoomBlock& b) {
  Fields(v, static_cast<FloorBlock&>(b));
  Fields(v, b.wall_look, "wall_");
  v.Num("wall_height_m", b.wall_height_m, kLength);
  v.Num("wall_thickness_m", b.wall_thickness_m, kLength);
  v.Bool("ceiling", b.ceiling);
}

template <class V>
void Fields(V& v, BoxBlock& b) {
  Fields(v, static_cast<BlockBase&>(b));
  Fields(v, b.look);
  v.Position("position", b.position);
  v.template Vec<3>("size", b.size, kLength);
  v.Num("yaw_deg", b.yaw_deg, kAngle);
}

template <class V>
void Fields(V& v, CylinderBlock& b) {
  Fields(v, static_cast<BlockBase&>(b));
  Fields(v, b.look);
  v.Position("position", b.position);
  v.Num("radius_m", b.radius_m, kLength);
  v.Num("height_m", b.height_m, kLength);
}

template <class V>
void Fields(V& v, TableBlock& b) {
  Fields(v, static_cast<BlockBase&>(b));
  Fields(v, b.look);
  v.Position("position", b.position);
  v.Num("yaw_deg", b.yaw_deg, kAngle);
  v.template Vec<2>("top_size", b.top_size, kLength);
  v.Num("height_m", b.height_m, kLength);
  v.Num("top_thickness_m", b.top_thickness_m, kLength);
  v.Num("leg_thickness_m", b.leg_thickness_m, kLength);
  v.Num("overhang_m", b.overhang_m, Between(0.0, kMaxLength));
}

void Check(const TableBlock& b) {
  if (b.top_thickness_m >= b.height_m)
    throw OptionError("top_thickness_m", "must be below height_m");
  const double span = 2 * (b.overhang_m + b.leg_thickness_m);
  if (span >= b.top_size.minCoeff()) {
    throw OptionError("overhang_m",
                      "the legs (2 x (overhang_m + leg_thickness_m)) do not fit under the top");
  }
}

template <class V>
void Fields(V& v, ChairBlock& b) {
  Fields(v, static_cast<BlockBase&>(b));
  Fields(v, b.look);
  v.Position("position", b.position);
  v.Num("yaw_deg", b.yaw_deg, kAngle);
  v.template Vec<2>("seat_size", b.seat_size, kLength);
  v.Num("seat_height_m", b.seat_height_m, kLength);
  v.Num("seat_thickness_m", b.seat_thickness_m, kLength);
  v.Num("back_height_m", b.back_height_m, kLength);
  v.Num("leg_thickness_m", b.leg_thickness_m, kLength);
}

void Check(const ChairBlock& b) {
  if (b.seat_thickness_m >= b.seat_height_m) {
    throw OptionError("seat_thickness_m", "must be below seat_height_m");
  }
  if (2 * b.leg_thickness_m >= b.seat_size.minCoeff()) {
    throw OptionError("leg_thickness_m", "two legs do not fit under the seat");
  }
}

template <class V>
void Fields(V& v, StairsDownBlock& b) {
  Fields(v, static_cast<BlockBase&>(b));
  Fields(v, b.look);
  v.Position("position", b.position);
  v.Num("yaw_deg", b.yaw_deg, kAngle);
  v.Num("width_m", b.width_m, kLength);
  v.Num("rise_m", b.rise_m, kLength);
  v.Num("run_m", b.run_m, kLength);
  v.Int("steps", b.steps, 1, 100);
}

void Check(const StairsDownBlock& b) {
  if (std::fmod(b.yaw_deg, 90.0) != 0.0) {
    throw OptionError("yaw_deg", "must be a multiple of 90 (the floor's opening is axis-aligned)");
  }
}

template <class V>
void Fields(V& v, PitBlock& b) {
  Fields(v, static_cast<BlockBase&>(b));
  Fields(v, b.look);
  v.Position("position", b.position);
  v.template Vec<2>("size", b.size, kLength);
  v.Num("depth_m", b.depth_m, kLength);
}

template <class V>
void Fields(V& v, RampBlock& b) {
  Fields(v, static_cast<BlockBase&>(b));
  Fields(v, b.look);
  v.Position("position", b.position);
  v.Num("yaw_deg", b.yaw_deg, kAngle);
  v.Num("width_m", b.width_m, kLength);
  v.Num("length_m", b.length_m, kLength);
  v.Num("rise_m", b.rise_m, kLength);
  v.SurfaceLabel("label", b.label);
}

template <class V>
void Fields(V& v, CorridorBlock& b) {
  Fields(v, static_cast<BlockBase&>(b));
  Fields(v, b.look);
  v.Position("position", b.position);
  v.Num("yaw_deg", b.yaw_deg, kAngle);
  v.Num("width_m", b.width_m, kLength);
  v.Num("length_m", b.length_m, kLength);
  v.Num("wall_height_m", b.wall_height_m, kLength);
  v.Num("wall_thickness_m", b.wall_thickness_m, kLength);
}

template <class V>
void Fields(V& v, WallBlock& b) {
  Fields(v, static_cast<BlockBase&>(b));
  Fields(v, b.look);
  v.Position("position", b.position);
  v.Num("yaw_deg", b.yaw_deg, kAngle);
  v.Num("width_m", b.width_m, kLength);
  v.Num("height_m", b.height_m, kLength);
  v.Num("thickness_m", b.thickness_m, kLength);
}

template <class V>
void Fields(V& v, RugBlock& b) {
  Fields(v, static_cast<BlockBase&>(b));
  Fields(v, b.look);
  v.Position("position", b.position);
  v.template Vec<2>("size", b.size, kLength);
  v.Num("yaw_deg", b.yaw_deg, kAngle);
  v.Num("thickness_m", b.thickness_m, {0.0, scenegen::kFloorToleranceM, true});
}

template <class V>
void Fields(V& v, CheckerboardBlock& b) {
  Fields(v, static_cast<BlockBase&>(b));
  v.Position("position", b.position);
  v.Num("yaw_deg", b.yaw_deg, kAngle);
  v.Num("square_m", b.square_m, kLength);
  v.Int("rows", b.rows, 2, scenegen::kMaxBoardSquares);
  v.Int("cols", b.cols, 2, scenegen::kMaxBoardSquares);
  v.Num("thickness_m", b.thickness_m, {0.0, scenegen::kFloorToleranceM, true});
  v.Num("margin_m", b.margin_m, {0.0, kMaxLength});
}

template <class V>
void Fields(V& v, ScatterBlock& b) {
  Fields(v, static_cast<BlockBase&>(b));
  v.Str("texture", b.texture, kTextures);
  v.Int("count", b.count, 0, 500);
  v.template Vec<4>("area", b.area, kCoordinate);
  v.Num("min_gap_m", b.min_gap_m, {0.0, kMaxLength});
  v.Num("keep_clear_m", b.keep_clear_m, {0.0, kMaxLength});
  v.StrList("kinds", b.kinds, kScatterKinds);
  v.Num("size_min_m", b.size_min_m, kLength);
  v.Num("size_max_m", b.size_max_m, kLength);
  v.Num("height_min_m", b.height_min_m, kLength);
  v.Num("height_max_m", b.height_max_m, kLength);
  v.Num("absorbing_fraction", b.absorbing_fraction, kFraction);
  v.Num("specular_fraction", b.specular_fraction, kFraction);
}

void Check(const ScatterBlock& b) {
  if (!(b.area[0] < b.area[2] && b.area[1] < b.area[3])) {
    throw OptionError("area", "must be [x0, z0, x1, z1] with x0 < x1 and z0 < z1");
  }
  if (b.size_min_m > b.size_max_m) throw OptionError("size_min_m", "must not exceed size_max_m");
  if (b.height_min_m > b.height_max_m)
    throw OptionError("height_min_m", "must not exceed height_max_m");
  if (b.absorbing_fraction + b.specular_fraction > 1.0) {
    throw OptionError("specular_fraction",
                      "absorbing_fraction + specular_fraction must not exceed 1");
  }
}

template <class V>
void Fields(V& v, LightSpec& l) {
  v.Str("name", l.name, {});
  v.Str("type", l.type, kLightTypes);
  v.template Vec<3>("direction", l.direction, kCoordinate);
  v.template Vec<3>("position", l.position, kCoordinate);
  v.template Vec<3>("color", l.color, {0.0, 1e6});
  v.Num("intensity", l.intensity, {0.0, 1e9});
  v.Num("range_m", l.range_m, {0.0, 1e9});
  v.Num("inner_cone_deg", l.inner_cone_deg, {0.0, 90.0});
  v.Num("outer_cone_deg", l.outer_cone_deg, {0.0, 90.0});
}

void Check(const LightSpec& l) {
  if (l.type != "point" && !(l.direction.norm() > 0))
    throw OptionError("direction", "must not be zero");
  if (l.type == "spot" && !(l.inner_cone_deg < l.outer_cone_deg)) {
    throw OptionError("inner_cone_deg", "must be below outer_cone_deg");
  }
}

// --- Block types ----------------------------------------------------------------------------

template <typename T>
Block ReadBlock(Reader& r, int index) {
  T block;
  Fields(r, block);
  r.Checked([&] { Check(block); });
  r.Finish();
  if (block.name.empty()) block.name = T::kType + std::to_string(index);
  return block;
}

struct BlockType {
  const char* name;
  Block (*read)(Reader&, int);
};

template <typename... T>
std::vector<BlockType> BlockTypesOf(std::variant<T...>*) {
  return {{T::kType, &ReadBlock<T>}...};
}

const std::vector<BlockType>& BlockTypes() {
  static const std::vector<BlockType> types = BlockTypesOf(static_cast<Block*>(nullptr));
  return types;
}

std::string BlockTypeNames() {
  std::string out;
  for (const BlockType& t : BlockTypes()) out += (out.empty() ? "" : ", ") + std::string(t.name);
  return out;
}

Block ReadObject(const Json& j, int index, const std::string& source, double floor_y) {
  const std::string where = "objects[" + std::to_string(index) + "]";
  if (!j.is_object()) throw InputError(source + ": " + where + ": must be a JSON object");
  const auto type = j.find("type");
  if (type == j.end() || !type->is_string()) {
    throw InputError(source + ": " + where + ".type: missing (one of " + BlockTypeNames() + ")");
  }
  Reader reader(j, where, source, floor_y);
  reader.Known("type");
  for (const BlockType& t : BlockTypes()) {
    if (*type == t.name) return t.read(reader, index);
  }
  throw InputError(source + ": " + where + ".type: unknown block type '" +
                   type->get<std::string>() + "' (one of " + BlockTypeNames() + ")");
}

}  // namespace

SceneSpec ParseSceneSpec(const Json& j, const std::string& source) {
  SceneSpec spec;
  Reader top(j, "", source, 0.0);
  top.Str("name", spec.name, {});
  top.Str("description", spec.description, {});
  top.Num("floor_y", spec.floor_y, {-100.0, 100.0});
  const auto objects = j.find("objects");
  top.Known("objects");
  top.Known("lights");
  if (objects == j.end() || !objects->is_array()) {
    throw InputError(source + ": objects: must be an array of blocks");
  }
  if (objects->size() > 1000) throw InputError(source + ": objects: more than 1000 blocks");
  int openings = 0;
  std::set<std::string> names;
  for (std::size_t i = 0; i < objects->size(); ++i) {
    spec.objects.push_back(ReadObject((*objects)[i], static_cast<int>(i), source, spec.floor_y));
    const Block& block = spec.objects.back();
    const std::string& name =
        std::visit([](const auto& b) -> const std::string& { return b.name; }, block);
    if (!names.insert(name).second) {
      throw InputError(source + ": objects[" + std::to_string(i) + "].name: '" + name +
                       "' is taken by an earlier block");
    }
    openings += std::holds_alternative<StairsDownBlock>(block) ||
                std::holds_alternative<PitBlock>(block) || std::holds_alternative<HoleBlock>(block);
  }
  // Floors are cut on a grid through every opening's edges: keep it small.
  if (openings > scenegen::kMaxOpenings) {
    throw InputError(source + ": objects: more than " + std::to_string(scenegen::kMaxOpenings) +
                     " openings (stairs_down, pit, hole)");
  }
  const auto lights = j.find("lights");
  if (lights != j.end()) {
    if (!lights->is_array() || lights->size() > 100) {
      throw InputError(source + ": lights: must be an array of at most 100 lights");
    }
    for (std::size_t i = 0; i < lights->size(); ++i) {
      Reader r((*lights)[i], "lights[" + std::to_string(i) + "]", source, spec.floor_y);
      LightSpec light;
      Fields(r, light);
      r.Checked([&] { Check(light); });
      r.Finish();
      if (light.name.empty()) light.name = "light" + std::to_string(i);
      spec.lights.push_back(light);
    }
  }
  top.Finish();
  return spec;
}

SceneSpec ReadSceneSpec(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": file not found");
  std::ifstream in(path, std::ios::binary);
  Json j;
  try {
    j = Json::parse(in);
  } catch (const Json::exception& e) {
    throw InputError(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  return ParseSceneSpec(j, path);
}

Json SpecToJson(const SceneSpec& spec) {
  Json j = Json::object();
  j["name"] = spec.name;
  if (!spec.description.empty()) j["description"] = spec.description;
  j["floor_y"] = spec.floor_y;
  Json objects = Json::array();
  for (Block block : spec.objects) {
    std::visit(
        [&](auto& b) {
          Writer w;
          Fields(w, b);
          Json o = w.Take();
          o["type"] = std::decay_t<decltype(b)>::kType;
          objects.push_back(std::move(o));
        },
        block);
  }
  j["objects"] = std::move(objects);
  if (!spec.lights.empty()) {
    Json lights = Json::array();
    for (LightSpec light : spec.lights) {
      Writer w;
      Fields(w, light);
      lights.push_back(w.Take());
    }
    j["lights"] = std::move(lights);
  }
  return j;
}

}  // namespace floorbench::sim
