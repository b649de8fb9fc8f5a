// The floorbench command line as a user runs it: outputs, JSON, and every bad-input path.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "core/analytic_scene.h"
#include "core/depth_io.h"
#include "tests/testing/temp_dir_test.h"

namespace floorbench {
namespace {
namespace fs = std::filesystem;

struct Outcome {
  int code = -1;
  std::string out, err;
};

class CliTest : public test::TempDirTest {
 protected:
  std::string P(const std::string& name) const { return Path(name); }

  Outcome Floorbench(const std::string& args) const {
    const std::string out = P("stdout.txt"), err = P("stderr.txt");
    const int status =
        std::system((std::string(FLOORBENCH_BIN) + " " + args + " >" + out + " 2>" + err).c_str());
    Outcome run;
    run.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    run.out = Slurp(out);
    run.err = Slurp(err);
    return run;
  }

  static std::string Slurp(const std::string& path) {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  // A noisy analytic frame written as 16-bit millimetres.
  std::string WriteFrame(const std::string& name, double roll = 0, bool floor_only = false) const {
    CameraPose pose;
    pose.height_m = 0.6;
    pose.pitch_deg = 25;
    pose.roll_deg = roll;
    AnalyticFrame frame =
        RenderAnalytic(floor_only ? AnalyticScene{} : DemoScene(), pose, KinectV1DepthIntrinsics());
    AddKinectNoise({}, KinectV1DepthIntrinsics(), &frame.depth);
    WriteDepthPng(frame.depth, P(name));
    return P(name);
  }

  // Expects exit code 2, one error line naming `file` and containing `problem`, and no output.
  void ExpectBadInput(const Outcome& run, const std::string& file,
                      const std::string& problem) const {
    EXPECT_EQ(run.code, 2) << run.err;
    EXPECT_NE(run.err.find(file), std::string::npos) << run.err;
    EXPECT_NE(run.err.find(problem), std::string::npos) << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
    EXPECT_FALSE(fs::exists(P("labels.png")));
  }
};

TEST_F(CliTest, SegmentWritesLabelsOverlayAndJson) {
  const std::string depth = WriteFrame("frame.png", 10);
  const Outcome run = Floorbench("segment --method plane --depth " + depth + " --labels " +
                                 P("labels.png") + " --overlay " + P("overlay.png"));
  ASSERT_EQ(run.code, 0) << run.err;
  const nlohmann::json report = nlohmann::json::parse(run.out);
  EXPECT_EQ(report["method"], "plane");
  EXPECT_EQ(report["status"], "ok");
  EXPECT_NEAR(report["model"]["height_m"].get<double>(), 0.6, 0.02);
  EXPECT_NEAR(report["model"]["roll_deg"].get<double>(), 10, 1.0);
  EXPECT_EQ(report["parameters"]["threshold"]["mode"], "sensor");
  const cv::Mat labels = cv::imread(P("labels.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(labels.type(), CV_8UC1);
  EXPECT_EQ(labels.cols, 640);
  EXPECT_GT(cv::countNonZero(labels == 1), 100000);
  const cv::Mat overlay = cv::imread(P("overlay.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(overlay.type(), CV_8UC3);
}

TEST_F(CliTest, DetectorFailureIsReportedWithExitOne) {
  // A wall filling the view: valid input, but no ground plane for the plane method to find.
  WriteDepthPng(DepthImage(480, 640, 1.5f), P("wall.png"));
  const Outcome run = Floorbench("segment --method plane --depth " + P("wall.png") + " --labels " +
                                 P("labels.png"));
  EXPECT_EQ(run.code, 1) << run.err;
  const nlohmann::json report = nlohmann::json::parse(run.out);
  EXPECT_EQ(report["status"], "no_ground_found");
  EXPECT_FALSE(report["message"].get<std::string>().empty());
  const cv::Mat labels = cv::imread(P("labels.png"), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(labels.empty());
  EXPECT_EQ(cv::countNonZero(labels), 0);
}

TEST_F(CliTest, CalibrateThenFixedPitchAndEveryMethodRuns) {
  const std::string ground = WriteFrame("ground.png", 0, true);
  const std::string depth = WriteFrame("frame.png");
  Outcome run = Floorbench("calibrate --depth " + ground + " --out " + P("ref.json"));
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_LT(nlohmann::json::parse(run.out)["fit_rms_m"].get<double>(), 0.05);
  for (const std::string method : {"a1", "a2", "a3", "vdisp", "plane"}) {
    run = Floorbench("segment --method " + method + " --depth " + depth + " --reference " +
                     P("ref.json") + " --threshold 0.04 --labels " + P(method + ".png"));
    ASSERT_EQ(run.code, 0) << method << ": " << run.err;
    const nlohmann::json report = nlohmann::json::parse(run.out);
    EXPECT_EQ(report["method"], method);
    EXPECT_TRUE(report.contains("fit_rms_m") || report.contains("fit_rms_px")) << method;
    EXPECT_TRUE(report.contains("reliable"));
    EXPECT_TRUE(report.contains("milliseconds"));
    EXPECT_TRUE(fs::exists(P(method + ".png")));
  }
  run = Floorbench("segment --method a1 --depth " + depth + " --labels " + P("labels.png"));
  ExpectBadInput(run, "", "needs --reference");
}

TEST_F(CliTest, FolderModeSegmentsEveryFrameAndWritesNothingOnBadFrame) {
  fs::create_directories(P("frames"));
  for (int i = 0; i < 3; ++i) WriteFrame("frames/" + std::to_string(i) + ".png", 4.0 * i);
  Outcome run = Floorbench("segment --method a3 --depth " + P("frames") + " --labels " + P("out") +
                           " --overlay " + P("overlays"));
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_EQ(std::count(run.out.begin(), run.out.end(), '\n'), 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(fs::exists(P("out/" + std::to_string(i) + ".png")));
    EXPECT_TRUE(fs::exists(P("overlays/" + std::to_string(i) + ".png")));
  }
  std::ofstream(P("frames/3.png")) << "not a png";
  run = Floorbench("segment --method a2 --depth " + P("frames") + " --labels " + P("out2"));
  EXPECT_EQ(run.code, 2);
  EXPECT_NE(run.err.find("3.png"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(P("out2")));
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().filename().string().find(".partial"), std::string::npos);
  }
}

TEST_F(CliTest, BadInputsGiveOneLineAndExitTwo) {
  const std::string seg = "segment --method a2 --labels " + P("labels.png") + " --depth ";
  ExpectBadInput(Floorbench(seg + P("missing.png")), "missing.png", "file not found");

  const std::string good = WriteFrame("good.png");
  std::ifstream in(good, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  std::ofstream(P("truncated.png"), std::ios::binary) << bytes.substr(0, bytes.size() / 3);
  ExpectBadInput(Floorbench(seg + P("truncated.png")), "truncated.png", "cannot be decoded");

  cv::imwrite(P("eight.png"), cv::Mat1b(480, 640, 100));
  ExpectBadInput(Floorbench(seg + P("eight.png")), "eight.png", "16-bit");

  cv::imwrite(P("rgb.png"), cv::Mat(480, 640, CV_16UC3, cv::Scalar(1000, 1000, 1000)));
  ExpectBadInput(Floorbench(seg + P("rgb.png")), "rgb.png", "one channel");

  cv::imwrite(P("small.png"), cv::Mat(240, 320, CV_16UC1, cv::Scalar(1000)));
  ExpectBadInput(Floorbench(seg + P("small.png")), "small.png", "intrinsics say 640x480");

  cv::imwrite(P("zero.png"), cv::Mat(480, 640, CV_16UC1, cv::Scalar(0)));
  ExpectBadInput(Floorbench(seg + P("zero.png")), "zero.png", "no valid depth");

  cv::imwrite(P("nan.exr"), cv::Mat(480, 640, CV_32FC1, cv::Scalar(NAN)));
  ExpectBadInput(Floorbench(seg + P("nan.exr")), "nan.exr", "no valid depth");

  std::ofstream(P("bad.yaml")) << "%YAML:1.0\nfx: 500\n";
  ExpectBadInput(Floorbench(seg + good + " --intrinsics " + P("bad.yaml")), "bad.yaml", "fy");

  std::ofstream(P("ref.json")) << "{\"a\": 1}";
  ExpectBadInput(Floorbench("segment --method a1 --reference " + P("ref.json") + " --labels " +
                            P("labels.png") + " --depth " + good),
                 "ref.json", "'b'");

  ExpectBadInput(Floorbench("calibrate --depth " + P("zero.png") + " --out " + P("ref2.json")),
                 "zero.png", "no valid depth");
  EXPECT_FALSE(fs::exists(P("ref2.json")));
}

TEST_F(CliTest, OutputsNeverOverwriteInputsOrAppearHalfWritten) {
  const std::string good = WriteFrame("good.png");
  // The overlay cannot be written: the labels must not be left behind either.
  ExpectBadInput(Floorbench("segment --method a2 --depth " + good + " --labels " + P("labels.png") +
                            " --overlay " + P("missing/overlay.png")),
                 "overlay.png", "no such folder");
  ExpectBadInput(Floorbench("segment --method a2 --depth " + good + " --labels " + good), good,
                 "names the input");
  ExpectBadInput(Floorbench("segment --method a2 --depth " + good + " --labels " + P("x.png") +
                            " --overlay " + P("x.png")),
                 "x.png", "same path");
  EXPECT_FALSE(fs::exists(P("x.png")));
  fs::create_directories(P("frames"));
  WriteFrame("frames/0.png");
  ExpectBadInput(
      Floorbench("segment --method a2 --depth " + P("frames") + " --labels " + P("frames")),
      "frames", "names the input");
  EXPECT_EQ(cv::imread(P("frames/0.png"), cv::IMREAD_UNCHANGED).type(), CV_16UC1);
}

TEST_F(CliTest, FolderWithAnUnsegmentableFrameExitsOneAndKeepsTheRest) {
  fs::create_directories(P("frames"));
  WriteFrame("frames/0.png");
  WriteDepthPng(DepthImage(480, 640, 1.5f), P("frames/1.png"));  // a wall: no ground plane
  const Outcome run =
      Floorbench("segment --method plane --depth " + P("frames") + " --labels " + P("out"));
  EXPECT_EQ(run.code, 1) << run.err;
  EXPECT_NE(run.err.find("1 of 2 frames"), std::string::npos) << run.err;
  EXPECT_TRUE(fs::exists(P("out/0.png")));
  EXPECT_TRUE(fs::exists(P("out/1.png")));
  EXPECT_NE(run.out.find("no_ground_found"), std::string::npos);
}

TEST_F(CliTest, CalibrateAndReferenceValuesAreChecked) {
  const std::string ground = WriteFrame("ground.png", 0, true);
  ExpectBadInput(Floorbench("calibrate --depth " + ground + " --loss nan --out " + P("r.json")),
                 "--loss", "finite");
  ExpectBadInput(Floorbench("calibrate --depth " + ground + " --out " + P("nowhere/r.json")),
                 "r.json", "no such folder");
  std::ofstream(P("huge.json")) << R"({"a": 1, "b": 0, "c": 0, "d": 0, "height": 1e12})";
  ExpectBadInput(Floorbench("segment --method a1 --reference " + P("huge.json") + " --depth " +
                            ground + " --labels " + P("labels.png")),
                 "huge.json", "height");
}

TEST_F(CliTest, DemoPrintsTableAndWritesPictures) {
  const Outcome run = Floorbench("demo --repeats 1 --out " + P("demo"));
  ASSERT_EQ(run.code, 0) << run.err;
  for (const std::string method : {"a1", "a2", "a3", "vdisp", "plane"}) {
    EXPECT_NE(run.out.find(method + " "), std::string::npos) << run.out;
    EXPECT_TRUE(fs::exists(P("demo/level_" + method + ".png")));
  }
  EXPECT_TRUE(fs::exists(P("demo/montage.png")));
  const nlohmann::json summary = nlohmann::json::parse(Slurp(P("demo/summary.json")));
  ASSERT_EQ(summary["results"].size(), 10u);
  for (const auto& result : summary["results"]) {
    // On the rolled frame only the roll-aware methods are expected to hold up.
    if (result["frame"] == "level" || result["method"] == "a3" || result["method"] == "plane") {
      EXPECT_GT(result["accuracy"].get<double>(), 0.9) << result.dump();
    }
  }
}

}  // namespace
}  // namespace floorbench
