// `floorbench dataset list | make` and `floorbench preview` as a user runs them: every bundled
// recipe renders (two frames a shot, 160x120), frames and shots add up, the A1 reference frame
// is there when the recipe asks, and bad recipes fail with one line and leave nothing behind.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "sim/recipe.h"
#include "tests/testing/cli.h"
#include "tests/testing/temp_dir_test.h"

namespace floorbench {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
const std::string kScenes = FLOORBENCH_SCENES_DIR;

using DatasetCliTest = test::CliTestBase;

TEST_F(DatasetCliTest, ListsEveryRecipe) {
  const test::Outcome run = Floorbench("dataset list");
  ASSERT_EQ(run.code, 0) << run.err;
  for (const char* name : {"dataset1", "dataset2", "dataset3", "dataset4", "mono_drive",
                           "mono_checkerboard", "mono_virtual_plane", "mono_turns"}) {
    EXPECT_NE(run.out.find(name), std::string::npos) << name;
  }
}

TEST_F(DatasetCliTest, EveryRecipeRendersSmall) {
  for (const std::string& name : sim::ListRecipes(kScenes)) {
    SCOPED_TRACE(name);
    const sim::Recipe recipe = sim::ReadRecipe(sim::RecipePath(name, kScenes));
    const std::string out = Path(name);
    const test::Outcome run =
        Floorbench("dataset make " + name + " --frames 2 --scale 0.25 --out " + out);
    ASSERT_EQ(run.code, 0) << run.err;
    const Json sequence = Json::parse(test::Slurp(out + "/sequence.json"));
    std::size_t expected = 0;
    for (const sim::RecipeShot& shot : recipe.shots) {
      const int own = shot.frames > 0
                          ? shot.frames
                          : std::max<int>(1, static_cast<int>(shot.trajectory.robot.size()));
      expected += static_cast<std::size_t>(std::min(own, 2));
    }
    ASSERT_EQ(sequence["frames"].size(), expected);
    EXPECT_EQ(sequence["shots"].size(), recipe.shots.size());
    const std::size_t last = expected - 1;
    EXPECT_EQ(sequence["frames"][last]["shot"].get<std::size_t>(), recipe.shots.size() - 1);
    char frame[32];
    std::snprintf(frame, sizeof frame, "%06zu.png", last);
    const cv::Mat depth = cv::imread(out + "/depth/" + frame, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(depth.type(), CV_16UC1);
    EXPECT_EQ(depth.cols, 160);
    EXPECT_EQ(depth.rows, 120);
    EXPECT_EQ(cv::imread(out + "/rgb/" + frame).cols, 160);
    const cv::Mat labels = cv::imread(out + "/labels/" + frame, cv::IMREAD_UNCHANGED);
    EXPECT_GT(cv::countNonZero(labels == 1), 0) << "no ground in view";
    EXPECT_EQ(fs::exists(out + "/ground_only/depth/000000.png"), recipe.ground_only);
  }
}

TEST_F(DatasetCliTest, GroundOnlyFrameCalibratesA1AtTheRecipesRig) {
  const std::string out = Path("d1");
  ASSERT_EQ(Floorbench("dataset make dataset1 --frames 1 --no-rgb --out " + out).code, 0);
  const Json ground = Json::parse(test::Slurp(out + "/ground_only/sequence.json"));
  const Json data = Json::parse(test::Slurp(out + "/sequence.json"));
  EXPECT_EQ(ground["rig"], data["rig"]);
  EXPECT_FALSE(fs::exists(out + "/rgb"));
  const cv::Mat labels = cv::imread(out + "/ground_only/labels/000000.png", cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::countNonZero(labels > 1), 0);  // floor, and sky above the horizon
  EXPECT_GT(cv::countNonZero(labels == 1), 0.85 * labels.total());
  // The reference frame has noise of its own, not frame 0's: compare floor pixels both read.
  const cv::Mat a = cv::imread(out + "/depth/000000.png", cv::IMREAD_UNCHANGED);
  const cv::Mat b = cv::imread(out + "/ground_only/depth/000000.png", cv::IMREAD_UNCHANGED);
  const cv::Mat frame_labels = cv::imread(out + "/labels/000000.png", cv::IMREAD_UNCHANGED);
  const cv::Mat both = (a > 0) & (b > 0) & (frame_labels == 1);
  ASSERT_GT(cv::countNonZero(both), 10000);
  EXPECT_LT(cv::countNonZero((a == b) & both), 0.9 * cv::countNonZero(both));
  const test::Outcome run = Floorbench("calibrate --depth " + out +
                                       "/ground_only/depth/000000.png --out " + Path("ref.json"));
  EXPECT_EQ(run.code, 0) << run.err;
}

TEST_F(DatasetCliTest, BadRecipesFailWithOneLineAndWriteNothing) {
  ExpectBadInput(Floorbench("dataset make no_such_recipe --out " + Path("a")), "no_such_recipe");
  EXPECT_FALSE(fs::exists(Path("a")));
  WriteText("typo.json", R"({"shots": [{"scene": "office", "frame": 3}]})");
  ExpectBadInput(Floorbench("dataset make " + Path("typo.json") + " --out " + Path("b")), "frame");
  EXPECT_FALSE(fs::exists(Path("b")));
  WriteText("missing.json", R"({"shots": [{"scene": "no_such_scene"}]})");
  ExpectBadInput(Floorbench("dataset make " + Path("missing.json") + " --scenes " + kScenes +
                            " --out " + Path("c")),
                 "no_such_scene");
  EXPECT_FALSE(fs::exists(Path("c")));
  WriteText("rig.json", R"({"shots": [{"scene": "office", "rig": {"height_m": -1}}]})");
  ExpectBadInput(Floorbench("dataset make " + Path("rig.json") + " --out " + Path("d")),
                 "height_m");
  ExpectBadInput(Floorbench("dataset make dataset4 --scale 0 --out " + Path("e")), "--scale");
  fs::create_directories(Path("full"));
  WriteText("full/x", "x");
  ExpectBadInput(Floorbench("dataset make dataset4 --out " + Path("full")), "not empty");
  ExpectBadInput(Floorbench("dataset list --scenes " + Path("nowhere")), "nowhere");
}

TEST_F(DatasetCliTest, PreviewDrawsThreePanels) {
  const test::Outcome run = Floorbench("preview --scene " + kScenes +
                                       "/stairs_down.glb --pitch 25 --out " + Path("p.png"));
  ASSERT_EQ(run.code, 0) << run.err;
  const cv::Mat picture = cv::imread(Path("p.png"));
  EXPECT_EQ(picture.cols, 3 * 640);
  EXPECT_GT(picture.rows, 480);
  ExpectBadInput(Floorbench("preview --scene " + Path("none.glb") + " --out " + Path("q.png")),
                 "none.glb");
  EXPECT_FALSE(fs::exists(Path("q.png")));
}

}  // namespace
}  // namespace floorbench
