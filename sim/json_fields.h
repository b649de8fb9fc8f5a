// Reading checked fields of the JSON files users write (recipes, sweep specs).
#pragma once

#include <cmath>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>

#include "core/types.h"

namespace floorbench::sim {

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

}  // namespace floorbench::sim
