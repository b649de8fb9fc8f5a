// floorbench scenegen: a preset or a JSON spec and a seed into a labelled .glb scene.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "core/depth_io.h"
#include "core/types.h"
#include "sim/scenegen/scenegen.h"
#include "tools/floorbench/commands.h"

namespace floorbench::cli {
namespace {

struct ScenegenArgs {
  std::string preset, spec, out, write_spec;
  unsigned seed = 1;
  bool list = false;
};

int RunScenegen(const ScenegenArgs& args) {
  namespace fs = std::filesystem;
  if (args.list) {
    for (const std::string& name : sim::PresetNames()) {
      std::printf("%-20s %s\n", name.c_str(), sim::PresetSpec(name).description.c_str());
    }
    return 0;
  }
  if (args.preset.empty() == args.spec.empty()) {
    throw InputError("scenegen: give one of --preset NAME and --spec FILE.json (or --list)");
  }
  if (args.out.empty()) throw InputError("scenegen: --out FILE.glb is required");
  if (fs::path(args.out).extension() != ".glb") throw InputError(args.out + ": must end in .glb");
  if (!args.write_spec.empty() && fs::path(args.write_spec) == fs::path(args.out)) {
    throw InputError(args.write_spec + ": --write-spec and --out name the same file");
  }
  sim::SceneSpec spec;
  try {
    spec = args.preset.empty() ? sim::ReadSceneSpec(args.spec) : sim::PresetSpec(args.preset);
  } catch (const OptionError& e) {  // an unknown preset: name the flag
    throw InputError("--preset: " + e.problem());
  }
  const sim::GeneratedScene scene = sim::GenerateScene(spec, args.seed);
  int asked = 0;
  for (const sim::Block& block : spec.objects) {
    if (const auto* scatter = std::get_if<sim::ScatterBlock>(&block)) asked += scatter->count;
  }
  if (scene.scattered < asked) {
    std::fprintf(stderr,
                 "floorbench: warning: scatter placed %d of %d objects (the area is crowded)\n",
                 scene.scattered, asked);
  }
  std::vector<std::pair<std::string, std::string>> files = {{scene.glb, args.out}};
  if (!args.write_spec.empty()) {
    files.emplace_back(sim::SpecToJson(spec).dump(2) + "\n", args.write_spec);
  }
  WriteTextsAtomic(files);
  std::printf("wrote %s: %zu triangles, %d nodes, %d textures, %zu bytes (%s, seed %u)\n",
              args.out.c_str(), scene.triangles, scene.nodes, scene.textures, scene.glb.size(),
              args.preset.empty() ? args.spec.c_str() : ("preset " + args.preset).c_str(),
              args.seed);
  return 0;
}

}  // namespace

void AddScenegenCommand(CLI::App* app, CommandRunner* runner) {
  CLI::App* cmd = app->add_subcommand(
      "scenegen", "Generate a labelled indoor glTF scene (.glb) from a preset or a JSON spec");
  ScenegenArgs& args = runner->Add(cmd, RunScenegen);
  cmd->add_flag("--list", args.list, "List the presets and exit");
  cmd->add_option("--preset", args.preset, "Preset name (see --list)");
  cmd->add_option("--spec", args.spec, "Scene spec JSON (docs/scenegen.md)");
  cmd->add_option("--seed", args.seed, "Seed of textures and scattered objects")
      ->capture_default_str();
  cmd->add_option("--out", args.out, "Scene to write (.glb)");
  cmd->add_option("--write-spec", args.write_spec,
                  "Also write the full spec (every default filled in) as JSON");
}

}  // namespace floorbench::cli
