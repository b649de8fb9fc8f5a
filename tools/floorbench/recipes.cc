#include "tools/floorbench/recipes.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>

#include "core/camera.h"
#include "core/sequence.h"
#include "core/types.h"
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

RecipeDataset MakeRecipeDataset(const RecipeRequest& request) {
  const std::string scenes = ScenesDir(request.scenes);
  const sim::Recipe recipe = sim::ReadRecipe(sim::RecipePath(request.name, scenes));
  const std::string out = request.out.empty() ? recipe.name : request.out;
  if (fs::exists(out) && !fs::is_empty(out)) {
    throw InputError(out + ": exists and is not empty (choose a new folder with --out)");
  }
  sim::MakeOptions options;
  options.scenes_dir = scenes;
  options.max_frames = request.frames;
  options.scale = request.scale;
  options.rgb = request.rgb;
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
  return {summary, out};
}

namespace {

// What a dataset folder holds: nothing, a complete dataset made with these settings, one made
// with others, or something that is not ours.
enum class Found { kNothing, kMatching, kStale, kForeign };

Found Inspect(const RecipeRequest& args) {
  const std::string& name = args.name;
  const fs::path folder(args.out);
  if (!fs::exists(folder) || (fs::is_directory(folder) && fs::is_empty(folder))) {
    return Found::kNothing;
  }
  const fs::path file = folder / "sequence.json";
  if (!fs::is_regular_file(file)) return Found::kForeign;
  Sequence sequence;
  try {
    sequence = ReadSequence(file.string());
  } catch (const InputError&) {  // not a sequence.json of this format
    return Found::kForeign;
  }
  // The frame count and image width the recipe gives under these --frames and --scale.
  const sim::Recipe recipe = sim::ReadRecipe(sim::RecipePath(name, ScenesDir(args.scenes)));
  const auto frames = static_cast<std::size_t>(sim::RecipeFrames(recipe, args.frames));
  const int width = ScaledIntrinsics(KinectV1DepthIntrinsics(), args.scale).width;
  const bool same = sequence.frames.size() == frames && sequence.depth_camera.width == width;
  return same ? Found::kMatching : Found::kStale;
}

}  // namespace

void MakeRecipeIfMissing(const RecipeRequest& args) {
  const fs::path folder(args.out);
  switch (Inspect(args)) {
    case Found::kMatching:
      std::printf("reusing %s\n", folder.string().c_str());
      return;
    case Found::kForeign:
      throw InputError(folder.string() +
                       ": exists and is not a floorbench dataset (move it, or "
                       "give --data another folder)");
    case Found::kStale:
      std::printf("re-rendering %s (made with other --frames or --scale)\n",
                  folder.string().c_str());
      fs::remove_all(folder);
      break;
    case Found::kNothing:
      if (fs::exists(folder)) fs::remove(folder);
      break;
  }
  MakeRecipeDataset(args);
}

std::string Python() { return fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3"; }

std::string Quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace floorbench::cli
