// Rendering a recipe into a dataset folder: what `dataset make` and `experiment` share.
#pragma once

#include <string>

#include "sim/recipe.h"

namespace floorbench::cli {

struct RecipeRequest {
  std::string name;    // a bundled recipe's name or a recipe .json
  std::string out;     // new or empty folder; "" = the recipe's name
  std::string scenes;  // --scenes ("" = $FLOORBENCH_SCENES, else the source tree's scenes/)
  int frames = 0;      // > 0: at most this many frames per shot
  double scale = 1.0;  // image size factor
  bool rgb = true;
};

struct RecipeDataset {
  sim::MakeSummary summary;
  std::string folder;  // where it was written
};

// Renders the recipe into `out`, which appears whole or not at all, with a progress bar on a
// terminal and one summary line. Throws InputError for a bad recipe, folder or value.
RecipeDataset MakeRecipeDataset(const RecipeRequest& request);

// The scenes folder: --scenes, else $FLOORBENCH_SCENES, else the source tree's scenes/.
std::string ScenesDir(const std::string& flag);

// What experiments do: reuses request.out when it holds this recipe rendered with these frames
// and scale, re-renders it when made with others, and refuses a folder that is not a dataset.
void MakeRecipeIfMissing(const RecipeRequest& request);

// One shell word, whatever the text holds; and the python3 that draws reports.
std::string Quoted(const std::string& text);
std::string Python();

}  // namespace floorbench::cli
