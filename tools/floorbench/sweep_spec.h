// The grid of floorbench sweep: its spec file (docs/experiments.md) and the detector settings
// each rendering cell is segmented with.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "tools/floorbench/detectors/overrides.h"

namespace floorbench::cli {

struct SweepSpec {
  std::vector<std::string> scenes = {"office"};
  std::vector<int> obstacles;  // non-empty: generated rooms with this many scattered objects
  std::vector<double> heights = {0.6}, pitches = {20}, rolls = {0}, noise = {1};
  std::vector<std::string> methods = {"a2", "plane"};
  std::vector<std::optional<double>> thresholds = {std::nullopt};
  // "METHOD.KEY" axes and fixed "set" values, per method: key (without the method) and values.
  struct OptionAxis {
    std::string method, key, source;
    std::vector<nlohmann::json> values;
  };
  std::vector<OptionAxis> option_axes;
  int frames = 3;
  double scale = 0.5;
  std::uint32_t seed = 1;
  std::string sensor = "kinect";
};

// Throws InputError naming `path` and the key for anything it cannot use.
SweepSpec ParseSweepSpec(const nlohmann::json& j, const std::string& path);

// One way to segment a rendering cell: a method, its threshold and its option overrides.
struct DetectConfig {
  std::string method;
  std::optional<double> threshold;  // nullopt: the method's default
  std::vector<detectors::Override> overrides;
  nlohmann::json parameters = nlohmann::json::object();  // what the option axes set, by key
};

// Methods outermost, then thresholds, then the method's option axes (last fastest): a spec
// without option axes numbers its cells as before they existed. Every configuration is checked
// (InputError naming the spec and the axis), so no bad value fails the sweep halfway.
std::vector<DetectConfig> DetectConfigs(const SweepSpec& spec);

}  // namespace floorbench::cli
