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
#include "tools/floorbench/recipes.h"

namespace floorbench::cli {
namespace {

namespace fs = std::filesystem;

struct DatasetArgs {
  std::string name, out, scenes;
  int frames = 0;      // > 0: at most this many frames per shot
  double scale = 1.0;  // image size factor
  bool no_rgb = false;
};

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
  const RecipeDataset made =
      MakeRecipeDataset({args.name, args.out, args.scenes, args.frames, args.scale, !args.no_rgb});
  if (made.summary.ground_only) {
    const fs::path out(made.folder);
    std::printf("A1 reference: floorbench calibrate --depth %s --out %s\n",
                (out / "ground_only" / "depth" / "000000.png").string().c_str(),
                (out / "reference.json").string().c_str());
  }
  return 0;
}

}  // namespace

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
