// The floorbench command line as a user runs it: outputs, JSON, and every bad-input path.
#include "tests/testing/cli.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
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

using test::Outcome;

class CliTest : public test::TempDirTest {
 protected:
  std::string P(const std::string& name) const { return Path(name); }

  Outcome Floorbench(const std::string& args) const {
    return test::RunCommand(FLOORBENCH_BIN, args, dir_.string());
  }

  static std::string Slurp(const std::string& path) { return test::Slurp(path); }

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
  EXPECT_EQ(report["options"]["threshold"]["mode"], "auto");
  // The self-calibrated band reports the spread it fitted: a 0.6 m rig sees floor over 1-4 m.
  ASSERT_TRUE(report.contains("ground_spread"));
  EXPECT_GE(report["ground_spread"]["bins"]["rows"].size(), 4u);
  EXPECT_GT(report["ground_spread"]["samples"].get<int>(), 1000);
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
  ExpectBadInput(Floorbench(seg + P("truncated.png")), "truncated.png", "corrupt PNG (chunk");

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

// A floor quad as a .gltf with its .bin.
class RenderTest : public CliTest {
 protected:
  // A 20 m floor quad at height y; with floor_y set, the scene says that is the floor.
  std::string Room(const std::string& name = "room", float y = 0.f, bool floor_y = false) const {
    const float f = 10.f;
    const float positions[] = {-f, y, -f, f, y, -f, f, y, f, -f, y, f};
    const std::uint16_t indices[] = {0, 2, 1, 0, 3, 2};
    {
      std::ofstream bin(P(name + ".bin"), std::ios::binary);
      bin.write(reinterpret_cast<const char*>(positions), sizeof positions);
      bin.write(reinterpret_cast<const char*>(indices), sizeof indices);
    }
    const std::string extras =
        floor_y ? R"(, "extras": {"floor_y": )" + std::to_string(y) + "}" : std::string();
    WriteText(name + ".gltf", R"({
      "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0])" +
                                  extras + R"(}],
      "nodes": [{"name": "floor", "mesh": 0}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
      "buffers": [{"uri": ")" + name +
                                  R"(.bin", "byteLength": 60}],
      "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                      {"buffer": 0, "byteOffset": 48, "byteLength": 12}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "type": "VEC3", "count": 4},
                    {"bufferView": 1, "componentType": 5123, "type": "SCALAR", "count": 6}]})");
    return P(name + ".gltf");
  }
};

TEST_F(RenderTest, RendersADatasetThatSegmentReads) {
  const std::string scene = Room();
  WriteText("traj.json", R"({"type": "static", "poses": [{"x": 0, "z": 0, "yaw": 0},
                                                         {"x": 1, "z": 2, "yaw": 90}]})");
  Outcome run = Floorbench("render --scene " + scene + " --height 0.7 --pitch 30 --trajectory " +
                           P("traj.json") + " --sensor none --out " + P("ds"));
  ASSERT_EQ(run.code, 0) << run.err;
  const nlohmann::json sequence = nlohmann::json::parse(Slurp(P("ds/sequence.json")));
  ASSERT_EQ(sequence["frames"].size(), 2u);
  EXPECT_DOUBLE_EQ(sequence["frames"][1]["robot"]["yaw_deg"].get<double>(), 90.0);
  EXPECT_NEAR(sequence["frames"][1]["world_from_camera"][3].get<double>(), 1.0, 1e-12);
  EXPECT_NEAR(sequence["frames"][0]["ground_plane_in_camera"]["height_m"].get<double>(), 0.7,
              1e-12);
  // Exact depth at the bottom row is the closed-form floor depth.
  const cv::Mat gt = cv::imread(P("ds/depth_gt/000000.exr"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(gt.type(), CV_32FC1);
  const double phi = 30 * M_PI / 180;
  EXPECT_NEAR(gt.at<float>(479, 320),
              0.7 * 580 / ((479 - 239.5) * std::cos(phi) + 580 * std::sin(phi)), 1e-4);
  const cv::Mat labels = cv::imread(P("ds/labels/000001.png"), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(cv::countNonZero(labels == 1), cv::countNonZero(gt > 0));
  run = Floorbench("segment --method plane --depth " + P("ds/depth") + " --labels " + P("seg"));
  ASSERT_EQ(run.code, 0) << run.err;
  const nlohmann::json first = nlohmann::json::parse(run.out.substr(0, run.out.find('\n')));
  EXPECT_NEAR(first["model"]["height_m"].get<double>(), 0.7, 0.002);  // mm PNG rounding
  EXPECT_NEAR(first["model"]["pitch_deg"].get<double>(), 30, 0.05);
  // The RGB camera: Kinect colour intrinsics, 2.5 cm along the depth camera's x axis.
  const cv::Mat rgb = cv::imread(P("ds/rgb/000001.png"), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(rgb.type(), CV_8UC3);
  EXPECT_EQ(rgb.cols, 640);
  EXPECT_GT(cv::mean(rgb.rowRange(400, 480))[1], 60);  // the lit floor
  EXPECT_EQ(sequence["rgb_camera"]["fx"].get<double>(), 525);
  EXPECT_GT(sequence["rgb_camera"]["exposure_used"].get<double>(), 0);
  Eigen::Matrix4d world_from_camera, world_from_rgb;
  for (int i = 0; i < 16; ++i) {
    world_from_camera(i / 4, i % 4) = sequence["frames"][1]["world_from_camera"][i];
    world_from_rgb(i / 4, i % 4) = sequence["frames"][1]["world_from_rgb"][i];
  }
  const Eigen::Vector4d rgb_in_depth = world_from_camera.inverse() * world_from_rgb.col(3);
  EXPECT_TRUE(rgb_in_depth.isApprox(Eigen::Vector4d(0.025, 0, 0, 1), 1e-9));
}

TEST_F(RenderTest, RigHeightCountsFromTheScenesFloor) {
  const std::string raised = Room("raised", 0.75f, true);
  ASSERT_EQ(Floorbench("render --scene " + raised +
                       " --height 0.5 --pitch 30 --sensor none --no-rgb --out " + P("raised"))
                .code,
            0);
  const nlohmann::json sequence = nlohmann::json::parse(Slurp(P("raised/sequence.json")));
  EXPECT_NEAR(sequence["frames"][0]["world_from_camera"][7].get<double>(), 1.25, 1e-12);
  EXPECT_NEAR(sequence["frames"][0]["ground_plane_in_camera"]["height_m"].get<double>(), 0.5,
              1e-12);
  const cv::Mat gt = cv::imread(P("raised/depth_gt/000000.exr"), cv::IMREAD_UNCHANGED);
  const double phi = 30 * M_PI / 180;
  EXPECT_NEAR(gt.at<float>(479, 320),
              0.5 * 580 / ((479 - 239.5) * std::cos(phi) + 580 * std::sin(phi)), 1e-4);
}

// A first frame that sees nothing must not fix the exposure: the next lit frame sets it.
TEST_F(RenderTest, ADarkFirstFrameLeavesTheExposureOpen) {
  const std::string scene = Room();
  WriteText("away.json", R"({"type": "static", "poses": [{"x": 1000, "z": 0, "yaw": 0},
                                                         {"x": 0, "z": 0, "yaw": 0}]})");
  ASSERT_EQ(Floorbench("render --scene " + scene + " --trajectory " + P("away.json") +
                       " --sensor none --out " + P("dark"))
                .code,
            0);
  const nlohmann::json sequence = nlohmann::json::parse(Slurp(P("dark/sequence.json")));
  EXPECT_NE(sequence["rgb_camera"]["exposure_used"].get<double>(), 1.0);
  const cv::Mat lit = cv::imread(P("dark/rgb/000001.png"));
  EXPECT_LT(cv::mean(lit.rowRange(400, 480))[1], 250);  // not blown out
  EXPECT_GT(cv::mean(lit.rowRange(400, 480))[1], 60);
}

TEST_F(RenderTest, RigFileSetsTheRgbCameraAndNoRgbSkipsIt) {
  const std::string scene = Room();
  WriteText("rig.json", R"({"height_m": 0.5, "pitch_deg": 15,
                            "rgb_camera": {"width": 320, "height": 240, "fx": 262.5, "fy": 262.5,
                                           "cx": 159.5, "cy": 119.5, "noise_sigma": 0}})");
  ASSERT_EQ(
      Floorbench("render --scene " + scene + " --rig " + P("rig.json") + " --out " + P("small"))
          .code,
      0);
  EXPECT_EQ(cv::imread(P("small/rgb/000000.png")).cols, 320);
  // A rig value out of range is fine when the command line overrides it.
  WriteText("tall.json", R"({"height_m": 12, "pitch_deg": 15})");
  EXPECT_EQ(Floorbench("render --scene " + scene + " --rig " + P("tall.json") +
                       " --height 0.5 --no-rgb --out " + P("tall"))
                .code,
            0);
  ExpectBadInput(Floorbench("render --scene " + scene + " --rig " + P("tall.json") +
                            " --no-rgb --out " + P("tall2")),
                 "tall.json", "height_m");
  ASSERT_EQ(Floorbench("render --scene " + scene + " --no-rgb --out " + P("none")).code, 0);
  EXPECT_FALSE(fs::exists(P("none/rgb")));
  EXPECT_FALSE(nlohmann::json::parse(Slurp(P("none/sequence.json"))).contains("rgb_camera"));
  ExpectBadInput(Floorbench("render --scene " + scene + " --out " + P("slash") + "/ --rig " +
                            WriteText("typo.json", R"({"pitch": 20})")),
                 "typo.json", "pitch");
  EXPECT_FALSE(fs::exists(P("slash")));
  WriteText("bad_rig.json", R"({"rgb_camera": {"supersample": 0}})");
  ExpectBadInput(
      Floorbench("render --scene " + scene + " --rig " + P("bad_rig.json") + " --out " + P("bad")),
      "bad_rig.json", "supersample");
  EXPECT_FALSE(fs::exists(P("bad")));
}

TEST_F(RenderTest, SameSeedSameBytesAndBadInputs) {
  const std::string scene = Room();
  const std::string common = "render --scene " + scene + " --height 0.6 --pitch 20 --frames 2 ";
  ASSERT_EQ(Floorbench(common + "--seed 5 --out " + P("a")).code, 0);
  ASSERT_EQ(Floorbench(common + "--seed 5 --out " + P("b")).code, 0);
  ASSERT_EQ(Floorbench(common + "--seed 6 --out " + P("c")).code, 0);
  EXPECT_EQ(Slurp(P("a/depth/000001.png")), Slurp(P("b/depth/000001.png")));
  EXPECT_NE(Slurp(P("a/depth/000001.png")), Slurp(P("c/depth/000001.png")));
  EXPECT_EQ(Slurp(P("a/rgb/000001.png")), Slurp(P("b/rgb/000001.png")));
  EXPECT_NE(Slurp(P("a/rgb/000001.png")), Slurp(P("c/rgb/000001.png")));
  ExpectBadInput(Floorbench(common + "--out " + P("a")), "a", "not empty");
  WriteText("broken.gltf",
            "{\"asset\": {\"version\": \"2.0\"}, \"buffers\": [{\"uri\": "
            "\"../outside.bin\", \"byteLength\": 4}]}");
  ExpectBadInput(Floorbench("render --scene " + P("broken.gltf") + " --out " + P("d")),
                 "broken.gltf", "");
  EXPECT_FALSE(fs::exists(P("d")));
  ExpectBadInput(Floorbench(common + "--sensor " + P("nosuch.json") + " --out " + P("e")),
                 "nosuch.json", "no such sensor model");
}

TEST_F(CliTest, TumFoldersAreReadInListOrderAtFiveThousandPerMetre) {
  CameraPose pose;
  pose.height_m = 0.6;
  pose.pitch_deg = 25;
  fs::create_directories(P("tum/depth"));
  const AnalyticFrame frame = RenderAnalytic(DemoScene(), pose, KinectV1DepthIntrinsics());
  for (const char* name : {"2.5.png", "1.5.png"}) {
    WriteDepthPng(frame.depth, P(std::string("tum/depth/") + name), 5000.0);
  }
  WriteText("tum/depth.txt",
            "# depth maps\n# timestamp filename\n2.5 depth/2.5.png\n"
            "1.5 depth/1.5.png\n");
  const Outcome run =
      Floorbench("segment --method plane --depth " + P("tum") + " --labels " + P("out"));
  ASSERT_EQ(run.code, 0) << run.err;
  const nlohmann::json first = nlohmann::json::parse(run.out.substr(0, run.out.find('\n')));
  EXPECT_NE(first["file"].get<std::string>().find("2.5.png"), std::string::npos);  // list order
  EXPECT_NEAR(first["model"]["height_m"].get<double>(), 0.6, 0.01);
  WriteText("tum/depth.txt", "1 ../escape.png\n");
  ExpectBadInput(Floorbench("segment --method a2 --depth " + P("tum") + " --labels " + P("o2")),
                 "depth.txt", "outside the folder");
}

TEST_F(CliTest, NoiseProfileFollowsNguyen) {
  const Outcome run = Floorbench("noise-profile --out " + P("noise.csv"));
  ASSERT_EQ(run.code, 0) << run.err;
  std::istringstream csv(Slurp(P("noise.csv")));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "z_m,sigma_sim_m,mean_sim_m,sigma_nguyen_m,step_m");
  int rows = 0;
  while (std::getline(csv, line)) {
    double z, sim, mean, nguyen, step;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf", &z, &sim, &mean, &nguyen, &step), 5);
    if (z >= 1.5) {
      EXPECT_NEAR(sim, nguyen, 0.1 * nguyen) << z;
    }
    EXPECT_NEAR(step, z * z / (8 * 580 * 0.075), 1e-6 * step);
    ++rows;
  }
  EXPECT_GE(rows, 15);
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
