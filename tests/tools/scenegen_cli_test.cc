// `floorbench scenegen` as a user runs it: the preset list, a preset and its written spec
// regenerating the same bytes, and bad input (exit code 2, one line naming the file, nothing
// written).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "sim/gltf_loader.h"
#include "sim/scenegen/scenegen.h"
#include "tests/testing/cli.h"
#include "tests/testing/temp_dir_test.h"

namespace floorbench {
namespace {
namespace fs = std::filesystem;

using test::Outcome;

class ScenegenCliTest : public test::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    fs::create_directories(dir_ / "work");
  }

  // Runs floorbench with its output captured outside the folder the tests look into.
  Outcome Floorbench(const std::string& args) const {
    return test::RunCommand(FLOORBENCH_BIN, args, dir_.string());
  }

  std::string W(const std::string& name) const { return (dir_ / "work" / name).string(); }

  static std::string Slurp(const std::string& path) { return test::Slurp(path); }

  std::vector<std::string> WorkFiles() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir_ / "work")) {
      names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  // Exit code 2, one error line naming `file` and containing `problem`.
  static void ExpectBadInput(const Outcome& run, const std::string& file,
                             const std::string& problem) {
    EXPECT_EQ(run.code, 2) << run.err;
    EXPECT_EQ(run.err.rfind("floorbench: error: ", 0), 0u) << run.err;
    EXPECT_NE(run.err.find(file), std::string::npos) << run.err;
    EXPECT_NE(run.err.find(problem), std::string::npos) << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
    EXPECT_TRUE(run.out.empty()) << run.out;
  }
};

TEST_F(ScenegenCliTest, ListNamesEveryPreset) {
  const Outcome run = Floorbench("scenegen --list");
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_EQ(std::count(run.out.begin(), run.out.end(), '\n'), 8) << run.out;
  for (const std::string& name : sim::PresetNames()) {
    EXPECT_NE(run.out.find(name + " "), std::string::npos) << name;
  }
}

TEST_F(ScenegenCliTest, PresetWritesALoadableSceneAndASpecThatRegeneratesIt) {
  Outcome run = Floorbench("scenegen --preset stairs_down --seed 3 --out " + W("stairs.glb") +
                           " --write-spec " + W("stairs.json"));
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_TRUE(run.err.empty()) << run.err;
  EXPECT_EQ(std::count(run.out.begin(), run.out.end(), '\n'), 1) << run.out;
  EXPECT_NE(run.out.find(W("stairs.glb")), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("triangles"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find(std::to_string(fs::file_size(W("stairs.glb"))) + " bytes"),
            std::string::npos)
      << run.out;
  const sim::Scene scene = sim::LoadGltfScene(W("stairs.glb"));
  EXPECT_TRUE(scene.warnings.empty());
  EXPECT_GT(scene.TriangleCount(), 0u);
  const nlohmann::json spec = nlohmann::json::parse(Slurp(W("stairs.json")));
  EXPECT_EQ(spec["name"], "stairs_down");
  run = Floorbench("scenegen --spec " + W("stairs.json") + " --seed 3 --out " + W("again.glb"));
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_EQ(Slurp(W("again.glb")), Slurp(W("stairs.glb")));
  EXPECT_EQ(WorkFiles(), (std::vector<std::string>{"again.glb", "stairs.glb", "stairs.json"}));
}

TEST_F(ScenegenCliTest, BadSpecExitsTwoWithOneLineAndWritesNothing) {
  const std::string spec = W("bad.json");
  std::ofstream(spec) << R"({"objects": [{"type": "room"}, {"type": "box", "size": [1, -2, 1]}]})";
  ExpectBadInput(Floorbench("scenegen --spec " + spec + " --out " + W("out.glb") +
                            " --write-spec " + W("out.json")),
                 spec, "objects[1].size");
  std::ofstream(spec) << R"({"objects": [{"type": "sofa"}]})";
  ExpectBadInput(Floorbench("scenegen --spec " + spec + " --out " + W("out.glb")), spec, "sofa");
  std::ofstream(spec) << R"({"objects": [{"type": "box", "yaw_deg": "north"}]})";
  ExpectBadInput(Floorbench("scenegen --spec " + spec + " --out " + W("out.glb")), spec,
                 "objects[0].yaw_deg");
  std::ofstream(spec) << R"({"objects": [)";
  ExpectBadInput(Floorbench("scenegen --spec " + spec + " --out " + W("out.glb")), spec,
                 "not valid JSON");
  EXPECT_EQ(WorkFiles(), std::vector<std::string>{"bad.json"});
}

TEST_F(ScenegenCliTest, BadArgumentsExitTwoAndWriteNothing) {
  ExpectBadInput(Floorbench("scenegen --preset nope --out " + W("out.glb")), "nope", "preset");
  ExpectBadInput(Floorbench("scenegen --spec " + W("missing.json") + " --out " + W("out.glb")),
                 W("missing.json"), "not found");
  ExpectBadInput(Floorbench("scenegen --preset ramp"), "--out", "required");
  ExpectBadInput(Floorbench("scenegen --out " + W("out.glb")), "--preset", "--spec");
  ExpectBadInput(Floorbench("scenegen --preset ramp --out " + W("out.gltf")), W("out.gltf"),
                 ".glb");
  ExpectBadInput(Floorbench("scenegen --preset ramp --out " + W("no/out.glb")), W("no/out.glb"),
                 "no such folder");
  EXPECT_TRUE(WorkFiles().empty());
}

}  // namespace
}  // namespace floorbench
