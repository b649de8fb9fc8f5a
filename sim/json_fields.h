// Reading the JSON files users write (rigs, trajectories, recipes, sweep specs) and their checked
// fields; the intrinsics object sim's files write.
#pragma once

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>

#include "core/camera.h"
#include "core/types.h"

namespace floorbench::sim {

// A JSON file's contents. Throws InputError "PATH: `missing`" when it is not a file, and
// "PATH: not valid JSON (...)" when it does not parse.
inline nlohmann::json ReadJsonFile(const std::string& path,
                                   const char* missing = "file not found") {
  if (!std::filesystem::is_regular_file(path)) throw InputError(path + ": " + missing);
  std::ifstream in(path, std::ios::binary);
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
}

// j[key] as a finite number, `fallback` when absent. Throws InputError naming `where` and the key
// otherwise.
inline double JsonNumber(const nlohmann::json& j, const char* key, double fallback,
                         const std::string& where) {
  if (!j.contains(key)) return fallback;
  if (!j[key].is_number() || !std::isfinite(j[key].get<double>())) {
    throw InputError(where + ": '" + key + "' must be a finite number");
  }
  return j[key].get<double>();
}

// j[key] as a whole number in [lo, hi], `fallback` when absent. Throws InputError naming
// `where` and the key otherwise.
inline int JsonWholeNumber(const nlohmann::json& j, const char* key, int fallback, int lo, int hi,
                           const std::string& where) {
  if (!j.contains(key)) return fallback;
  const nlohmann::json& v = j[key];
  if (!v.is_number() || v.get<double>() != std::floor(v.get<double>()) || v.get<double>() < lo ||
      v.get<double>() > hi) {
    throw InputError(where + ": '" + key + "' must be a whole number in " + std::to_string(lo) +
                     ".." + std::to_string(hi));
  }
  return static_cast<int>(v.get<double>());
}

// Refuses keys outside `keys`, so a typo fails instead of being ignored.
inline void JsonOnlyKeys(const nlohmann::json& j, std::initializer_list<const char*> keys,
                         const std::string& where) {
  for (const auto& item : j.items()) {
    bool known = false;
    for (const char* k : keys) known = known || item.key() == k;
    if (!known) throw InputError(where + ": unknown key '" + item.key() + "'");
  }
}

// A camera's intrinsics as sim's files write them: fx, fy, cx, cy, width, height (sequence.json's
// depth_camera, and the first keys of an rgb_camera object).
inline nlohmann::json IntrinsicsJson(const CameraIntrinsics& k) {
  return {{"fx", k.fx}, {"fy", k.fy},       {"cx", k.cx},
          {"cy", k.cy}, {"width", k.width}, {"height", k.height}};
}

}  // namespace floorbench::sim
