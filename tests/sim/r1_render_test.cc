// R1 from the bundled checkerboard scene as the RGB camera renders it (2x supersampled, sensor
// noise, the scene's lights), against the truth of the camera's pose.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/ground_homography.h"
#include "core/r1_calibration.h"
#include "sim/gltf_loader.h"
#include "sim/raycaster.h"
#include "sim/rgb_camera.h"

namespace floorbench::sim {
namespace {

namespace fs = std::filesystem;

// The scenes folder: FLOORBENCH_SCENES_DIR when the build defines it, else found from this source
// file's path or by walking up from the working folder and the test binary.
fs::path ScenesDir() {
#ifdef FLOORBENCH_SCENES_DIR
  return FLOORBENCH_SCENES_DIR;
#else
  const auto has_board = [](const fs::path& dir) {
    return fs::is_regular_file(dir / "scenes" / "checkerboard_floor.glb");
  };
  std::vector<fs::path> starts = {fs::path(__FILE__).parent_path(), fs::current_path()};
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) starts.push_back(exe.parent_path());
  for (fs::path dir : starts) {
    for (dir = fs::absolute(dir); !dir.empty(); dir = dir.parent_path()) {
      if (has_board(dir)) return dir / "scenes";
      if (dir == dir.root_path()) break;
    }
  }
  return "scenes";
#endif
}

// The bundled board (scenes/checkerboard_floor.json): 9 x 6 squares of 0.1 m, so 8 x 5 inner
// corners, centred 1.6 m ahead of the origin.
const BoardSpec kBoard{8, 5, 0.1};

class R1Render : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new Scene(LoadGltfScene((ScenesDir() / "checkerboard_floor.glb").string()));
    caster_ = new RayCaster(*scene_);
  }
  static void TearDownTestSuite() {
    delete caster_;
    delete scene_;
  }

  // The board's top surface, where the camera's height is measured from: a ray straight down
  // through the board's centre.
  static double BoardTopY() {
    CameraPose down = CameraPose::FromRig(1.0, 90.0);
    down.z_m = 1.6;
    const CameraIntrinsics k = KinectV1DepthIntrinsics();  // pixel (319.5, 239.5) is the axis
    const CastResult cast = caster_->Cast(k, down.WorldFromCamera());
    const double depth = cast.depth(239, 319);
    EXPECT_GT(depth, 0.9);
    return 1.0 - depth;
  }

  // What a dataset's RGB frame of this rig is: the RGB camera beside the depth camera, the
  // scene's lights, automatic exposure, noise.
  static cv::Mat3b Render(const RgbCamera& camera, const Eigen::Isometry3d& world_from_rgb,
                          std::uint32_t seed) {
    const cv::Mat3f radiance = RenderRadiance(*caster_, camera, world_from_rgb, scene_->lights);
    return ExposeRgb(radiance, FrameExposure(camera, radiance), camera.noise_sigma, seed);
  }

  static Scene* scene_;
  static RayCaster* caster_;
};

Scene* R1Render::scene_ = nullptr;
RayCaster* R1Render::caster_ = nullptr;

TEST_F(R1Render, TheBoardIsTwoMillimetresThick) { EXPECT_NEAR(BoardTopY(), 0.002, 1e-6); }

struct Rig {
  double height, pitch, roll;
};

TEST_F(R1Render, CalibratesFromTheRenderedBoard) {
  const double top = BoardTopY();
  const RgbCamera camera;
  ASSERT_EQ(camera.supersample, 2);
  ASSERT_GT(camera.noise_sigma, 0);
  // mono_checkerboard's rig first (scenes/recipes/mono_checkerboard.json), then others.
  const Rig rigs[] = {{0.6, 25, 0}, {0.5, 18, 3}, {0.8, 30, -2}, {0.7, 22, 1.5}};
  std::uint32_t seed = 6;
  for (const Rig& rig : rigs) {
    SCOPED_TRACE("height " + std::to_string(rig.height) + " pitch " + std::to_string(rig.pitch) +
                 " roll " + std::to_string(rig.roll));
    const Eigen::Isometry3d world_from_rgb =
        CameraPose::FromRig(rig.height, rig.pitch, rig.roll).WorldFromCamera() *
        camera.DepthFromRgb();
    const LevelRotation truth = LevelRotationOfPose(world_from_rgb, top);
    const cv::Mat3b image = Render(camera, world_from_rgb, seed++);
    const R1Calibration c = CalibrateR1(image, kBoard, camera.intrinsics);
    ASSERT_EQ(c.status, Status::kOk) << c.message;
    EXPECT_EQ(c.corners.size(), 40u);
    EXPECT_NEAR(c.r1.PitchDeg(), truth.PitchDeg(), 0.2);
    EXPECT_NEAR(c.r1.RollDeg(), truth.RollDeg(), 0.2);
    EXPECT_NEAR(*c.r1.height_m, *truth.height_m, 0.005);
    EXPECT_LT(c.reprojection_rms_px, 0.5);
    std::printf(
        "rig h %.2f pitch %.1f roll %.1f: error pitch %+.4f roll %+.4f deg height %+.2f mm, "
        "rms %.3f px\n",
        rig.height, rig.pitch, rig.roll, c.r1.PitchDeg() - truth.PitchDeg(),
        c.r1.RollDeg() - truth.RollDeg(), (*c.r1.height_m - *truth.height_m) * 1e3,
        c.reprojection_rms_px);
  }
}

TEST_F(R1Render, ABoardOutOfViewIsNotFound) {
  const RgbCamera camera;
  // Looking up and away from the board: floor and sky only.
  CameraPose away = CameraPose::FromRig(0.6, 10);
  away.yaw_deg = 180;
  const R1Calibration c =
      CalibrateR1(Render(camera, away.WorldFromCamera(), 1), kBoard, camera.intrinsics);
  EXPECT_EQ(c.status, Status::kNoGroundFound);
  EXPECT_NE(c.message.find("8x5"), std::string::npos) << c.message;
}

}  // namespace
}  // namespace floorbench::sim
