// `floorbench eval` as a user runs it: exact counts on a hand-made dataset, the ROC's shape on a
// rendered one, the run at the method's own band, the split-half choice, the grid-edge flag,
// unlabelled folders, bad input, and `experiment paper` with the paper's variants.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/analytic_scene.h"
#include "core/depth_io.h"
#include "core/metrics.h"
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

  // A rendered dataset small enough for many evaluations: office frames at quarter size.
  std::string Rendered(const std::string& name, int frames) const {
    const test::Outcome make =
        Floorbench("dataset make dataset2 --frames " + std::to_string(frames) +
                   " --scale 0.25 --no-rgb --out " + Path(name));
    EXPECT_EQ(make.code, 0) << make.err;
    return Path(name);
  }

  // The frames of `data` whose index has the given parity, as a dataset of their own.
  std::string Subset(const std::string& data, int parity, const std::string& name) const {
    const std::string root = Path(name);
    fs::create_directories(root + "/depth");
    fs::create_directories(root + "/labels");
    fs::copy_file(data + "/sequence.json", root + "/sequence.json");  // the intrinsics
    const std::vector<std::string> frames = ListDepthFrames(data + "/depth");
    for (std::size_t i = static_cast<std::size_t>(parity); i < frames.size(); i += 2) {
      const std::string file = fs::path(frames[i]).filename().string();
      fs::copy_file(frames[i], root + "/depth/" + file);
      fs::copy_file(data + "/labels/" + file, root + "/labels/" + file);
    }
    return root;
  }

  Json Metrics(const std::string& report) const {
    return Json::parse(test::Slurp(Path(report + "/metrics.json")));
  }

  // A grid as a --thresholds list that parses back to the same doubles.
  static std::string GridText(const std::vector<double>& grid) {
    std::string text;
    for (double t : grid) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.17g", t);
      text += (text.empty() ? "" : ",") + std::string(buf);
    }
    return text;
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

// One detector run per frame scores the whole grid: every method on every recipe dataset gives
// what running it at each threshold gives, in every file but the timings, at a fraction of the
// runs.
TEST_F(EvalCliTest, OnePassEqualsRunningEveryThreshold) {
  for (const char* recipe : {"dataset1", "dataset3", "dataset4", "dataset2_both"}) {
    const std::string data = Path(recipe);
    ASSERT_EQ(Floorbench(std::string("dataset make ") + recipe +
                         " --frames 1 --scale 0.25 --no-rgb --out " + data)
                  .code,
              0);
    for (const char* method : {"a1", "a2", "a3", "vdisp", "plane"}) {
      if (std::string(recipe) == "dataset4" && std::string(method) == "a1") continue;
      SCOPED_TRACE(std::string(recipe) + " " + method);
      const std::string one = std::string(recipe) + "_" + method + "_one";
      const std::string each = std::string(recipe) + "_" + method + "_each";
      const std::string common = "eval --dataset " + data + " --method " + method + " --out ";
      ASSERT_EQ(Floorbench(common + Path(one)).code, 0);
      ASSERT_EQ(Floorbench(common + Path(each) + " --per-threshold").code, 0);
      EXPECT_EQ(test::Slurp(Path(one + "/roc.csv")), test::Slurp(Path(each + "/roc.csv")));
      const auto frames_one = ReadCsv(Path(one + "/per_frame.csv"));
      const auto frames_each = ReadCsv(Path(each + "/per_frame.csv"));
      ASSERT_EQ(frames_one.size(), frames_each.size());
      for (std::size_t f = 0; f < frames_one.size(); ++f) {
        // Every column but the last, the milliseconds.
        const std::vector<double> a(frames_one[f].begin(), frames_one[f].end() - 1);
        const std::vector<double> b(frames_each[f].begin(), frames_each[f].end() - 1);
        EXPECT_EQ(a, b) << "frame " << f;
      }
      Json a = Metrics(one), b = Metrics(each);
      const int grid = static_cast<int>(ReadCsv(Path(one + "/roc.csv")).size());
      const int frames = a["frames"].get<int>();
      EXPECT_EQ(a["detector_runs"].get<int>(), frames * 2);  // the first threshold, the options
      EXPECT_EQ(b["detector_runs"].get<int>(), frames * (grid + 1));
      for (Json* m : {&a, &b}) {
        for (const char* timing : {"median_ms", "detector_runs"}) m->erase(timing);
        (*m)["at_options"].erase("median_ms");
      }
      EXPECT_EQ(a, b);
    }
  }
}

// The run at the configured options is the run a grid of that one constant makes.
TEST_F(EvalCliTest, AtOptionsEqualsTheGridEntryAtItsConstant) {
  const std::string data = Rendered("d", 4);
  const std::string set = " --set threshold.mode=constant --set threshold.constant=0.05";
  ASSERT_EQ(Floorbench("eval --dataset " + data + " --method a2" + set +
                       " --thresholds 0.02,0.05,0.08 --out " + Path("grid"))
                .code,
            0);
  ASSERT_EQ(
      Floorbench("eval --dataset " + data + " --method a2 --thresholds 0.05 --out " + Path("one"))
          .code,
      0);
  const Json grid = Metrics("grid"), one = Metrics("one");
  const Json& at = grid["at_options"];
  EXPECT_EQ(at["threshold_mode"], "constant");
  EXPECT_EQ(at["threshold"].get<double>(), 0.05);
  EXPECT_EQ(at["options"]["threshold"]["constant"].get<double>(), 0.05);
  for (const char* key : {"accuracy", "precision", "recall", "f1", "iou", "scored_pixels"}) {
    EXPECT_EQ(at["pooled"][key], one["best"][key]) << key;
  }
  EXPECT_EQ(at["mean_per_frame"]["accuracy"], one["best"]["mean_frame_accuracy"]);
  // And the grid's own entry at 0.05 (roc.csv keeps 9 digits).
  const auto roc = ReadCsv(Path("grid/roc.csv"));
  ASSERT_EQ(roc.size(), 3u);
  EXPECT_NEAR(roc[1][3], at["pooled"]["accuracy"].get<double>(), 1e-8);
  EXPECT_NEAR(roc[1][8], at["pooled"]["iou"].get<double>(), 1e-8);
}

// The plane's default band (sensor-aware or self-calibrated, never a constant the grid holds):
// at_options is what segment labels with the default options, scored here pixel by pixel.
TEST_F(EvalCliTest, AtOptionsIsTheDefaultBandAsSegmentRunsIt) {
  const std::string data = Rendered("d", 3);
  const test::Outcome eval =
      Floorbench("eval --dataset " + data + " --method plane --out " + Path("r"));
  ASSERT_EQ(eval.code, 0) << eval.err;
  const Json sequence = Json::parse(test::Slurp(data + "/sequence.json"));
  const std::string k = WriteText("k.json", sequence["depth_camera"].dump());
  const test::Outcome segment =
      Floorbench("segment --method plane --depth " + data + "/depth --intrinsics " + k +
                 " --labels " + Path("labels"));
  ASSERT_EQ(segment.code, 0) << segment.err;
  const Json defaults = Json::parse(segment.out.substr(0, segment.out.find('\n')))["options"];
  LabelScore pooled;
  for (const std::string& frame : ListDepthFrames(data + "/depth")) {
    const std::string file = fs::path(frame).filename().string();
    const LabelScore s =
        ScoreLabels(ReadLabels(Path("labels/" + file)), ReadLabels(data + "/labels/" + file));
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) pooled.confusion[a][b] += s.confusion[a][b];
    }
    pooled.scored += s.scored;
  }
  const Json at = Metrics("r")["at_options"];
  EXPECT_EQ(at["options"], defaults);
  const std::string mode = defaults["threshold"]["mode"];
  EXPECT_EQ(at["threshold_mode"], mode);
  EXPECT_NE(mode, "constant");  // else the grid would hold it: see the test above
  EXPECT_TRUE(at["threshold"].is_null());
  EXPECT_NE(eval.out.find("at options (" + mode + ")"), std::string::npos) << eval.out;
  EXPECT_EQ(at["pooled"]["scored_pixels"].get<long>(), pooled.scored);
  EXPECT_DOUBLE_EQ(at["pooled"]["accuracy"].get<double>(), pooled.Accuracy());
  EXPECT_DOUBLE_EQ(at["pooled"]["f1"].get<double>(), pooled.F1());
}

// The split half's threshold is the best of the even frames alone, and its score is the odd
// frames' at that threshold: each half evaluated as a dataset of its own must agree.
TEST_F(EvalCliTest, SplitHalfChoosesOnTheEvenFramesAndReportsOnTheOdd) {
  const std::string data = Rendered("d", 6);
  const std::string grid = " --thresholds 0.01:0.3:0.01";
  ASSERT_EQ(
      Floorbench("eval --dataset " + data + " --method a2" + grid + " --out " + Path("all")).code,
      0);
  const Json split = Metrics("all")["split_half"];
  ASSERT_TRUE(split.is_object());
  EXPECT_EQ(split["choosing_frames"].get<int>(), 3);
  EXPECT_EQ(split["reporting_frames"].get<int>(), 3);
  ASSERT_EQ(Floorbench("eval --dataset " + Subset(data, 0, "even") + " --method a2" + grid +
                       " --out " + Path("on_even"))
                .code,
            0);
  const Json even = Metrics("on_even");
  EXPECT_EQ(split["threshold"], even["best_threshold"]);
  EXPECT_EQ(split["choosing"]["accuracy"], even["best"]["accuracy"]);
  const std::string odd = Subset(data, 1, "odd");
  ASSERT_EQ(Floorbench("eval --dataset " + odd + " --method a2 --thresholds " +
                       GridText({split["threshold"].get<double>()}) + " --out " + Path("on_odd"))
                .code,
            0);
  const Json at_chosen = Metrics("on_odd");
  for (const char* key : {"accuracy", "precision", "recall", "f1", "iou", "scored_pixels"}) {
    EXPECT_EQ(split["reporting"][key], at_chosen["best"][key]) << key;
  }
  ASSERT_EQ(
      Floorbench("eval --dataset " + odd + " --method a2" + grid + " --out " + Path("odd_best"))
          .code,
      0);
  const Json odd_best = Metrics("odd_best");
  EXPECT_EQ(split["reporting_own_best"]["threshold"], odd_best["best_threshold"]);
  EXPECT_GE(odd_best["best"]["accuracy"].get<double>(),
            split["reporting"]["accuracy"].get<double>());
}

// A grid cut to exclude the best threshold: its best is at its edge, flagged and warned. Each
// threshold's run is independent of the grid, so the full grid's accuracies tell where the cut
// grid's best lies: cut at a running maximum below the best, and at one above it.
TEST_F(EvalCliTest, ABestThresholdAtTheGridsEdgeIsFlagged) {
  const std::string data = Rendered("d", 2);
  const test::Outcome full =
      Floorbench("eval --dataset " + data + " --method plane --thresholds 0.005:0.1:0.005 --out " +
                 Path("full"));
  ASSERT_EQ(full.code, 0) << full.err;
  const Json m = Metrics("full");
  ASSERT_FALSE(m["best_at_grid_edge"].get<bool>()) << m["best_threshold"];  // an inner optimum
  EXPECT_EQ(full.out.find("warning"), std::string::npos) << full.out;
  const std::vector<double> grid = m["thresholds"].get<std::vector<double>>();
  const auto roc = ReadCsv(Path("full/roc.csv"));
  ASSERT_EQ(roc.size(), grid.size());
  const auto best = static_cast<std::size_t>(
      std::find(grid.begin(), grid.end(), m["best_threshold"].get<double>()) - grid.begin());
  ASSERT_LT(best, grid.size());
  // Below: the last index before the best whose accuracy beats every earlier one.
  std::size_t low = 0;
  for (std::size_t i = 1; i < best; ++i) {
    if (std::all_of(roc.begin(), roc.begin() + static_cast<long>(i),
                    [&](const auto& r) { return roc[i][3] > r[3]; })) {
      low = i;
    }
  }
  // Above: the first index after the best whose accuracy beats every later one.
  std::size_t high = grid.size() - 1;
  for (std::size_t i = grid.size() - 1; i > best; --i) {
    if (std::all_of(roc.begin() + static_cast<long>(i) + 1, roc.end(),
                    [&](const auto& r) { return roc[i][3] > r[3]; })) {
      high = i;
    }
  }
  const std::vector<double> below(grid.begin(), grid.begin() + static_cast<long>(low) + 1),
      above(grid.begin() + static_cast<long>(high), grid.end());
  ASSERT_GE(below.size(), 2u);
  ASSERT_GE(above.size(), 2u);
  const test::Outcome cut = Floorbench("eval --dataset " + data + " --method plane --thresholds " +
                                       GridText(below) + " --out " + Path("below"));
  ASSERT_EQ(cut.code, 0) << cut.err;
  EXPECT_TRUE(Metrics("below")["best_at_grid_edge"].get<bool>());
  EXPECT_EQ(Metrics("below")["best_threshold"].get<double>(), below.back());
  EXPECT_NE(cut.out.find("warning: the best threshold"), std::string::npos) << cut.out;
  EXPECT_NE(cut.out.find("largest"), std::string::npos) << cut.out;
  const test::Outcome up = Floorbench("eval --dataset " + data + " --method plane --thresholds " +
                                      GridText(above) + " --out " + Path("above"));
  ASSERT_EQ(up.code, 0) << up.err;
  EXPECT_TRUE(Metrics("above")["best_at_grid_edge"].get<bool>());
  EXPECT_EQ(Metrics("above")["best_threshold"].get<double>(), above.front());
  EXPECT_NE(up.out.find("smallest"), std::string::npos) << up.out;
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
// One run, in a folder whose name has a space; then interrupted and resumed with other settings
// (a whole experiment is the suite's longest command: it runs twice, not four times).
TEST_F(EvalCliTest, ExperimentPaperWritesItsReportAndResumes) {
  const std::string out = "'" + Path("my paper") + "'";
  const test::Outcome run = Floorbench("experiment paper --frames 1 --scale 0.25 --out " + out);
  ASSERT_EQ(run.code, 0) << run.err;
  for (const char* file :
       {"report.md", "index.html", "experiment.json", "fig2a_roc_dataset2.png",
        "fig2b_accuracy_dataset2.png", "fig2c_a2_per_frame_dataset2.png", "roll_a2_a3_dataset3.png",
        "fig3_dataset4_overlays.jpg", "eval/dataset3_a3/metrics.json"}) {
    EXPECT_TRUE(fs::exists(Path("my paper/") + file)) << file;
  }
  EXPECT_FALSE(fs::exists(Path("my paper/eval/dataset4_a1")));  // no single reference for dataset 4
  const std::string report = test::Slurp(Path("my paper/report.md"));
  for (const char* claim : {"A2 is better than V-disparity", "V-disparity is better than A1",
                            "A3's roll compensation beats A2"}) {
    EXPECT_NE(report.find(claim), std::string::npos) << claim;
  }
  EXPECT_NE(report.find("| dataset3 | A3"), std::string::npos);
  // Every claim twice: the paper's methods as published, and floorbench's versions.
  EXPECT_NE(report.find("as published: A2 (paper) vs V-disparity (paper)"), std::string::npos);
  EXPECT_NE(report.find("floorbench: A2 vs V-disparity"), std::string::npos);
  EXPECT_NE(report.find("What each effect costs each method"), std::string::npos);
  EXPECT_NE(report.find("at default band"), std::string::npos);
  const Json experiment = Json::parse(test::Slurp(Path("my paper/experiment.json")));
  std::map<std::string, Json> runs;
  for (const Json& r : experiment["runs"]) runs[r["report"].get<std::string>()] = r;
  // The paper's variants run with the options the paper used, on the same datasets as ours.
  for (const char* dataset : {"dataset1", "dataset2", "dataset3", "dataset4"}) {
    SCOPED_TRACE(dataset);
    for (const char* method : {"a2", "a3"}) {
      const std::string ours = std::string("eval/") + dataset + "_" + method;
      ASSERT_EQ(runs.count(ours + "_paper"), 1u) << ours;
      const Json& paper = runs[ours + "_paper"];
      EXPECT_EQ(paper["variant"], "paper");
      EXPECT_EQ(paper["method"], method);
      EXPECT_FALSE(paper["options"]["refit_on_ground"].get<bool>());
      EXPECT_EQ(paper["options"]["fit"]["loss_scale_m"].get<double>(), 0.0);
      EXPECT_EQ(runs[ours]["variant"], "floorbench");
      EXPECT_TRUE(runs[ours]["options"]["refit_on_ground"].get<bool>());
      EXPECT_GT(runs[ours]["options"]["fit"]["loss_scale_m"].get<double>(), 0.0);
      const Json metrics =
          Json::parse(test::Slurp(Path("my paper/") + ours + "_paper/metrics.json"));
      EXPECT_FALSE(metrics["at_options"]["options"]["refit_on_ground"].get<bool>());
      // Unswept, each runs its own default band: the paper's constant one, our self-calibrated one.
      EXPECT_EQ(metrics["at_options"]["options"]["threshold"]["mode"], "constant");
      const Json own = Json::parse(test::Slurp(Path("my paper/") + ours + "/metrics.json"));
      EXPECT_EQ(own["at_options"]["options"]["threshold"]["mode"], "auto");
    }
    const std::string vdisp = std::string("eval/") + dataset + "_vdisp";
    ASSERT_EQ(runs.count(vdisp + "_paper"), 1u);
    EXPECT_FALSE(runs[vdisp + "_paper"]["options"]["refine"].get<bool>());
    EXPECT_TRUE(runs[vdisp]["options"]["refine"].get<bool>());
    EXPECT_EQ(runs.count(std::string("eval/") + dataset + "_plane_paper"), 0u);  // no paper
    // A1 as published differs from ours in its band only; dataset 4 has no single reference.
    const std::string a1 = std::string("eval/") + dataset + "_a1_paper";
    if (std::string(dataset) == "dataset4") {
      EXPECT_EQ(runs.count(a1), 0u);
    } else {
      ASSERT_EQ(runs.count(a1), 1u);
      const Json metrics = Json::parse(test::Slurp(Path("my paper/") + a1 + "/metrics.json"));
      EXPECT_EQ(metrics["at_options"]["options"]["threshold"]["mode"], "constant");
    }
  }
  // Dataset 2 with each effect, every method on it, listed like the others.
  ASSERT_EQ(experiment["effects"].size(), 3u);
  for (const Json& effect : experiment["effects"]) {
    EXPECT_EQ(effect["base"], "dataset2");
    for (const char* method : {"a1", "a2", "a3", "vdisp", "plane"}) {
      EXPECT_EQ(runs.count("eval/" + effect["dataset"].get<std::string>() + "_" + method), 1u)
          << effect["dataset"] << " " << method;
    }
  }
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
  fs::create_directories(Path("other"));
  WriteText("other/x.txt", "mine");
  ExpectBadInput(Floorbench("experiment paper --out " + Path("other")), "other");
}

}  // namespace
}  // namespace floorbench
