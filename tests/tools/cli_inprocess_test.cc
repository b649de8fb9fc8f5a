// The floorbench commands run in process through the floorbench_cli library (cli.h): the
// exit-code policy, demo, segment and a bad-input path, without starting the binary.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/analytic_scene.h"
#include "core/depth_io.h"
#include "tests/testing/temp_dir_test.h"
#include "tools/floorbench/cli.h"

namespace floorbench {
namespace {
namespace fs = std::filesystem;
using ::testing::internal::CaptureStderr;
using ::testing::internal::CaptureStdout;
using ::testing::internal::GetCapturedStderr;
using ::testing::internal::GetCapturedStdout;

class CliInProcessTest : public test::TempDirTest {
 protected:
  // A noiseless level analytic frame of the demo scene, written as 16-bit millimetres.
  std::string WriteFrame(const std::string& name) const {
    CameraPose pose;
    pose.height_m = 0.6;
    pose.pitch_deg = 25;
    WriteDepthPng(RenderAnalytic(DemoScene(), pose, KinectV1DepthIntrinsics()).depth, Path(name));
    return Path(name);
  }
};

TEST_F(CliInProcessTest, HelpIsZeroAndCommandLineErrorsAreTwo) {
  CaptureStdout();
  char program[] = "floorbench", help[] = "--help";
  char* argv[] = {program, help, nullptr};
  EXPECT_EQ(cli::Main(2, argv), 0);
  const std::string text = GetCapturedStdout();
  for (const char* command :
       {"demo", "calibrate", "render", "eval", "experiment", "sweep", "dataset", "preview",
        "noise-profile", "scenegen", "segment", "methods", "calibrate-r1", "homography"}) {
    EXPECT_NE(text.find(command), std::string::npos) << command << " missing from\n" << text;
  }

  CaptureStderr();
  EXPECT_EQ(cli::Run({}), 2);                             // no subcommand
  EXPECT_EQ(cli::Run({"no-such-command"}), 2);            // unknown subcommand
  EXPECT_EQ(cli::Run({"demo", "--repeats", "0"}), 2);     // out of range
  EXPECT_EQ(cli::Run({"demo", "--repeats", "many"}), 2);  // not a number
  EXPECT_EQ(cli::Run({"segment", "--method", "a9", "--depth", "d.png", "--labels", "l.png"}), 2);
  EXPECT_EQ(cli::Run({"dataset"}), 2);  // list or make missing
  const std::string errors = GetCapturedStderr();
  EXPECT_NE(errors.find("--repeats"), std::string::npos) << errors;
}

TEST_F(CliInProcessTest, DemoWritesASummaryOfEveryMethodOnBothFrames) {
  CaptureStdout();
  const int code = cli::Run({"demo", "--out", Path("demo"), "--repeats", "1"});
  const std::string table = GetCapturedStdout();
  ASSERT_EQ(code, 0) << table;
  ASSERT_TRUE(fs::is_regular_file(Path("demo/summary.json")));
  std::ifstream in(Path("demo/summary.json"));
  const nlohmann::json summary = nlohmann::json::parse(in);
  std::set<std::pair<std::string, std::string>> runs;
  for (const nlohmann::json& result : summary.at("results")) {
    runs.emplace(result.at("frame").get<std::string>(), result.at("method").get<std::string>());
  }
  std::set<std::pair<std::string, std::string>> expected;
  for (const char* frame : {"level", "rolled"}) {
    for (const char* method : {"a1", "a2", "a3", "vdisp", "plane"}) expected.emplace(frame, method);
  }
  EXPECT_EQ(runs, expected);
  EXPECT_EQ(summary.at("results").size(), 10u);
  EXPECT_NE(table.find("summary.json"), std::string::npos) << table;
}

TEST_F(CliInProcessTest, SegmentWritesLabelsAndReportsEachRun) {
  const std::string depth = WriteFrame("frame.png");
  // Two commands in one process: nothing of the first run carries into the second.
  for (const std::string method : {"plane", "a2"}) {
    const std::string labels = Path(method + "_labels.png");
    CaptureStdout();
    const int code =
        cli::Run({"segment", "--method", method, "--depth", depth, "--labels", labels});
    const std::string out = GetCapturedStdout();
    ASSERT_EQ(code, 0) << method << ": " << out;
    const nlohmann::json report = nlohmann::json::parse(out);
    EXPECT_EQ(report.at("method"), method);
    EXPECT_EQ(report.at("status"), "ok");
    EXPECT_EQ(report.at("file"), depth);
    const cv::Mat written = cv::imread(labels, cv::IMREAD_UNCHANGED);
    ASSERT_EQ(written.type(), CV_8UC1) << labels;
    EXPECT_EQ(written.cols, 640);
    EXPECT_EQ(written.rows, 480);
    EXPECT_GT(cv::countNonZero(written == 1), 100000) << method;  // mostly floor
  }
}

TEST_F(CliInProcessTest, MissingDepthFileIsBadInputNotAnException) {
  int code = -1;
  CaptureStderr();
  EXPECT_NO_THROW(code = cli::Run({"segment", "--method", "a2", "--depth", Path("missing.png"),
                                   "--labels", Path("labels.png")}));
  const std::string err = GetCapturedStderr();
  EXPECT_EQ(code, 2) << err;
  EXPECT_EQ(err.rfind("floorbench: error: ", 0), 0u) << err;
  EXPECT_NE(err.find("missing.png"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(Path("labels.png")));
}

}  // namespace
}  // namespace floorbench
