// Every detector of the registry through segment, eval and a one-cell sweep, run in process; a
// detector registered only here, in a test file, appears in all of them like the built-in ones.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "core/analytic_scene.h"
#include "core/depth_io.h"
#include "core/metrics.h"
#include "tests/testing/temp_dir_test.h"
#include "tools/floorbench/cli.h"
#include "tools/floorbench/detectors/typed.h"

namespace floorbench {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

// The test's own detector: every pixel with depth is ground.
struct AllGroundOptions {
  ThresholdOptions threshold;
  void Check() const { CheckGroup("threshold", threshold); }
};

template <typename V>
void Fields(V& v, AllGroundOptions& o) {
  Nested(v, "threshold", o.threshold);
}

detectors::DetectorInfo AllGroundInfo() {
  detectors::DetectorInfo info{.name = "all_ground",
                               .title = "every pixel is ground (test)",
                               .order = 1000,
                               .threshold_unit = "m of depth",
                               .default_grid = "0.1,0.2",
                               .fit_rms_unit = "m"};
  detectors::DepthMethod<AllGroundOptions, SegmentationResult> m;
  m.detect = [](const DepthImage& depth, const CameraIntrinsics&, const AllGroundOptions&,
                const detectors::Calibration&) {
    SegmentationResult r;
    r.labels = LabelImage(depth.size(), ToByte(Label::kInvalid));
    r.labels.setTo(ToByte(Label::kGround), depth > 0.f);
    return r;
  };
  m.model = [](const SegmentationResult&, const detectors::Calibration&) {
    return Json{{"model", {{"formula", "ground everywhere"}}}, {"fit_rms_m", 0.0}};
  };
  return detectors::DepthDetector(std::move(info), AllGroundOptions{}, m);
}

const bool kRegistered = detectors::Register(AllGroundInfo());

int Floorbench(const std::vector<std::string>& args) {
  ::testing::internal::CaptureStdout();
  const int code = cli::Run(args);
  ::testing::internal::GetCapturedStdout();
  return code;
}

class RegistryCliTest : public test::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    CameraPose pose;
    pose.height_m = 0.6;
    pose.pitch_deg = 25;
    const CameraIntrinsics k = KinectV1DepthIntrinsics();
    frame_ = RenderAnalytic(DemoScene(), pose, k);
    AddKinectNoise({}, k, &frame_.depth);
    AnalyticScene floor_only;
    AnalyticFrame ground = RenderAnalytic(floor_only, pose, k);
    for (const char* sub : {"ds/depth", "ds/labels", "ds/ground_only/depth"}) {
      fs::create_directories(Path(sub));
    }
    WriteDepthPng(frame_.depth, Path("ds/depth/000000.png"));
    WriteImageAtomic(frame_.labels, Path("ds/labels/000000.png"));
    WriteDepthPng(ground.depth, Path("ds/ground_only/depth/000000.png"));
    // What the detectors see: the frame as read back from millimetres.
    frame_.depth = ReadDepth(Path("ds/depth/000000.png"));
  }
  // What the test detector must label: ground wherever there is depth.
  LabelImage AllGround() const {
    LabelImage all(frame_.depth.size(), ToByte(Label::kGround));
    all.setTo(ToByte(Label::kInvalid), frame_.depth <= 0.f);
    return all;
  }
  AnalyticFrame frame_;
};

// The detectors segment, eval and sweep run: those of depth frames.
std::vector<detectors::DetectorInfo> DepthDetectors() {
  std::vector<detectors::DetectorInfo> depth;
  for (const detectors::DetectorInfo& d : detectors::Detectors()) {
    if (d.input == detectors::InputKind::kDepthFrame) depth.push_back(d);
  }
  return depth;
}

TEST_F(RegistryCliTest, TheTestDetectorIsRegisteredBesideTheBuiltIns) {
  std::vector<std::string> names;
  for (const detectors::DetectorInfo& d : detectors::Detectors()) names.push_back(d.name);
  EXPECT_EQ(names, (std::vector<std::string>{"a1", "a2", "a3", "vdisp", "plane", "homography",
                                             "all_ground"}));
  EXPECT_EQ(Floorbench({"methods", "all_ground"}), 0);
  EXPECT_EQ(Floorbench({"methods", "no_such"}), 2);
}

TEST_F(RegistryCliTest, EveryDetectorSegmentsAndEvaluates) {
  const std::string frame = Path("ds/depth/000000.png");
  ASSERT_EQ(Floorbench({"calibrate", "--method", "a1", "--depth",
                        Path("ds/ground_only/depth/000000.png"), "--out", Path("ref.json")}),
            0);
  for (const detectors::DetectorInfo& d : DepthDetectors()) {
    SCOPED_TRACE(d.name);
    std::vector<std::string> segment = {"segment",  "--method",           d.name, "--depth", frame,
                                        "--labels", Path(d.name + ".png")};
    if (d.calibration) segment.insert(segment.end(), {"--reference", Path("ref.json")});
    EXPECT_EQ(Floorbench(segment), 0);
    const LabelImage labels = ReadLabels(Path(d.name + ".png"));
    ASSERT_EQ(labels.size(), frame_.depth.size());
    if (d.name == "all_ground") {
      EXPECT_EQ(cv::countNonZero(labels != AllGround()), 0);
    } else {
      EXPECT_GT(ScoreLabels(labels, frame_.labels).Accuracy(), 0.9);
    }

    ASSERT_EQ(Floorbench({"eval", "--dataset", Path("ds"), "--method", d.name, "--out",
                          Path("eval_" + d.name)}),
              0);
    std::ifstream in(Path("eval_" + d.name + "/metrics.json"));
    const Json metrics = Json::parse(in);
    EXPECT_EQ(metrics["method"], d.name);
    EXPECT_EQ(metrics["threshold_unit"], d.threshold_unit);
    EXPECT_EQ(metrics["options"]["threshold"]["mode"], "constant");  // grids are of constant bands
    EXPECT_EQ(metrics["options"]["threshold"]["constant"], metrics["best_threshold"]);
    EXPECT_GE(metrics["auc"].get<double>(), 0.0);
    EXPECT_LE(metrics["auc"].get<double>(), 1.0);
    EXPECT_EQ(metrics.contains("calibration"), d.calibration.has_value());
    if (d.name == "all_ground") {
      // Ground everywhere: pooled accuracy is the truth's ground share of the scored pixels.
      EXPECT_DOUBLE_EQ(metrics["best"]["accuracy"].get<double>(),
                       ScoreLabels(AllGround(), frame_.labels).Accuracy());
      EXPECT_EQ(metrics["thresholds"], Json::array({0.1, 0.2}));
    }
  }
}

TEST_F(RegistryCliTest, OneCellSweepRunsEveryDetector) {
  std::string methods;
  for (const detectors::DetectorInfo& d : DepthDetectors()) {
    methods += (methods.empty() ? "\"" : ", \"") + d.name + "\"";
  }
  std::ofstream(Path("one.json")) << R"({"frames": 1, "scale": 0.25, "axes": {"scene": ["office"],
      "method": [)" + methods + "]}}";
  ASSERT_EQ(Floorbench({"sweep", Path("one.json"), "--db", Path("one.sqlite"), "--scenes",
                        FLOORBENCH_SCENES_DIR}),
            0);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(Path("one.sqlite").c_str(), &db), SQLITE_OK);
  sqlite3_stmt* s = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT method, status, accuracy, parameters FROM results", -1,
                               &s, nullptr),
            SQLITE_OK);
  std::map<std::string, int> rows;
  while (sqlite3_step(s) == SQLITE_ROW) {
    const std::string method = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
    ++rows[method];
    EXPECT_STREQ(reinterpret_cast<const char*>(sqlite3_column_text(s, 3)), "{}") << method;
    EXPECT_GT(sqlite3_column_double(s, 2), 0.5) << method;
  }
  sqlite3_finalize(s);
  sqlite3_close(db);
  for (const detectors::DetectorInfo& d : DepthDetectors()) {
    EXPECT_EQ(rows[d.name], 1) << d.name;
  }
  EXPECT_EQ(rows.size(), DepthDetectors().size());
}

}  // namespace
}  // namespace floorbench
