// `floorbench calibrate-r1` as a user runs it: a rendered image of the bundled checkerboard scene
// in, R1.json (against the camera pose's truth) and the overlay out; bad inputs fail with one line
// and leave nothing behind.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "core/camera.h"
#include "core/ground_homography.h"
#include "core/r1_calibration.h"
#include "sim/gltf_loader.h"
#include "sim/raycaster.h"
#include "sim/rgb_camera.h"
#include "tests/testing/cli.h"

namespace floorbench {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

// The bundled board's top surface: scenes/checkerboard_floor.json's board is 2 mm thick.
constexpr double kBoardTopY = 0.002;

// mono_checkerboard's view (scenes/recipes/mono_checkerboard.json: height 0.6, pitch 25) of the
// bundled board, rendered as a dataset's RGB frame, and the truth of its RGB camera.
struct BoardView {
  cv::Mat3b image;
  LevelRotation truth;
  CameraIntrinsics k;
};

const BoardView& View() {
  static const BoardView view = [] {
    const sim::Scene scene =
        sim::LoadGltfScene(std::string(FLOORBENCH_SCENES_DIR) + "/checkerboard_floor.glb");
    const sim::RayCaster caster(scene);
    const sim::RgbCamera camera;
    const Eigen::Isometry3d world_from_rgb =
        CameraPose::FromRig(0.6, 25, 0).WorldFromCamera() * camera.DepthFromRgb();
    const cv::Mat3f radiance = sim::RenderRadiance(caster, camera, world_from_rgb, scene.lights);
    BoardView v;
    v.image = sim::ExposeRgb(radiance, sim::FrameExposure(camera, radiance), camera.noise_sigma, 6);
    v.truth = LevelRotationOfPose(world_from_rgb, kBoardTopY);
    v.k = camera.intrinsics;
    return v;
  }();
  return view;
}

class CalibrateR1CliTest : public test::CliTestBase {
 protected:
  void SetUp() override {
    CliTestBase::SetUp();
    image_ = Path("board.png");
    ASSERT_TRUE(cv::imwrite(image_, View().image));
    intrinsics_ = Path("rgb_intrinsics.yaml");
    WriteIntrinsics(View().k, intrinsics_);
  }

  std::string Args(const std::string& image, const std::string& intrinsics) const {
    return "calibrate-r1 --image " + image + " --board 8x5 --square 0.1 --intrinsics " +
           intrinsics + " --out " + Path("R1.json") + " --overlay " + Path("overlay.png");
  }

  void ExpectR1(const test::Outcome& run) const {
    ASSERT_EQ(run.code, 0) << run.err;
    ASSERT_EQ(std::count(run.out.begin(), run.out.end(), '\n'), 1) << run.out;
    const Json summary = Json::parse(run.out);
    EXPECT_EQ(summary["corners"], 40);
    EXPECT_LT(summary["reprojection_rms_px"].get<double>(), 0.5);
    const LevelRotation r1 = ReadR1(Path("R1.json"));
    const LevelRotation& truth = View().truth;
    EXPECT_NEAR(r1.PitchDeg(), truth.PitchDeg(), 0.2);
    EXPECT_NEAR(r1.RollDeg(), truth.RollDeg(), 0.2);
    ASSERT_TRUE(r1.height_m.has_value());
    EXPECT_NEAR(*r1.height_m, *truth.height_m, 0.005);
    EXPECT_DOUBLE_EQ(summary["pitch_deg"].get<double>(), r1.PitchDeg());
    EXPECT_DOUBLE_EQ(summary["height_m"].get<double>(), *r1.height_m);
  }

  // Exit 2 with one line naming `what`, and neither output written.
  void ExpectRefused(const std::string& args, const std::string& what) const {
    const test::Outcome run = Floorbench(args);
    ExpectBadInput(run, what);
    EXPECT_FALSE(fs::exists(Path("R1.json")));
    EXPECT_FALSE(fs::exists(Path("overlay.png")));
  }

  // The camera's fx, fy, cx, cy without width and height.
  std::string SizelessIntrinsics() const {
    const CameraIntrinsics& k = View().k;
    return WriteText(
        "k.yaml", "%YAML:1.0\n---\nfx: " + std::to_string(k.fx) + "\nfy: " + std::to_string(k.fy) +
                      "\ncx: " + std::to_string(k.cx) + "\ncy: " + std::to_string(k.cy) + "\n");
  }

  std::string image_, intrinsics_;
};

TEST_F(CalibrateR1CliTest, WritesR1AndTheOverlay) {
  ExpectR1(Floorbench(Args(image_, intrinsics_)));
  const cv::Mat overlay = cv::imread(Path("overlay.png"));
  ASSERT_FALSE(overlay.empty());
  EXPECT_EQ(overlay.size(), View().image.size());
  EXPECT_GT(cv::norm(overlay, View().image, cv::NORM_L1), 0);  // corners drawn on it
}

TEST_F(CalibrateR1CliTest, TakesGreyJpegsAndIntrinsicsWithoutASize) {
  cv::Mat grey;
  cv::cvtColor(View().image, grey, cv::COLOR_BGR2GRAY);
  const std::string jpeg = Path("board.jpg");
  ASSERT_TRUE(cv::imwrite(jpeg, grey, {cv::IMWRITE_JPEG_QUALITY, 95}));
  ExpectR1(Floorbench(Args(jpeg, SizelessIntrinsics())));
}

TEST_F(CalibrateR1CliTest, RefusesBadInputsWithOneLine) {
  ExpectRefused(Args(Path("missing.png"), intrinsics_), "missing.png: file not found");
  const std::string corrupt = WriteText("corrupt.png", "not a PNG");
  ExpectRefused(Args(corrupt, intrinsics_), "corrupt.png: not a PNG file");
  // A floor without a board (the core tests try the wrong size on a board: a slow search).
  const std::string blank = Path("blank.png");
  ASSERT_TRUE(cv::imwrite(blank, cv::Mat3b(240, 320, cv::Vec3b(90, 100, 110))));
  ExpectRefused(Args(blank, SizelessIntrinsics()),
                "blank.png: no checkerboard of 8x5 inner corners");
  ExpectRefused(Args(image_, Path("missing.yaml")), "missing.yaml: file not found");
  CameraIntrinsics half = View().k;
  half.width /= 2;
  half.height /= 2;
  WriteIntrinsics(half, Path("half.yaml"));
  ExpectRefused(Args(image_, Path("half.yaml")), "the image is 640x480 but");
  // Upside down, the floor lies above the camera: no R1.
  cv::Mat3b flipped;
  cv::rotate(View().image, flipped, cv::ROTATE_180);
  const std::string upside_down = Path("upside_down.png");
  ASSERT_TRUE(cv::imwrite(upside_down, flipped));
  ExpectRefused(Args(upside_down, intrinsics_), "below the plane");
  ExpectRefused("calibrate-r1 --image " + image_ + " --board 8x5 --square 0 --intrinsics " +
                    intrinsics_ + " --out " + Path("R1.json"),
                "--square: must be > 0");
  ExpectRefused("calibrate-r1 --image " + image_ + " --board 8x5 --square 0.1 --intrinsics " +
                    intrinsics_ + " --out " + image_,
                "--out names the input image");
  EXPECT_TRUE(fs::exists(image_));
}

}  // namespace
}  // namespace floorbench
