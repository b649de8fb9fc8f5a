// floorbench scenegen: a preset or a JSON spec and a seed into a labelled .glb scene.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "core/types.h"
#include "sim/scenegen.h"
#include "tools/floorbench/commands.h"

namespace floorbench::cli {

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
  const sim::SceneSpec spec =
      args.preset.empty() ? sim::ReadSceneSpec(args.spec) : sim::PresetSpec(args.preset);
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
  sim::WriteFilesAtomic(files);
  std::printf("wrote %s: %zu triangles, %d nodes, %d textures, %zu bytes (%s, seed %u)\n",
              args.out.c_str(), scene.triangles, scene.nodes, scene.textures, scene.glb.size(),
              args.preset.empty() ? args.spec.c_str() : ("preset " + args.preset).c_str(),
              args.seed);
  return 0;
}

}  // namespace floorbench::cli
