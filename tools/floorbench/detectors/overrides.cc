#include "tools/floorbench/detectors/overrides.h"

namespace floorbench::detectors {

Override ParseSetFlag(const std::string& flag) {
  const std::size_t eq = flag.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError("--set " + flag + ": expected KEY=VALUE (floorbench methods lists the keys)");
  }
  Override o{flag.substr(0, eq), Json(), "--set " + flag};
  const std::string text = flag.substr(eq + 1);
  o.value = Json::parse(text, nullptr, false);
  if (o.value.is_discarded() || o.value.is_structured() || o.value.is_null()) o.value = text;
  return o;
}

std::vector<Override> ParseSetFlags(const std::vector<std::string>& flags) {
  std::vector<Override> out;
  for (const std::string& f : flags) out.push_back(ParseSetFlag(f));
  return out;
}

void ApplyOverrides(const DetectorInfo& info, const std::vector<Override>& overrides,
                    Options* options) {
  for (const Override& o : overrides) {
    if (!options->Set(o.key, o.value, o.source)) {
      throw InputError(o.source + ": " + o.key + ": no such option of method " + info.name +
                       " (floorbench methods " + info.name + " lists them)");
    }
  }
  try {
    options->Check();
  } catch (const OptionError& e) {
    // The last override of the key is the one that counts.
    for (auto o = overrides.rbegin(); o != overrides.rend(); ++o) {
      if (o->key == e.key()) throw InputError(o->source + ": " + e.what());
    }
    throw InputError("options of method " + info.name + ": " + e.what());
  }
}

std::unique_ptr<Options> ConfiguredOptions(const DetectorInfo& info,
                                           const std::vector<Override>& overrides) {
  std::unique_ptr<Options> options = info.default_options();
  ApplyOverrides(info, overrides, options.get());
  return options;
}

namespace {

void Flatten(const Json& j, const std::string& prefix, const std::string& source,
             std::vector<Override>* out) {
  for (const auto& [key, value] : j.items()) {
    if (value.is_object()) {
      Flatten(value, prefix + key + ".", source, out);
    } else {
      out->push_back({prefix + key, value, source});
    }
  }
}

}  // namespace

std::vector<Override> OverridesFromJson(const Json& options, const std::string& source) {
  if (!options.is_object()) throw InputError(source + ": options must be a JSON object");
  std::vector<Override> out;
  Flatten(options, "", source, &out);
  return out;
}

Json OverridesJson(const std::vector<Override>& overrides) {
  Json j = Json::object();
  for (const Override& o : overrides) j[o.key] = o.value;
  return j;
}

}  // namespace floorbench::detectors
