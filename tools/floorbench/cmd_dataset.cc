// floorbench dataset list | make: the bundled recipes rendered into dataset folders.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>

#include "core/types.h"
#include "sim/recipe.h"
#include "tools/floorbench/cli_options.h"
#include "tools/floorbench/commands.h"
#include "tools/floorbench/progress.h"
#include "tools/floorbench/staged_folder.h"

namespace floorbench::cli {
namespace {

namespace fs = std::filesystem;

std::uintmax_t FolderBytes(const fs::path& folder) {
  std::uintmax_t bytes = 0;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    if (entry.is_regular_file()) bytes += entry.file_size();
  }
  return bytes;
}

}  // namespace

std::string ScenesDir(const std::string& flag) {
  if (!flag.empty()) return flag;
  if (const char* env = std::getenv("FLOORBENCH_SCENES"); env != nullptr && *env != '\0') {
    return env;
  }
  return FLOORBENCH_SCENES_DIR;
}

int RunDatasetList(const DatasetArgs& args) {
  const std::string scenes = ScenesDir(args.scenes);
  for (const std::string& name : sim::ListRecipes(scenes)) {
    const sim::Recipe recipe = sim::ReadRecipe(sim::RecipePath(name, scenes));
    std::printf("%-18s %4d frames  %s\n", name.c_str(), sim::RecipeFrames(recipe),
                recipe.description.c_str());
  }
  return 0;
}

int RunDatasetMake(const DatasetArgs& args) {
  const std::string scenes = ScenesDir(args.scenes);
  const sim::Recipe recipe = sim::ReadRecipe(sim::RecipePath(args.name, scenes));
  const std::string out = args.out.empty() ? recipe.name : args.out;
  if (fs::exists(out) && !fs::is_empty(out)) {
    throw InputError(out + ": exists and is not empty (choose a new folder with --out)");
  }
  sim::MakeOptions options;
  options.scenes_dir = scenes;
  options.max_frames = args.frames;
  options.scale = args.scale;
  options.rgb = !args.no_rgb;
  try {
    options.Check();
  } catch (const OptionError& e) {  // name the flag that set the field
    throw InputError((e.key() == "scale" ? "--scale " : "--frames ") + e.problem());
  }
  StagedFolder staged(out);
  std::optional<ProgressBar> bar;
  const auto start = std::chrono::steady_clock::now();
  const sim::MakeSummary summary =
      sim::MakeDataset(recipe, options, staged.Dir(), [&](int done, int total) {
        if (!bar) bar.emplace(recipe.name, total);
        bar->Update(done);
      });
  if (bar) bar->Finish();
  staged.Commit();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%s: %d frames in %d shot%s, %.1f s, %.1f MB, in %s\n", recipe.name.c_str(),
              summary.frames, summary.shots, summary.shots == 1 ? "" : "s", seconds,
              static_cast<double>(FolderBytes(out)) / 1e6, fs::absolute(out).string().c_str());
  if (summary.ground_only) {
    std::printf("A1 reference: floorbench calibrate --depth %s --out %s\n",
                (fs::path(out) / "ground_only" / "depth" / "000000.png").string().c_str(),
                (fs::path(out) / "reference.json").string().c_str());
  }
  return 0;
}

void AddDatasetCommand(CLI::App* app, CommandRunner* runner) {
  CLI::App* cmd =
      app->add_subcommand("dataset", "Render the bundled dataset recipes (scenes/recipes)");
  cmd->require_subcommand(1);
  CLI::App* list_cmd = cmd->add_subcommand("list", "List the recipes");
  CLI::App* make_cmd = cmd->add_subcommand("make", "Render a recipe into a folder");
  DatasetArgs& list = runner->Add(list_cmd, RunDatasetList);
  list_cmd->add_option("--scenes", list.scenes,
                       "Scenes folder (default: $FLOORBENCH_SCENES, else scenes/)");
  DatasetArgs& make = runner->Add(make_cmd, RunDatasetMake);
  make_cmd->add_option("name", make.name, "Recipe name (dataset list) or recipe .json")->required();
  make_cmd->add_option("--out", make.out, "New dataset folder (default: the recipe's name)");
  AddRecipeOptions(make_cmd, &make.frames, &make.scale, &make.scenes);
  make_cmd->add_flag("--no-rgb", make.no_rgb, "Skip the RGB camera");
}

}  // namespace floorbench::cli
