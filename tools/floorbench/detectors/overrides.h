// Option overrides from the command line (--set key=value, --threshold) and sweep specs, applied
// to a detector's options with one error line naming where the bad value came from.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tools/floorbench/detectors/registry.h"

namespace floorbench::detectors {

struct Override {
  std::string key;     // dotted field key: "sample_stride_px", "threshold.mode"
  Json value;          // of the field's type
  std::string source;  // where it came from, for errors: "--set sample_stride_px=4"
};

// "key=value": the value is read as JSON (4, 0.5, true, "x") and otherwise taken as a string
// (sensor). Throws InputError naming the flag without '='.
Override ParseSetFlag(const std::string& flag);
std::vector<Override> ParseSetFlags(const std::vector<std::string>& flags);

// Applies every override, then checks the options. Throws InputError naming the override and
// its key for an unknown key, a wrong type or a value out of range.
void ApplyOverrides(const DetectorInfo& info, const std::vector<Override>& overrides,
                    Options* options);

// The detector's defaults with the overrides applied and checked.
std::unique_ptr<Options> ConfiguredOptions(const DetectorInfo& info,
                                           const std::vector<Override>& overrides);

// Every field of a nested options object (a report's "options") as overrides, so a run can be
// repeated from its report alone.
std::vector<Override> OverridesFromJson(const Json& options, const std::string& source);

// The overrides as one JSON object by key, for reports and sweep rows.
Json OverridesJson(const std::vector<Override>& overrides);

}  // namespace floorbench::detectors
