// The scenes shipped in scenes/: each is its preset, regenerates byte for byte from the spec
// beside it, loads cleanly, has a preview and a README entry, and the folder stays small.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "sim/gltf_loader.h"
#include "sim/scenegen/scenegen.h"
#include "tests/testing/cli.h"

namespace floorbench::sim {
namespace {

namespace fs = std::filesystem;
const fs::path kScenes = FLOORBENCH_SCENES_DIR;

TEST(BundledScenes, EveryPresetIsBundledAndRegeneratesFromItsSpec) {
  const std::string readme = test::Slurp((kScenes / "README.md").string());
  for (const std::string& name : PresetNames()) {
    SCOPED_TRACE(name);
    const fs::path glb = kScenes / (name + ".glb"), spec = kScenes / (name + ".json");
    ASSERT_TRUE(fs::is_regular_file(glb));
    ASSERT_TRUE(fs::is_regular_file(spec));
    // The committed spec is the tested preset, and the committed scene is that spec at seed 1.
    EXPECT_EQ(nlohmann::json::parse(test::Slurp(spec.string())), SpecToJson(PresetSpec(name)));
    const std::string generated = GenerateGlb(ReadSceneSpec(spec.string()), 1);
    EXPECT_TRUE(generated == test::Slurp(glb.string())) << "run: bash scenes/regenerate.sh";
    const Scene scene = LoadGltfScene(glb.string());
    EXPECT_TRUE(scene.warnings.empty());
    EXPECT_TRUE(scene.labelled);
    EXPECT_FALSE(scene.textures.empty());
    std::size_t ground = 0;
    for (const Mesh& mesh : scene.meshes) {
      for (Label label : mesh.labels) ground += label == Label::kGround;
    }
    EXPECT_GT(ground, 0u);
    EXPECT_TRUE(fs::is_regular_file(kScenes / "previews" / (name + ".jpg")));
    EXPECT_NE(readme.find("previews/" + name + ".jpg"), std::string::npos);
  }
}

TEST(BundledScenes, TheFolderStaysUnderTwentyMegabytes) {
  std::uintmax_t bytes = 0;
  for (const auto& entry : fs::recursive_directory_iterator(kScenes)) {
    if (entry.is_regular_file()) bytes += entry.file_size();
  }
  EXPECT_LT(bytes, 20u << 20);
}

}  // namespace
}  // namespace floorbench::sim
