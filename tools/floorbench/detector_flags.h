// The flags that choose and configure a detector (segment, eval, calibrate, experiment), read
// from the registry so that a new detector needs no flag of its own.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tools/floorbench/detectors/overrides.h"

namespace CLI {
class App;
}  // namespace CLI

namespace floorbench::cli {

// A flag's number as the user would have typed it: 0.05, nan.
std::string NumberText(double x);

// --method NAME, checked against the registry.
void AddMethodOption(CLI::App* cmd, std::string* method);

// --set KEY=VALUE, repeatable: any option of the method (floorbench methods NAME lists them).
void AddSetOption(CLI::App* cmd, std::vector<std::string>* set, const std::string& help = "");

// --threshold and --threshold-mode, the band of every depth detector.
struct ThresholdFlags {
  std::optional<double> threshold;
  std::string threshold_mode;
};
void AddThresholdOptions(CLI::App* cmd, ThresholdFlags* flags);

// --options FILE: every option of a report (segment's JSON line, eval's metrics.json), to repeat
// its run.
void AddOptionsFileOption(CLI::App* cmd, std::string* path);

// The options of a report file as overrides: its "options" object. Throws InputError naming the
// file when it has none.
std::vector<detectors::Override> OptionsFileOverrides(const std::string& path);

// The overrides the flags make, in order: --options FILE, --threshold-mode, --threshold, then each
// --set (a later one wins).
std::vector<detectors::Override> FlagOverrides(const std::string& options_file,
                                               const ThresholdFlags& threshold,
                                               const std::vector<std::string>& set);

// "--set a2.refit_on_ground=false" of a command that runs several methods: the overrides of
// `method` (prefix removed). Throws InputError for a key without a known method's prefix.
std::vector<detectors::Override> MethodOverrides(const std::vector<std::string>& set,
                                                 const std::string& method);

}  // namespace floorbench::cli
