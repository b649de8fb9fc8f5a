// Trajectories and rigs against their specification.
#include "sim/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "tests/testing/option_error.h"
#include "tests/testing/temp_dir_test.h"

namespace floorbench::sim {
namespace {

class TrajectoryTest : public test::TempDirTest {};

TEST_F(TrajectoryTest, WaypointDriveKeepsSpeedAndHeading) {
  const std::vector<RobotPose> poses =
      DriveWaypoints({{0, 0}, {0, 2}, {3, 2}}, /*speed_mps=*/0.5, /*fps=*/10);
  // 5 m of path at 5 cm a frame, plus the end point.
  ASSERT_EQ(poses.size(), 101u);
  for (size_t i = 1; i < poses.size(); ++i) {
    const double step =
        std::hypot(poses[i].x_m - poses[i - 1].x_m, poses[i].z_m - poses[i - 1].z_m);
    // Straight steps are 5 cm; the one across the corner cuts it, never longer.
    EXPECT_LE(step, 0.05 + 1e-9) << i;
    EXPECT_GT(step, 0.035) << i;
  }
  EXPECT_DOUBLE_EQ(poses[10].yaw_deg, 0.0);   // along +z
  EXPECT_DOUBLE_EQ(poses[60].yaw_deg, 90.0);  // along +x
  EXPECT_DOUBLE_EQ(poses.back().x_m, 3.0);
  EXPECT_DOUBLE_EQ(poses.back().z_m, 2.0);
}

TEST_F(TrajectoryTest, PlannedPosesFollowRigAndDisturbances) {
  Rig rig;
  rig.height_m = 0.45;
  rig.pitch_deg = 15;
  rig.roll_deg = 2;
  rig.yaw_offset_deg = 10;
  Trajectory t;
  t.robot = {{1, 2, 30}};
  t.fps = 20;
  t.disturbance.roll_amplitude_deg = 10;
  t.disturbance.frequency_hz = 1;
  const std::vector<FramePose> frames = PlanFrames(rig, t, 40);
  ASSERT_EQ(frames.size(), 40u);
  for (int i = 0; i < 40; ++i) {
    const double expected_roll = 2 + 10 * std::sin(2 * M_PI * i / 20.0);
    EXPECT_NEAR(frames[i].roll_deg, expected_roll, 1e-9);
    EXPECT_DOUBLE_EQ(frames[i].pitch_deg, 15);
    EXPECT_DOUBLE_EQ(frames[i].camera.yaw_deg, 40);  // robot 30 + mount 10
    EXPECT_DOUBLE_EQ(frames[i].camera.x_m, 1);
    EXPECT_DOUBLE_EQ(frames[i].camera.height_m, 0.45);
  }
  // The camera centre sits at the rig height above the robot.
  const Eigen::Vector3d c = frames[0].camera.WorldFromCamera().translation();
  EXPECT_NEAR(c.y(), 0.45, 1e-12);
}

TEST_F(TrajectoryTest, RandomWalkIsSeededAndBounded) {
  Rig rig;
  Trajectory t;
  t.disturbance.pitch_walk_deg = 1;
  t.disturbance.roll_walk_deg = 1;
  t.disturbance.max_walk_deg = 3;
  t.disturbance.seed = 4;
  const auto a = PlanFrames(rig, t, 500), b = PlanFrames(rig, t, 500);
  t.disturbance.seed = 5;
  const auto c = PlanFrames(rig, t, 500);
  int differ = 0;
  for (int i = 0; i < 500; ++i) {
    EXPECT_EQ(a[i].pitch_deg, b[i].pitch_deg);
    EXPECT_EQ(a[i].roll_deg, b[i].roll_deg);
    EXPECT_LE(std::abs(a[i].roll_deg - rig.roll_deg), 3 + 1e-12);
    differ += a[i].roll_deg != c[i].roll_deg;
  }
  EXPECT_GT(differ, 400);
}

TEST_F(TrajectoryTest, RigCheckNamesTheKeyAsARigFileNestsIt) {
  Rig rig;
  EXPECT_NO_THROW(rig.Check());
  rig.pitch_deg = 95;
  EXPECT_EQ(test::OptionErrorKey([&] { rig.Check(); }), "pitch_deg");
  rig = {};
  rig.rgb.intrinsics.fx = -1;
  try {
    CheckAt(rig, "rig.json");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("rig.json: rgb_camera.fx: ", 0), 0u) << e.what();
  }
}

TEST_F(TrajectoryTest, FilesAndTheirErrors) {
  const std::string drive = WriteText("drive.json", R"({"type": "waypoints",
      "waypoints": [[0, 0], [0, 1]], "speed_mps": 1, "fps": 10,
      "disturbance": {"pitch_amplitude_deg": 3, "frequency_hz": 0.5}})");
  const Trajectory t = ReadTrajectory(drive);
  EXPECT_EQ(t.robot.size(), 11u);
  EXPECT_EQ(t.disturbance.pitch_amplitude_deg, 3);
  const std::string rig = WriteText("rig.json", R"({"height_m": 0.3, "pitch_deg": 40})");
  EXPECT_EQ(ReadRig(rig).height_m, 0.3);
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"t1.json", R"({"type": "teleport"})"},
           {"t2.json", R"({"type": "waypoints", "waypoints": [[0, 0]]})"},
           {"t3.json", R"({"type": "static", "poses": []})"},
           {"t4.json", "not json"},
           {"t5.json", R"({"type": "waypoints", "waypoints": [[0, 0], [0, 3e6]]})"},  // too long
           {"t6.json", R"({"type": "waypoints", "waypoints": [[0, 0], [0, 1]], "fsp": 3})"},
           {"t7.json", R"({"type": "static", "poses": [{"x": 0, "yaw_deg": 3}]})"},
           {"t8.json", R"({"type": "static", "poses": [{}], "disturbance": {"seed": -1}})"},
           {"r1.json", R"({"height_m": -1})"},
           {"r2.json", R"({"heigth_m": 3})"}}) {
    const std::string path = WriteText(name, text);
    try {
      if (name[0] == 'r') {
        ReadRig(path);
      } else {
        ReadTrajectory(path);
      }
      ADD_FAILURE() << "no error for " << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace floorbench::sim
