// `floorbench homography` as a user runs it, on a rendered mono_drive sliver: one pair against
// the poses' exact motion, every search method, a scored dataset, a video and an image pattern,
// bad input, and a pair without motion.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "core/depth_io.h"
#include "core/ground_homography.h"
#include "core/mono_detector.h"
#include "core/mono_evaluation.h"
#include "core/r1_calibration.h"
#include "core/sequence.h"
#include "tests/testing/cli.h"
#include "tools/floorbench/cli.h"
#include "tools/floorbench/mono_overlay.h"

namespace floorbench {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

// Rows of a CSV as text fields, header dropped.
std::vector<std::vector<std::string>> CsvRows(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  const std::vector<std::string> lines = Lines(test::Slurp(path));
  for (std::size_t i = 1; i < lines.size(); ++i) {
    std::vector<std::string> row;
    std::stringstream fields(lines[i]);
    for (std::string f; std::getline(fields, f, ',');) row.push_back(f);
    if (lines[i].back() == ',') row.emplace_back();
    rows.push_back(row);
  }
  return rows;
}

class HomographyCliTest : public test::CliTestBase {
 protected:
  // The command run in process (through floorbench_cli), as fast as a function call; the words
  // of `args` are split at spaces.
  static test::Outcome InProcess(const std::string& args) {
    std::vector<std::string> words;
    std::stringstream in(args);
    for (std::string word; in >> word;) words.push_back(word);
    ::testing::internal::CaptureStdout();
    ::testing::internal::CaptureStderr();
    test::Outcome run;
    run.code = cli::Run(words);
    run.out = ::testing::internal::GetCapturedStdout();
    run.err = ::testing::internal::GetCapturedStderr();
    return run;
  }

  // Four frames of mono_drive (640 x 480, 2 cm apart), rendered once for every test.
  static void SetUpTestSuite() {
    data_ = new std::string(
        (fs::temp_directory_path() / ("floorbench_homography_cli_" + std::to_string(::getpid())))
            .string());
    fs::remove_all(*data_);
    fs::create_directories(*data_);
    const test::Outcome made = test::RunCommand(
        FLOORBENCH_BIN,
        "dataset make mono_drive --frames 4 --scenes " FLOORBENCH_SCENES_DIR " --out " + *data_ +
            "/d",
        *data_);
    ASSERT_EQ(made.code, 0) << made.err;
    sequence_ = new Sequence(ReadSequence(*data_ + "/d/sequence.json"));
    // R1 with height from frame 0's pose: a perfect calibration of the rigid rig.
    WriteR1(LevelRotationOfPose(*sequence_->frames[0].world_from_rgb, sequence_->floor_y),
            *data_ + "/R1.json");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*data_);
    delete sequence_;
    delete data_;
  }

  static std::string Data(const std::string& name) { return *data_ + "/" + name; }
  static std::string Rgb(int i) { return Data(Name("d/rgb/", i, "png")); }
  static std::string PairFlags(int a, int b) {
    return "--pair " + Rgb(a) + " " + Rgb(b) + " --intrinsics " + Data("d/rgb_intrinsics.yaml") +
           " --r1 " + Data("R1.json");
  }
  static PlanarMotion Truth(int a, int b) {
    return TruePair(*sequence_->frames[a].world_from_rgb, *sequence_->frames[b].world_from_rgb,
                    sequence_->floor_y, sequence_->shots[0].rgb_camera->intrinsics)
        .planar;
  }

  // 255 where frame a's pixel is floor in the truth.
  static cv::Mat1b Floor(int a) {
    return ReadLabels(Data(Name("d/rgb_labels/", a, "png"))) == ToByte(Label::kGround);
  }
  // 255 where two views can tell floor from not: the floor, and pixels whose true parallax
  // against the floor's motion from a to b is at least 2 px (ScorePair's rule).
  static cv::Mat1b Decidable(int a, int b) {
    PairGroundTruth truth;
    truth.labels = ReadLabels(Data(Name("d/rgb_labels/", a, "png")));
    truth.depth = ReadDepth(Data(Name("d/rgb_depth_gt/", a, "exr")));
    truth.world_from_camera1 = *sequence_->frames[a].world_from_rgb;
    truth.world_from_camera2 = *sequence_->frames[b].world_from_rgb;
    truth.floor_y = sequence_->floor_y;
    truth.k = sequence_->shots[0].rgb_camera->intrinsics;
    const PairTruth pair =
        TruePair(truth.world_from_camera1, truth.world_from_camera2, truth.floor_y, truth.k);
    const cv::Mat1b far = ParallaxImage(truth, pair.homography) >= 2.0;
    return far | Floor(a);
  }
  static std::string Name(const std::string& folder, int i, const char* extension) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.%s", i, extension);
    return folder + name;
  }

  static std::string* data_;
  static Sequence* sequence_;
};

std::string* HomographyCliTest::data_ = nullptr;
Sequence* HomographyCliTest::sequence_ = nullptr;

TEST_F(HomographyCliTest, PairRecoversThePosesMotionAndLabelsTheFloor) {
  const test::Outcome run = Floorbench("homography " + PairFlags(0, 3) + " --out " + Path("o"));
  ASSERT_EQ(run.code, 0) << run.err;
  const Json line = Json::parse(run.out);
  const Json result = Json::parse(test::Slurp(Path("o/result.json")));
  EXPECT_EQ(line, result);
  EXPECT_EQ(result["status"], "ok");
  EXPECT_EQ(result["method"], "homography");
  EXPECT_EQ(result["search"], "2pt");
  for (const char* key : {"theta_deg", "x0_over_d", "z0_over_d", "features", "tracks", "inliers",
                          "iterations", "milliseconds", "forward_m", "right_m"}) {
    EXPECT_TRUE(result.contains(key)) << key;
  }
  EXPECT_EQ(result["options"]["search"]["inlier_px"], 1.5);
  // 6 cm straight ahead at 0.6 m: forward 0.1 h, no turn.
  const PlanarMotion truth = Truth(0, 3);
  EXPECT_NEAR(truth.forward_over_height, 0.1, 1e-3);
  EXPECT_NEAR(result["yaw_left_deg"].get<double>(), truth.yaw_left_deg, 0.05);
  EXPECT_NEAR(result["forward_over_height"].get<double>(), truth.forward_over_height, 2e-3);
  EXPECT_NEAR(result["right_over_height"].get<double>(), truth.right_over_height, 2e-3);
  EXPECT_NEAR(result["forward_m"].get<double>(), 0.06, 2e-3);

  // One row per track; the ground rows are the inliers and, where two views can tell (the
  // floor, and points whose true parallax against the floor's motion is >= 2 px), on the floor.
  const auto rows = CsvRows(Path("o/features.csv"));
  ASSERT_EQ(rows.size(), result["tracks"].get<std::size_t>());
  const cv::Mat1b floor = Floor(0);
  const cv::Mat1b decidable = Decidable(0, 3);
  int ground = 0, decided = 0, on_floor = 0;
  for (const auto& row : rows) {
    ASSERT_EQ(row.size(), 5u);
    ASSERT_TRUE(row[4] == "0" || row[4] == "1") << row[4];
    if (row[4] != "1") continue;
    ++ground;
    const int u = static_cast<int>(std::lround(std::stod(row[0])));
    const int v = static_cast<int>(std::lround(std::stod(row[1])));
    if (!decidable(v, u)) continue;
    ++decided;
    on_floor += floor(v, u) != 0;
  }
  EXPECT_EQ(ground, result["inliers"].get<int>());
  EXPECT_GT(ground, 0.5 * static_cast<double>(rows.size()));
  EXPECT_GT(decided, 0.7 * ground);
  EXPECT_GE(on_floor, 0.98 * decided);

  // The mask: frame 1's size, 0 or 255, on the floor where it says ground and can tell.
  const cv::Mat mask = cv::imread(Path("o/ground_mask.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mask.type(), CV_8UC1);
  ASSERT_EQ(mask.size(), cv::Size(640, 480));
  const int said = cv::countNonZero(mask == 255);
  EXPECT_EQ(said + cv::countNonZero(mask == 0), 640 * 480);
  EXPECT_GT(said, 0.5 * cv::countNonZero(floor));
  const int said_decidable = cv::countNonZero((mask == 255) & decidable);
  EXPECT_GE(cv::countNonZero((mask == 255) & decidable & floor), 0.97 * said_decidable);
  const cv::Mat overlay = cv::imread(Path("o/overlay.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(overlay.type(), CV_8UC3);
  EXPECT_EQ(overlay.size(), cv::Size(640, 480));
}

TEST_F(HomographyCliTest, EveryMethodRunsAndTheConstrainedOnesRecoverTheMotion) {
  const PlanarMotion truth = Truth(0, 3);
  for (const std::string method : {"2pt", "paper", "unconstrained", "usac"}) {
    const std::string out = Path(method);
    const test::Outcome run =
        InProcess("homography " + PairFlags(0, 3) + " --method " + method + " --out " + out);
    ASSERT_EQ(run.code, 0) << method << ": " << run.err;
    const Json result = Json::parse(test::Slurp(out + "/result.json"));
    EXPECT_EQ(result["search"], method);
    EXPECT_EQ(result["options"]["search"]["method"], method);
    ASSERT_EQ(result["status"], "ok") << method;
    // The baselines fit eight degrees of freedom: their nearest eq. 9 motion is looser.
    const double bound = method == "2pt" || method == "paper" ? 3e-3 : 1e-2;
    EXPECT_NEAR(result["forward_over_height"].get<double>(), truth.forward_over_height, bound)
        << method;
    EXPECT_NEAR(result["yaw_left_deg"].get<double>(), truth.yaw_left_deg, 0.1) << method;
    EXPECT_TRUE(fs::exists(out + "/overlay.png")) << method;
  }
  // --set reaches the detector's options; a later flag wins over --method.
  const test::Outcome set = Floorbench("homography " + PairFlags(0, 3) +
                                       " --method paper --set search.method=usac --set "
                                       "dense_mask=false --out " +
                                       Path("set"));
  ASSERT_EQ(set.code, 0) << set.err;
  const Json result = Json::parse(set.out);
  EXPECT_EQ(result["search"], "usac");
  EXPECT_EQ(result["options"]["dense_mask"], false);
  const cv::Mat mask = cv::imread(Path("set/ground_mask.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::countNonZero(mask), 0);  // no dense mask asked for
}

// Grey JPEGs, as a phone or a robot's camera might give them.
TEST_F(HomographyCliTest, GreyJpegPairsWork) {
  for (int i : {0, 2}) {
    cv::Mat grey;
    cv::cvtColor(cv::imread(Rgb(i)), grey, cv::COLOR_BGR2GRAY);
    ASSERT_TRUE(
        cv::imwrite(Path(std::to_string(i) + ".jpg"), grey, {cv::IMWRITE_JPEG_QUALITY, 92}));
  }
  const test::Outcome run = Floorbench("homography --pair " + Path("0.jpg") + " " + Path("2.jpg") +
                                       " --intrinsics " + Data("d/rgb_intrinsics.yaml") + " --r1 " +
                                       Data("R1.json") + " --out " + Path("o"));
  ASSERT_EQ(run.code, 0) << run.err;
  const Json result = Json::parse(run.out);
  ASSERT_EQ(result["status"], "ok");
  EXPECT_NEAR(result["forward_over_height"].get<double>(), Truth(0, 2).forward_over_height, 5e-3);
}

TEST_F(HomographyCliTest, DatasetScoresEveryPairAgainstTheTruth) {
  const test::Outcome run =
      Floorbench("homography --dataset " + Data("d") + " --method 2pt --out " + Path("r"));
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.out.find("precision"), std::string::npos);
  const Json m = Json::parse(test::Slurp(Path("r/metrics.json")));
  for (const char* key : {"pairs",
                          "failed_pairs",
                          "statuses",
                          "precision",
                          "recall",
                          "f1",
                          "virtual_plane_rate",
                          "mixed_plane_rate",
                          "yaw_error_deg_median",
                          "yaw_error_deg_p90",
                          "forward_error_median",
                          "forward_error_p90",
                          "right_error_median",
                          "right_error_p90",
                          "mask_iou",
                          "mask_coverage",
                          "undecidable_feature_share",
                          "undecidable_pixel_share",
                          "ms_per_pair_mean",
                          "ms_per_pair_median",
                          "stage_ms_mean",
                          "iterations_mean",
                          "iterations_median",
                          "method",
                          "options",
                          "scoring",
                          "r1"}) {
    EXPECT_TRUE(m.contains(key)) << key;
  }
  EXPECT_EQ(m["pairs"], 3);
  EXPECT_EQ(m["failed_pairs"], 0);
  EXPECT_EQ(m["statuses"]["ok"], 3);
  EXPECT_EQ(m["method"], "2pt");
  EXPECT_EQ(m["scoring"]["min_parallax_px"], 2.0);
  EXPECT_GE(m["precision"].get<double>(), 0.95);
  EXPECT_GE(m["recall"].get<double>(), 0.9);
  EXPECT_EQ(m["virtual_plane_rate"], 0.0);
  EXPECT_LT(m["yaw_error_deg_p90"].get<double>(), 0.1);
  EXPECT_LT(m["forward_error_p90"].get<double>(), 2e-3);
  EXPECT_GT(m["mask_iou"].get<double>(), 0.8);
  const Json& f = m["features"];
  const double tp = f["true_positive"], fp = f["false_positive"];
  EXPECT_DOUBLE_EQ(m["precision"].get<double>(), tp / (tp + fp));
  const auto rows = CsvRows(Path("r/per_pair.csv"));
  ASSERT_EQ(rows.size(), 3u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), 26u);
    EXPECT_EQ(rows[i][0], std::to_string(i));
    EXPECT_EQ(rows[i][1], std::to_string(i + 1));
    EXPECT_EQ(rows[i][2], "ok");
  }
  // Strided and capped: pairs (0, 2), (1, 3), then the first of them only.
  ASSERT_EQ(Floorbench("homography --dataset " + Data("d") + " --stride 2 --out " + Path("s")).code,
            0);
  EXPECT_EQ(CsvRows(Path("s/per_pair.csv")).size(), 2u);
  ASSERT_EQ(
      Floorbench("homography --dataset " + Data("d") + " --max-pairs 1 --out " + Path("m")).code,
      0);
  EXPECT_EQ(Json::parse(test::Slurp(Path("m/metrics.json")))["pairs"], 1);
}

TEST_F(HomographyCliTest, VideoAndImagePatternGiveOneLinePerPair) {
  const std::string avi = Path("drive.avi");
  {
    cv::VideoWriter writer(avi, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 15, {640, 480});
    ASSERT_TRUE(writer.isOpened()) << "this OpenCV cannot write MJPG";
    for (int i = 0; i < 4; ++i) writer.write(cv::imread(Rgb(i)));
  }
  const std::string flags =
      " --intrinsics " + Data("d/rgb_intrinsics.yaml") + " --r1 " + Data("R1.json");
  const test::Outcome run = Floorbench("homography --video " + avi + flags + " --out " + Path("v"));
  ASSERT_EQ(run.code, 0) << run.err;
  const std::vector<std::string> lines = Lines(run.out);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(Lines(test::Slurp(Path("v/pairs.jsonl"))), lines);
  for (int i = 0; i < 3; ++i) {
    const Json pair = Json::parse(lines[static_cast<std::size_t>(i)]);
    EXPECT_EQ(pair["first"], i);
    EXPECT_EQ(pair["second"], i + 1);
    EXPECT_EQ(pair["status"], "ok");
    EXPECT_NEAR(pair["forward_over_height"].get<double>(), Truth(i, i + 1).forward_over_height,
                5e-3);
    char name[32];
    std::snprintf(name, sizeof name, "v/masks/%06d.png", i);
    EXPECT_TRUE(fs::exists(Path(name))) << name;
  }
  EXPECT_TRUE(fs::exists(Path("v/overlays/000000.png")));  // the first of every 25
  EXPECT_FALSE(fs::exists(Path("v/overlays/000001.png")));

  // The dataset's frames as an image pattern, strided: (0, 2) only, then (0, 2) and (2, 4) would
  // need a fifth frame.
  const test::Outcome pattern = Floorbench("homography --video " + Data("d/rgb/%06d.png") + flags +
                                           " --stride 2 --overlays --out " + Path("p"));
  ASSERT_EQ(pattern.code, 0) << pattern.err;
  ASSERT_EQ(Lines(pattern.out).size(), 1u);
  const Json pair = Json::parse(pattern.out);
  EXPECT_EQ(pair["second"], 2);
  EXPECT_NEAR(pair["forward_over_height"].get<double>(), Truth(0, 2).forward_over_height, 2e-3);
  EXPECT_TRUE(fs::exists(Path("p/overlays/000000.png")));
}

TEST_F(HomographyCliTest, TheSameImageTwiceIsNoMotion) {
  const test::Outcome run = Floorbench("homography --pair " + Rgb(1) + " " + Rgb(1) +
                                       " --intrinsics " + Data("d/rgb_intrinsics.yaml") + " --r1 " +
                                       Data("R1.json") + " --out " + Path("o"));
  ASSERT_EQ(run.code, 0) << run.err;
  const Json result = Json::parse(test::Slurp(Path("o/result.json")));
  EXPECT_EQ(result["status"], "no_motion");
  EXPECT_TRUE(result.contains("message"));
  EXPECT_TRUE(result["forward_over_height"].is_null());  // no model: no motion to report
  const cv::Mat mask = cv::imread(Path("o/ground_mask.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(mask.size(), cv::Size(640, 480));
  EXPECT_EQ(cv::countNonZero(mask), 0);
  for (const auto& row : CsvRows(Path("o/features.csv"))) ASSERT_EQ(row[4], "0");
}

// The experiment's per-feature pictures and ScorePair's counts come from one classification.
TEST_F(HomographyCliTest, FeatureOutcomesAgreeWithTheScore) {
  const cv::Mat first = cv::imread(Rgb(0)), second = cv::imread(Rgb(3));
  const CameraIntrinsics k = sequence_->shots[0].rgb_camera->intrinsics;
  const LevelRotation r1 =
      LevelRotationOfPose(*sequence_->frames[0].world_from_rgb, sequence_->floor_y);
  const MonoGroundResult r = DetectGroundMono(first, second, k, r1, MonoDetectorOptions{});
  ASSERT_EQ(r.mono_status, MonoStatus::kOk);
  PairGroundTruth truth;
  truth.labels = ReadLabels(Data("d/rgb_labels/000000.png"));
  truth.depth = ReadDepth(Data("d/rgb_depth_gt/000000.exr"));
  truth.world_from_camera1 = *sequence_->frames[0].world_from_rgb;
  truth.world_from_camera2 = *sequence_->frames[3].world_from_rgb;
  truth.floor_y = sequence_->floor_y;
  truth.k = k;
  const PairScore score = ScorePair(r, truth, MonoScoringOptions{});
  const std::vector<FeatureOutcome> outcomes = ClassifyFeatures(r, truth, MonoScoringOptions{});
  ASSERT_EQ(outcomes.size(), r.tracks.size());
  const auto count = [&](FeatureOutcome o) {
    return static_cast<int>(std::count(outcomes.begin(), outcomes.end(), o));
  };
  EXPECT_EQ(count(FeatureOutcome::kTruePositive), score.true_positive);
  EXPECT_EQ(count(FeatureOutcome::kFalsePositive), score.false_positive);
  EXPECT_EQ(count(FeatureOutcome::kFalseNegative), score.false_negative);
  EXPECT_EQ(count(FeatureOutcome::kTrueNegative), score.true_negative);
  EXPECT_EQ(count(FeatureOutcome::kUndecidable), score.undecidable);
  EXPECT_EQ(count(FeatureOutcome::kMistracked), score.mistracked);
  EXPECT_GT(score.undecidable, 0);  // the far room: something to agree on
  const cv::Mat3b picture = cli::MonoTruthOverlay(first, r, k, r1, outcomes);
  EXPECT_EQ(picture.size(), first.size());
}

TEST_F(HomographyCliTest, BadInputsNameTheFileAndWriteNothing) {
  const std::string k = " --intrinsics " + Data("d/rgb_intrinsics.yaml");
  const std::string r1 = " --r1 " + Data("R1.json");
  const std::string a = Rgb(0), b = Rgb(1);
  WriteText("corrupt.png", "not a png");
  cv::Mat small;
  cv::resize(cv::imread(b), small, {320, 240});
  cv::imwrite(Path("small.png"), small);
  WriteText("bad_r1.json", "{\"pitch_deg\": \"steep\"}");
  WriteText("k320.yaml",
            "%YAML:1.0\n---\nfx: 262.5\nfy: 262.5\ncx: 159.5\ncy: 119.5\nwidth: 320\n"
            "height: 240\n");
  WriteText("garbage.avi", "no video in here");
  // A dataset without RGB truth: the sliver's description with the flag off.
  fs::create_directories(Path("plain"));
  std::string sequence = test::Slurp(Data("d/sequence.json"));
  const std::size_t at = sequence.find("\"rgb_truth\": true");
  ASSERT_NE(at, std::string::npos);
  sequence.replace(at, 17, "\"rgb_truth\": false");
  WriteText("plain/sequence.json", sequence);

  struct Case {
    std::string args, what;
  };
  const std::vector<Case> cases = {
      {"--pair " + Path("nowhere.png") + " " + b + k + r1, "nowhere.png: file not found"},
      {"--pair " + a + " " + Path("corrupt.png") + k + r1, "corrupt.png: not a PNG file"},
      {"--pair " + a + " " + Path("small.png") + k + r1, "small.png: 320x240"},
      {"--pair " + a + " " + b + r1, "--intrinsics"},
      {"--pair " + a + " " + b + " --intrinsics " + Path("nowhere.yaml") + r1, "nowhere.yaml"},
      {"--pair " + a + " " + b + " --intrinsics " + Path("k320.yaml") + r1, "k320.yaml is for"},
      {"--pair " + a + " " + b + k, "--r1"},
      {"--pair " + a + " " + b + k + " --r1 " + Path("nowhere.json"), "nowhere.json"},
      {"--pair " + a + " " + b + k + " --r1 " + Path("bad_r1.json"), "bad_r1.json"},
      {"--pair " + a + " " + b + k + r1 + " --method fastest", "--method fastest"},
      {"--pair " + a + " " + b + k + r1 + " --set search.inlier_px=-1", "search.inlier_px"},
      {"--pair " + a + " " + b + k + r1 + " --stride 2", "--stride"},
      {"--pair " + a + " " + b + k + r1 + " --dataset " + Data("d"), "exactly one of"},
      {k + r1, "exactly one of"},
      {"--video " + Path("nowhere.avi") + k + r1, "nowhere.avi: file not found"},
      {"--video " + Path("garbage.avi") + k + r1, "garbage.avi: cannot be opened"},
      {"--video " + Path("nofolder/%06d.png") + k + r1, "nofolder"},
      {"--dataset " + Path("nowhere"), "nowhere: not a folder"},
      {"--dataset " + Path("plain"), "without RGB truth"},
      {"--dataset " + Data("d") + " --stride 9", "no two frames 9 apart"},
      {"--dataset " + Data("d") + " --r1 " + Path("bad_r1.json"), "bad_r1.json"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string out = Path("out" + std::to_string(i));
    SCOPED_TRACE(cases[i].args);
    ExpectBadInput(InProcess("homography " + cases[i].args + " --out " + out), cases[i].what);
    EXPECT_FALSE(fs::exists(out));
  }
  // The output may not be an input; the input is untouched.
  const std::string before = test::Slurp(b);
  ExpectBadInput(Floorbench("homography --pair " + a + " " + b + k + r1 + " --out " + b),
                 "--out names the input");
  EXPECT_EQ(test::Slurp(b), before);
  ExpectBadInput(InProcess("homography --dataset " + Data("d") + " --out " + Data("d")),
                 "--out names the input");
  // No partial output folder was left beside the outputs.
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().filename().string().find(".partial"), std::string::npos) << entry.path();
  }
}

}  // namespace
}  // namespace floorbench
