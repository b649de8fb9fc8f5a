// `floorbench eval` as a user runs it: exact counts on a hand-made dataset, the ROC's shape on a
// rendered one, unlabelled folders, and bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/analytic_scene.h"
#include "core/depth_io.h"
#include "tests/testing/cli.h"
#include "tests/testing/temp_dir_test.h"

namespace floorbench {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

class EvalCliTest : public test::CliTestBase {
 protected:
  // Exact floor frames (the plane method labels every pixel ground) with truth labels in which
  // a 20 x 10 block per frame is called obstacle: exactly 200 false positives a frame.
  std::string HandMadeDataset(int frames) const {
    const std::string root = Path("hand");
    fs::create_directories(root + "/depth");
    fs::create_directories(root + "/labels");
    for (int i = 0; i < frames; ++i) {
      CameraPose pose;
      pose.height_m = 0.6;
      pose.pitch_deg = 25 + i;
      const AnalyticFrame frame = RenderAnalytic({}, pose, KinectV1DepthIntrinsics());
      LabelImage truth = frame.labels.clone();
      truth(cv::Rect(300, 400, 20, 10)).setTo(ToByte(Label::kObstacle));
      char name[32];
      std::snprintf(name, sizeof name, "%06d.png", i);
      WriteDepthPng(frame.depth, root + "/depth/" + name);
      cv::imwrite(root + "/labels/" + name, truth);
    }
    return root;
  }

  static std::vector<std::vector<double>> ReadCsv(const std::string& path) {
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);  // header
    std::vector<std::vector<double>> rows;
    while (std::getline(in, line)) {
      std::vector<double> row;
      std::stringstream fields(line);
      // Numbers as numbers; empty cells -1, text (the status column) -2.
      for (std::string f; std::getline(fields, f, ',');) {
        char* end = nullptr;
        const double x = std::strtod(f.c_str(), &end);
        row.push_back(f.empty() ? -1 : (*end == '\0' ? x : -2));
      }
      rows.push_back(row);
    }
    return rows;
  }
};

TEST_F(EvalCliTest, ExactCountsOnAHandMadeDataset) {
  const std::string data = HandMadeDataset(3);
  const test::Outcome run =
      Floorbench("eval --dataset " + data + " --method plane --thresholds 0.02 --out " + Path("r"));
  ASSERT_EQ(run.code, 0) << run.err;
  const Json m = Json::parse(test::Slurp(Path("r/metrics.json")));
  const auto& ground = m["confusion_at_best"]["ground"];
  const auto& obstacle = m["confusion_at_best"]["obstacle"];
  EXPECT_EQ(obstacle["ground"].get<long>(), 3 * 200);  // the relabelled blocks
  EXPECT_EQ(obstacle["obstacle"].get<long>(), 0);
  EXPECT_EQ(ground["obstacle"].get<long>() + ground["drop_off"].get<long>(), 0);
  const double tp = ground["ground"].get<double>(), scored = m["best"]["scored_pixels"];
  EXPECT_EQ(tp + 600, scored);
  EXPECT_DOUBLE_EQ(m["best"]["accuracy"].get<double>(), tp / scored);
  EXPECT_DOUBLE_EQ(m["best"]["precision"].get<double>(), tp / (tp + 600));
  EXPECT_DOUBLE_EQ(m["best"]["recall"].get<double>(), 1.0);
  const auto rows = ReadCsv(Path("r/per_frame.csv"));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[1][0], 1);  // frame stem
  EXPECT_EQ(ReadCsv(Path("r/roc.csv")).size(), 1u);
}

TEST_F(EvalCliTest, RocOfARenderedDatasetRisesWithTheThreshold) {
  ASSERT_EQ(
      Floorbench("dataset make dataset1 --frames 4 --scale 0.5 --no-rgb --out " + Path("d")).code,
      0);
  // A1's reference comes from the dataset's ground_only frame.
  const test::Outcome run = Floorbench(
      "eval --dataset " + Path("d") + " --method a1 --thresholds 0.01:0.2:0.01 --out " + Path("r"));
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.out.find("AUC"), std::string::npos);
  const auto roc = ReadCsv(Path("r/roc.csv"));
  ASSERT_EQ(roc.size(), 20u);
  for (std::size_t i = 1; i < roc.size(); ++i) {
    EXPECT_GE(roc[i][1], roc[i - 1][1]) << "TPR at " << roc[i][0];  // a wider band: more ground
    EXPECT_GE(roc[i][2], roc[i - 1][2]) << "FPR at " << roc[i][0];
  }
  const Json m = Json::parse(test::Slurp(Path("r/metrics.json")));
  EXPECT_GT(m["auc"].get<double>(), 0.9);
  EXPECT_GT(m["best"]["accuracy"].get<double>(), 0.95);
  EXPECT_EQ(m["frames"].get<int>(), 4);
  EXPECT_TRUE(m["rejection"].contains("unreliable_flag"));
}

TEST_F(EvalCliTest, UnlabelledFoldersGiveFitStatisticsOnly) {
  const std::string data = HandMadeDataset(2);
  fs::remove_all(data + "/labels");
  const test::Outcome run =
      Floorbench("eval --dataset " + data + "/depth --method a2 --out " + Path("r"));
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.out.find("no labels"), std::string::npos);
  const Json m = Json::parse(test::Slurp(Path("r/metrics.json")));
  EXPECT_FALSE(m["labelled"].get<bool>());
  EXPECT_FALSE(fs::exists(Path("r/roc.csv")));
  EXPECT_EQ(ReadCsv(Path("r/per_frame.csv")).size(), 2u);
}

// A wall-only frame: every detector gives up there, and that must cost it, not vanish.
TEST_F(EvalCliTest, FailedFramesCountAgainstTheDetector) {
  const std::string data = HandMadeDataset(1);
  DepthImage wall(480, 640, 1.5f);
  WriteDepthPng(wall, data + "/depth/000001.png");
  cv::imwrite(data + "/labels/000001.png", LabelImage(480, 640, ToByte(Label::kObstacle)));
  const test::Outcome run =
      Floorbench("eval --dataset " + data + " --method plane --thresholds 0.02 --out " + Path("r"));
  ASSERT_EQ(run.code, 0) << run.err;
  const Json m = Json::parse(test::Slurp(Path("r/metrics.json")));
  EXPECT_EQ(m["failed_frames"].get<int>(), 1);
  // The wall's pixels are scored (as "no ground": true negatives here), not dropped.
  EXPECT_EQ(m["confusion_at_best"]["obstacle"]["obstacle"].get<long>(), 640 * 480);
  EXPECT_EQ(m["best"]["scored_pixels"].get<long>(),
            m["confusion_at_best"]["ground"]["ground"].get<long>() + 200 + 640 * 480);
}

TEST_F(EvalCliTest, ErrorsInsideTheParallelLoopStillPrintTheirLine) {
  const std::string data = HandMadeDataset(4);
  cv::imwrite(data + "/labels/000002.png", LabelImage(240, 320, ToByte(Label::kGround)));
  for (int i = 0; i < 3; ++i) {  // a race shows only sometimes
    ExpectBadInput(Floorbench("eval --dataset " + data + " --method plane --out " +
                              Path("r" + std::to_string(i))),
                   "000002.png: size differs");
  }
}

TEST_F(EvalCliTest, BadInputs) {
  const std::string data = HandMadeDataset(2);
  ExpectBadInput(Floorbench("eval --dataset " + data + " --method a1 --out " + Path("a")),
                 "ground_only");
  ExpectBadInput(Floorbench("eval --dataset " + data +
                            " --method a2 --thresholds 0.1:0.05:0.01 "
                            "--out " +
                            Path("b")),
                 "--thresholds");
  fs::remove(data + "/labels/000001.png");
  ExpectBadInput(Floorbench("eval --dataset " + data + " --method a2 --out " + Path("c")),
                 "000001.png");
  ExpectBadInput(
      Floorbench("eval --dataset " + Path("nowhere") + " --method a2 --out " + Path("d")),
      "nowhere");
  for (const char* out : {"a", "b", "c", "d"}) EXPECT_FALSE(fs::exists(Path(out))) << out;
}

// The whole experiment on a sliver of each dataset: evaluations, figures, report.md, index.html.
TEST_F(EvalCliTest, ExperimentPaperWritesItsReport) {
  const test::Outcome run =
      Floorbench("experiment paper --frames 1 --scale 0.25 --out " + Path("paper"));
  ASSERT_EQ(run.code, 0) << run.err;
  for (const char* file :
       {"report.md", "index.html", "experiment.json", "fig2a_roc_dataset2.png",
        "fig2b_accuracy_dataset2.png", "fig2c_a2_per_frame_dataset2.png", "roll_a2_a3_dataset3.png",
        "fig3_dataset4_overlays.jpg", "eval/dataset3_a3/metrics.json"}) {
    EXPECT_TRUE(fs::exists(Path("paper/") + file)) << file;
  }
  EXPECT_FALSE(fs::exists(Path("paper/eval/dataset4_a1")));  // no single reference for dataset 4
  const std::string report = test::Slurp(Path("paper/report.md"));
  for (const char* claim : {"A2 is better than V-disparity", "V-disparity is better than A1",
                            "A3's roll compensation beats A2"}) {
    EXPECT_NE(report.find(claim), std::string::npos) << claim;
  }
  EXPECT_NE(report.find("| dataset3 | A3"), std::string::npos);
  // A second run reuses the rendered datasets.
  const test::Outcome again =
      Floorbench("experiment paper --frames 1 --scale 0.25 --out " + Path("paper"));
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.out.find("reusing"), std::string::npos);
  fs::create_directories(Path("other"));
  WriteText("other/x.txt", "mine");
  ExpectBadInput(Floorbench("experiment paper --out " + Path("other")), "other");
}

// Interrupted, resumed with other settings, in a folder whose name has a space.
TEST_F(EvalCliTest, ExperimentResumesAndRefusesForeignData) {
  const std::string out = "'" + Path("my paper") + "'";
  ASSERT_EQ(Floorbench("experiment paper --frames 1 --scale 0.25 --out " + out).code, 0);
  // What a kill leaves: experiment.json still says incomplete.
  WriteText("my paper/experiment.json", R"({"experiment": "paper", "complete": false})");
  const test::Outcome again = Floorbench("experiment paper --frames 2 --scale 0.25 --out " + out);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.out.find("re-rendering"), std::string::npos) << again.out;  // other --frames
  EXPECT_NE(again.out.find("reusing"), std::string::npos) << again.out;       // dataset 4
  EXPECT_TRUE(Json::parse(test::Slurp(Path("my paper/experiment.json")))["complete"].get<bool>());
  const Json seq = Json::parse(test::Slurp(Path("my paper/data/dataset1/sequence.json")));
  EXPECT_EQ(seq["frames"].size(), 2u);
  fs::create_directories(Path("mine/dataset1"));
  WriteText("mine/dataset1/notes.txt", "keep me");
  ExpectBadInput(Floorbench("experiment paper --frames 1 --scale 0.25 --data " + Path("mine") +
                            " --out " + Path("p2")),
                 "not a floorbench dataset");
  EXPECT_TRUE(fs::exists(Path("mine/dataset1/notes.txt")));
}

}  // namespace
}  // namespace floorbench
