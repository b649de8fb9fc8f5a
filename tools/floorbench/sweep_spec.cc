#include "tools/floorbench/sweep_spec.h"

#include <cmath>
#include <set>

#include "core/types.h"
#include "sim/json_fields.h"
#include "sim/trajectory.h"

namespace floorbench::cli {
namespace {

using Json = nlohmann::json;

// "METHOD.KEY": [values] of a sweep spec's axes.
SweepSpec::OptionAxis OptionAxis(const std::string& key, const Json& values,
                                 const std::string& where) {
  const std::size_t dot = key.find('.');
  bool known = false;
  for (const detectors::DetectorInfo& d : detectors::Detectors()) {
    known |= dot != std::string::npos && key.substr(0, dot) == d.name;
  }
  if (!known) {
    throw InputError(where +
                     ": unknown axis (scene, obstacles, height_m, pitch_deg, roll_deg, "
                     "noise_scale, method, threshold, or METHOD.OPTION of " +
                     detectors::DetectorNames() + ")");
  }
  if (!values.is_array() || values.empty()) throw InputError(where + ": must be a non-empty list");
  return {key.substr(0, dot), key.substr(dot + 1), where, values.get<std::vector<Json>>()};
}

std::vector<double> Numbers(const Json& j, const char* key, std::vector<double> fallback,
                            const std::string& where) {
  if (!j.contains(key)) return fallback;
  const Json& v = j[key];
  if (!v.is_array() || v.empty()) throw InputError(where + ": '" + key + "' must be a list");
  std::vector<double> out;
  for (const Json& x : v) {
    if (!x.is_number() || !std::isfinite(x.get<double>())) {
      throw InputError(where + ": '" + key + "' must hold numbers");
    }
    out.push_back(x.get<double>());
  }
  return out;
}

const Json& List(const Json& a, const char* key, const std::string& where) {
  if (!a[key].is_array() || a[key].empty()) {
    throw InputError(where + ": '" + key + "' must be a non-empty list");
  }
  return a[key];
}

}  // namespace

SweepSpec ParseSweepSpec(const Json& j, const std::string& path) {
  if (!j.is_object() || !j.contains("axes") || !j["axes"].is_object()) {
    throw InputError(path + ": a sweep spec is an object with \"axes\" (docs/experiments.md)");
  }
  for (const auto& [key, value] : j.items()) {
    if (key != "axes" && key != "frames" && key != "scale" && key != "seed" && key != "sensor" &&
        key != "name" && key != "description" && key != "set") {
      throw InputError(path + ": unknown key '" + key + "'");
    }
  }
  SweepSpec s;
  const Json& a = j["axes"];
  const std::string where = path + ": axes";
  for (const auto& [key, value] : a.items()) {
    static const std::set<std::string> known = {"scene",    "obstacles",   "height_m", "pitch_deg",
                                                "roll_deg", "noise_scale", "method",   "threshold"};
    if (known.count(key)) continue;
    s.option_axes.push_back(OptionAxis(key, value, where + "." + key));
  }
  if (j.contains("set")) {
    if (!j["set"].is_object()) throw InputError(path + ": 'set' must be an object of METHOD.KEY");
    for (const auto& [key, value] : j["set"].items()) {
      s.option_axes.push_back(OptionAxis(key, Json::array({value}), path + ": set." + key));
    }
  }
  if (a.contains("scene")) {
    s.scenes.clear();
    for (const Json& x : List(a, "scene", where)) {
      if (!x.is_string()) throw InputError(where + ": 'scene' holds names or .glb paths");
      s.scenes.push_back(x.get<std::string>());
    }
  }
  for (double n :
       a.contains("obstacles") ? Numbers(a, "obstacles", {}, where) : std::vector<double>{}) {
    if (n < 0 || n > 200 || n != std::floor(n)) throw InputError(where + ": obstacles 0..200");
    s.obstacles.push_back(static_cast<int>(n));
  }
  s.heights = Numbers(a, "height_m", s.heights, where);
  s.pitches = Numbers(a, "pitch_deg", s.pitches, where);
  s.rolls = Numbers(a, "roll_deg", s.rolls, where);
  s.noise = Numbers(a, "noise_scale", s.noise, where);
  for (double n : s.noise) {
    if (n < 0 || n > 20) throw InputError(where + ": noise_scale in [0, 20]");
  }
  if (a.contains("method")) {
    s.methods.clear();
    for (const Json& x : List(a, "method", where)) {
      if (!x.is_string()) throw InputError(where + ": 'method' holds method names");
      detectors::FindDetector(x.get<std::string>(), detectors::InputKind::kDepthFrame);
      s.methods.push_back(x.get<std::string>());
    }
  }
  if (a.contains("threshold")) {
    s.thresholds.clear();
    for (const Json& x : List(a, "threshold", where)) {
      if (!x.is_null() && !(x.is_number() && x.get<double>() > 0)) {
        throw InputError(where + ": thresholds are numbers > 0 or null (the method's default)");
      }
      s.thresholds.push_back(x.is_null() ? std::nullopt : std::optional<double>(x.get<double>()));
    }
  }
  s.frames = sim::JsonWholeNumber(j, "frames", s.frames, 1, 1000, path);
  s.seed = static_cast<std::uint32_t>(sim::JsonWholeNumber(j, "seed", 1, 0, 1 << 30, path));
  if (j.contains("scale")) {
    if (!j["scale"].is_number()) throw InputError(path + ": 'scale' must be a number");
    s.scale = j["scale"].get<double>();
  }
  if (j.contains("sensor")) {
    if (!j["sensor"].is_string()) throw InputError(path + ": 'sensor' must be a string");
    s.sensor = j["sensor"].get<std::string>();
  }
  if (!(s.scale > 0.05 && s.scale <= 2)) throw InputError(path + ": scale in (0.05, 2]");
  // Every rig up front: a bad value must not fail the sweep halfway, its database half full.
  for (double h : s.heights) {
    for (double p : s.pitches) {
      for (double r : s.rolls) {
        sim::Rig rig;
        rig.height_m = h;
        rig.pitch_deg = p;
        rig.roll_deg = r;
        CheckAt(rig, where);
      }
    }
  }
  return s;
}

std::vector<DetectConfig> DetectConfigs(const SweepSpec& spec) {
  std::vector<DetectConfig> configs;
  for (const std::string& method : spec.methods) {
    const detectors::DetectorInfo& info =
        detectors::FindDetector(method, detectors::InputKind::kDepthFrame);
    std::vector<const SweepSpec::OptionAxis*> axes;
    for (const SweepSpec::OptionAxis& a : spec.option_axes) {
      if (a.method == method) axes.push_back(&a);
    }
    for (const std::optional<double>& threshold : spec.thresholds) {
      // The option axes' product, as a counter over their values (the last axis fastest).
      std::vector<std::size_t> at(axes.size(), 0);
      while (true) {
        DetectConfig c{method, threshold, {}, Json::object()};
        if (threshold) {
          c.overrides.push_back({"threshold.mode", "constant", "threshold axis"});
          c.overrides.push_back({"threshold.constant", *threshold, "threshold axis"});
        }
        for (std::size_t i = 0; i < axes.size(); ++i) {
          const Json& value = axes[i]->values[at[i]];
          c.overrides.push_back(
              {axes[i]->key, value, axes[i]->source + "[" + std::to_string(at[i]) + "]"});
          c.parameters[axes[i]->key] = value;
        }
        detectors::ConfiguredOptions(info, c.overrides);  // throws for a bad value
        configs.push_back(std::move(c));
        std::size_t i = axes.size();
        while (i > 0 && ++at[i - 1] == axes[i - 1]->values.size()) at[--i] = 0;
        if (i == 0) break;
      }
    }
  }
  return configs;
}

}  // namespace floorbench::cli
