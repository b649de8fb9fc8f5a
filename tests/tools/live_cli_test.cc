// floorbench live, play and export fakenect as a user runs them: the simulator and Debian's
// fakenect as sources, recordings that play back to the same labels, and clear failures.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <sstream>

#include "core/depth_io.h"
#include "core/kinect_raw.h"
#include "hw/recorder.h"
#include "tests/testing/cli.h"

namespace floorbench {
namespace {

namespace fs = std::filesystem;

class LiveCliTest : public test::CliTestBase {
 protected:
  static std::vector<nlohmann::json> Lines(const std::string& out) {
    std::vector<nlohmann::json> lines;
    std::stringstream in(out);
    std::string line;
    while (std::getline(in, line)) lines.push_back(nlohmann::json::parse(line));
    return lines;
  }
  static bool SameImages(const std::string& a, const std::string& b) {
    std::vector<std::string> files_a, files_b;
    for (const auto& e : fs::directory_iterator(a)) files_a.push_back(e.path().filename());
    for (const auto& e : fs::directory_iterator(b)) files_b.push_back(e.path().filename());
    std::sort(files_a.begin(), files_a.end());
    std::sort(files_b.begin(), files_b.end());
    if (files_a != files_b || files_a.empty()) return false;
    for (const std::string& f : files_a) {
      const LabelImage x = ReadLabels(a + "/" + f), y = ReadLabels(b + "/" + f);
      if (x.size() != y.size() || cv::norm(x, y, cv::NORM_INF) != 0) return false;
    }
    return true;
  }
};

TEST_F(LiveCliTest, TheSimulatorLiveRecordsARunThatPlaysBackToTheSameLabels) {
  const test::Outcome live =
      Floorbench("live --source sim:dataset1 --frames 3 --method a2 --record " + Path("rec") +
                 " --labels " + Path("live_labels"));
  ASSERT_EQ(live.code, 0) << live.err;
  const auto lines = Lines(live.out);
  ASSERT_EQ(lines.size(), 3u) << live.out;
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(lines[i]["frame"], i);
    EXPECT_EQ(lines[i]["status"], "ok") << lines[i].dump();
    EXPECT_GT(lines[i]["ground"].get<double>(), 0.2);  // the lab's floor fills the lower image
  }
  EXPECT_NE(live.err.find("3 frames"), std::string::npos) << live.err;
  const hw::Recording recording = hw::ReadRecording(Path("rec"));
  EXPECT_TRUE(recording.complete);
  EXPECT_EQ(recording.end, "frames");
  ASSERT_EQ(recording.frames.size(), 3u);
  EXPECT_TRUE(recording.source.colour_intrinsics);

  const test::Outcome play =
      Floorbench("play " + Path("rec") + " --method a2 --labels " + Path("play_labels"));
  ASSERT_EQ(play.code, 0) << play.err;
  EXPECT_EQ(Lines(play.out).size(), 3u);
  EXPECT_TRUE(SameImages(Path("live_labels"), Path("play_labels")));
}

// --show without a reachable display runs on without a window and says why: Qt would abort.
TEST_F(LiveCliTest, ShowWithoutADisplayRunsWithoutAWindow) {
  const std::string args = " live --source sim:dataset1 --frames 2 --method a2 --show";
  const test::Outcome silent =
      test::RunCommand(std::string("DISPLAY=:4242 ") + FLOORBENCH_BIN, args, dir_.string());
  ASSERT_EQ(silent.code, 0) << silent.err;
  EXPECT_EQ(Lines(silent.out).size(), 2u);
  EXPECT_NE(silent.err.find("--show: display :4242 does not answer"), std::string::npos)
      << silent.err;
  const test::Outcome none = test::RunCommand(
      std::string("env -u DISPLAY -u WAYLAND_DISPLAY ") + FLOORBENCH_BIN, args, dir_.string());
  ASSERT_EQ(none.code, 0) << none.err;
  EXPECT_EQ(Lines(none.out).size(), 2u);
  EXPECT_NE(none.err.find("--show: no display (DISPLAY unset)"), std::string::npos) << none.err;
}

// Starts `live ARGS` in the background, waits (at most 60 s) for its first JSON line, then sends
// it `signal`, as Ctrl-C or a process manager would mid-run.
test::Outcome SignalledRun(const std::string& dir, const std::string& args,
                           const std::string& signal) {
  const std::string out = dir + "/live_" + signal + ".out", err = dir + "/live_" + signal + ".err";
  const std::string script = std::string("sh -c '") + FLOORBENCH_BIN + " live " + args + " >" +
                             out + " 2>" + err + " & pid=$!; i=0; while [ ! -s " + out +
                             " ] && [ $i -lt 600 ]; do sleep 0.1; i=$((i+1)); done; kill -" +
                             signal + " $pid; wait $pid'";
  const int status = std::system(script.c_str());
  test::Outcome run;
  run.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.out = test::Slurp(out);
  run.err = test::Slurp(err);
  return run;
}

TEST_F(LiveCliTest, CtrlCClosesTheRecordingCleanly) {
  // The trajectory has 300 frames: the signal comes long before its end.
  const test::Outcome live = SignalledRun(
      dir_.string(), "--source sim:dataset1 --no-colour --record " + Path("rec"), "INT");
  EXPECT_EQ(live.code, 0) << live.err;
  EXPECT_NE(live.err.find("interrupted"), std::string::npos) << live.err;
  const hw::Recording recording = hw::ReadRecording(Path("rec"));
  EXPECT_TRUE(recording.complete);
  EXPECT_EQ(recording.end, "interrupted");
  EXPECT_GE(recording.frames.size(), 1u);
  EXPECT_LT(recording.frames.size(), 300u);
  EXPECT_EQ(Lines(live.out).size(), recording.frames.size());

  // A recording is evaluated like a dataset without labels, with its own intrinsics.
  const test::Outcome eval =
      Floorbench("eval --dataset " + Path("rec") + " --method a2 --out " + Path("report"));
  ASSERT_EQ(eval.code, 0) << eval.err;
  const auto metrics = nlohmann::json::parse(test::Slurp(Path("report/metrics.json")));
  EXPECT_EQ(metrics["frames"].get<std::size_t>(), recording.frames.size());

  // SIGTERM (a robot's process manager stopping it) ends the run the same way.
  const test::Outcome term = SignalledRun(
      dir_.string(), "--source sim:dataset1 --no-colour --record " + Path("rec_term"), "TERM");
  EXPECT_EQ(term.code, 0) << term.err;
  EXPECT_EQ(hw::ReadRecording(Path("rec_term")).end, "interrupted");
}

TEST_F(LiveCliTest, IntrinsicsOfAnotherSizeStopTheRunBeforeAnyOutput) {
  ASSERT_EQ(Floorbench("dataset make dataset1 --frames 2 --scale 0.25 --out " + Path("ds")).code,
            0);
  // The dataset is 160x120; Kinect-sized intrinsics do not fit it.
  WriteText("k.yaml",
            "%YAML:1.0\n---\nfx: 580\nfy: 580\ncx: 319.5\ncy: 239.5\nwidth: 640\nheight: 480\n");
  ExpectBadInput(Floorbench("play " + Path("ds") + " --intrinsics " + Path("k.yaml") +
                            " --record " + Path("rec") + " --labels " + Path("labels")),
                 "intrinsics");
  EXPECT_FALSE(fs::exists(Path("rec")));
  EXPECT_FALSE(fs::exists(Path("labels")));
}

TEST_F(LiveCliTest, FakenectServesTheExportedDumpThroughTheFreenectSource) {
  ASSERT_EQ(Floorbench("dataset make dataset1 --frames 4 --out " + Path("ds")).code, 0);
  const test::Outcome exported = Floorbench("export fakenect " + Path("ds") + " " + Path("dump"));
  ASSERT_EQ(exported.code, 0) << exported.err;
  const std::string env = "env FAKENECT_PATH=" + Path("dump") +
                          " LD_LIBRARY_PATH=" FLOORBENCH_FAKENECT_DIR " " FLOORBENCH_BIN;
  const test::Outcome live = test::RunCommand(
      env, "live --source freenect --no-colour --record " + Path("rec"), dir_.string());
  ASSERT_EQ(live.code, 0) << live.err;
  EXPECT_EQ(Lines(live.out).size(), 4u);
  const hw::Recording recording = hw::ReadRecording(Path("rec"));
  ASSERT_EQ(recording.frames.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d.png", i);
    const cv::Mat1w served = ReadDepthCounts(Path("rec/") + recording.frames[i].depth);
    const cv::Mat1w expected =
        KinectRawToMillimetres(MillimetresToKinectRaw(ReadDepthCounts(Path("ds/depth/") + name)));
    EXPECT_EQ(cv::norm(served, expected, cv::NORM_INF), 0) << "frame " << i;
  }
}

TEST_F(LiveCliTest, NoDeviceIsOneClearLine) {
  ExpectBadInput(Floorbench("live --source openni2 --frames 1"), "docs/hardware.md");
  ExpectBadInput(Floorbench("live --source freenect --frames 1"), "docs/hardware.md");
  ExpectBadInput(Floorbench("live --source sim:no_such_recipe"), "no_such_recipe");
  ExpectBadInput(Floorbench("play " + Path("missing.oni")), "missing.oni");
  ExpectBadInput(Floorbench("live --source bogus:1"), "bogus:1");
}

TEST_F(LiveCliTest, OutputsThatCannotBeWrittenStopBeforeTheFirstFrame) {
  fs::create_directories(Path("busy"));
  WriteText("busy/keep.txt", "mine");
  ExpectBadInput(Floorbench("live --source sim:dataset1 --frames 1 --record " + Path("busy")),
                 "busy");
  EXPECT_EQ(test::Slurp(Path("busy/keep.txt")), "mine");
  ExpectBadInput(Floorbench("live --source sim:dataset1 --frames 1 --record-oni " + Path("x.oni")),
                 "only OpenNI2");
  EXPECT_FALSE(fs::exists(Path("x.oni")));
}

}  // namespace
}  // namespace floorbench
