#include "hw/depth_source.h"

#include <filesystem>

namespace floorbench::hw {

void SourceOptions::Check() const {
  if (width <= 0 || height <= 0) throw OptionError("width", "the frame size must be positive");
  if (fps <= 0) throw OptionError("fps", "must be a positive number of frames per second");
  if (!(timeout_s > 0)) throw OptionError("timeout_s", "must be a positive number of seconds");
}

void DepthSource::StartOniRecording(const std::string& path) {
  throw InputError(path + ": only OpenNI2 sources (openni2:, oni:) record to .oni; this is " +
                   Info().kind + " (record a folder instead)");
}

std::unique_ptr<DepthSource> OpenSource(const std::string& spec, const SourceOptions& options) {
  CheckAt(options, spec);
  const std::size_t colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  const std::string rest = colon == std::string::npos ? "" : spec.substr(colon + 1);
  if (kind == "openni2") return OpenOpenNI2(rest, options);
  if (kind == "oni") return OpenOniFile(rest, options);
  if (kind == "dataset") return OpenFolder(rest, options);
  if (kind == "freenect") {
    int index = 0;
    try {
      std::size_t used = 0;
      if (!rest.empty()) index = std::stoi(rest, &used);
      if (used != rest.size() || index < 0) throw std::invalid_argument("index");
    } catch (const std::exception&) {
      throw InputError(spec + ": freenect:N takes a device index (0, 1, ...)");
    }
    return OpenFreenect(index, options);
  }
  if (spec.size() > 4 && spec.ends_with(".oni")) return OpenOniFile(spec, options);
  if (IsFolder(spec)) return OpenFolder(spec, options);
  throw InputError(spec +
                   ": not a source; use openni2[:URI], oni:FILE, freenect[:N], dataset:DIR "
                   "or sim:RECIPE");
}

}  // namespace floorbench::hw
