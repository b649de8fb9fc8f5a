// The dataset writer against the one sequence.json reader: what RenderSequence writes,
// ReadSequence gives back.
#include "sim/dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/sequence.h"
#include "sim/trajectory.h"
#include "tests/testing/meshes.h"
#include "tests/testing/temp_dir_test.h"

namespace floorbench::sim {
namespace {

class DatasetTest : public test::TempDirTest {
 protected:
  // A floor at y = floor_y with a box on it.
  static Scene Room(float floor_y) {
    Scene scene;
    scene.meshes = {test::Quad({-5, floor_y, -1}, {-5, floor_y, 9}, {5, floor_y, 9},
                               {5, floor_y, -1}, Label::kGround),
                    test::Box({-0.3f, floor_y, 2}, {0.3f, floor_y + 0.4f, 2.6f}, Label::kObstacle)};
    scene.floor_y = floor_y;
    return scene;
  }

  static RenderJob SmallJob(bool rgb) {
    RenderJob job;
    job.depth_intrinsics = ScaledIntrinsics(KinectV1DepthIntrinsics(), 0.125);  // 80 x 60
    job.seed = 11;
    job.render_rgb = rgb;
    return job;
  }

  static Rig SmallRig(double height, double pitch, double roll) {
    Rig rig;
    rig.height_m = height;
    rig.pitch_deg = pitch;
    rig.roll_deg = roll;
    rig.yaw_offset_deg = 3;
    rig.rgb.intrinsics = ScaledIntrinsics(rig.rgb.intrinsics, 0.125);
    rig.rgb.supersample = 1;
    rig.rgb.offset_in_depth_m = {0.03, -0.01, 0.002};
    rig.rgb.rotation_deg = {0.5, -1.0, 2.0};
    return rig;
  }
};

void ExpectSameIntrinsics(const CameraIntrinsics& a, const CameraIntrinsics& b) {
  EXPECT_EQ(a.fx, b.fx);
  EXPECT_EQ(a.fy, b.fy);
  EXPECT_EQ(a.cx, b.cx);
  EXPECT_EQ(a.cy, b.cy);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
}

TEST_F(DatasetTest, ReadSequenceGivesBackWhatRenderSequenceWrote) {
  const Scene low = Room(0.0f), raised = Room(0.4f);
  Shot first;
  first.scene = &low;
  first.scene_path = "low.glb";
  first.rig = SmallRig(0.6, 20, 0);
  first.frames = 2;
  Shot second;
  second.scene = &raised;
  second.scene_path = "raised.glb";
  second.rig = SmallRig(0.5, 30, -8);
  second.trajectory.robot = {{0.1, 0.2, 5}, {0.3, 0.4, -10}, {0.5, 0.6, 15}};
  const RenderJob job = SmallJob(/*rgb=*/true);
  ASSERT_EQ(RenderSequence({first, second}, job, dir_.string()), 5);

  const Sequence s = ReadSequence(Path("sequence.json"));
  EXPECT_EQ(s.format, kSequenceFormat);
  EXPECT_EQ(s.scene, "low.glb");
  EXPECT_EQ(s.seed, 11u);
  EXPECT_EQ(s.sensor, "kinect");
  EXPECT_EQ(s.floor_y, 0.0);
  ExpectSameIntrinsics(s.depth_camera, job.depth_intrinsics);
  ASSERT_EQ(s.shots.size(), 2u);
  ASSERT_EQ(s.frames.size(), 5u);
  const std::vector<const Shot*> shots = {&first, &second};
  for (std::size_t k = 0; k < shots.size(); ++k) {
    const SequenceShot& read = s.shots[k];
    const Shot& written = *shots[k];
    EXPECT_EQ(read.scene, written.scene_path);
    EXPECT_EQ(read.floor_y, written.scene->floor_y);
    EXPECT_EQ(read.rig.height_m, written.rig.height_m);
    EXPECT_EQ(read.rig.pitch_deg, written.rig.pitch_deg);
    EXPECT_EQ(read.rig.roll_deg, written.rig.roll_deg);
    EXPECT_EQ(read.rig.yaw_offset_deg, written.rig.yaw_offset_deg);
    ASSERT_TRUE(read.rgb_camera.has_value());
    ExpectSameIntrinsics(read.rgb_camera->intrinsics, written.rig.rgb.intrinsics);
    EXPECT_TRUE(read.rgb_camera->depth_from_rgb.matrix() == written.rig.rgb.DepthFromRgb().matrix())
        << read.rgb_camera->depth_from_rgb.matrix();
    EXPECT_GT(read.rgb_camera->exposure_used, 0);
  }
  EXPECT_EQ(s.shots[0].first_frame, 0);
  EXPECT_EQ(s.shots[0].frames, 2);
  EXPECT_EQ(s.shots[1].first_frame, 2);
  EXPECT_EQ(s.shots[1].frames, 3);
  // Each frame: its index, its shot, and the pose the planner gave it.
  std::vector<FramePose> poses = PlanFrames(first.rig, first.trajectory, first.frames);
  for (FramePose& f : PlanFrames(second.rig, second.trajectory, second.frames)) {
    f.camera.height_m += raised.floor_y;
    poses.push_back(f);
  }
  for (int i = 0; i < 5; ++i) {
    const SequenceFrame& f = s.frames[static_cast<std::size_t>(i)];
    const Shot& shot = *shots[i < 2 ? 0 : 1];
    EXPECT_EQ(f.index, i);
    EXPECT_EQ(f.shot, i < 2 ? 0 : 1);
    EXPECT_EQ(f.robot.x_m, poses[i].robot.x_m);
    EXPECT_EQ(f.robot.yaw_deg, poses[i].robot.yaw_deg);
    EXPECT_EQ(f.pitch_deg, poses[i].pitch_deg);
    EXPECT_EQ(f.roll_deg, poses[i].roll_deg);
    const Eigen::Isometry3d world_from_camera = poses[i].camera.WorldFromCamera();
    EXPECT_TRUE(f.world_from_camera.matrix() == world_from_camera.matrix()) << i;
    ASSERT_TRUE(f.world_from_rgb.has_value());
    EXPECT_TRUE(f.world_from_rgb->matrix() ==
                (world_from_camera * shot.rig.rgb.DepthFromRgb()).matrix())
        << i;
    EXPECT_NEAR(f.ground_plane_in_camera.height_m, shot.rig.height_m, 1e-12);
    EXPECT_NEAR(f.ground_plane_in_camera.up_in_camera.norm(), 1.0, 1e-12);
  }
}

TEST_F(DatasetTest, WithoutRgbTheSequenceHasNoRgbCamera) {
  const Scene room = Room(0.0f);
  Shot shot;
  shot.scene = &room;
  shot.scene_path = "room.glb";
  shot.rig = SmallRig(0.6, 20, 0);
  ASSERT_EQ(RenderSequence({shot}, SmallJob(/*rgb=*/false), dir_.string()), 1);
  const Sequence s = ReadSequence(Path("sequence.json"));
  ASSERT_EQ(s.shots.size(), 1u);
  EXPECT_FALSE(s.shots[0].rgb_camera.has_value());
  ASSERT_EQ(s.frames.size(), 1u);
  EXPECT_FALSE(s.frames[0].world_from_rgb.has_value());
}

std::string Bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << path;
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST_F(DatasetTest, RgbTruthHasTheRgbCamerasSizeAndIntrinsics) {
  // The box absorbs the projector's light: the depth sensor has no return there, the RGB camera
  // still sees it and its truth has its depth.
  Scene room = Room(0.0f);
  Material absorbing;
  absorbing.no_return = true;
  room.materials = {absorbing};
  room.meshes[1].material = 0;
  Shot shot;
  shot.scene = &room;
  shot.scene_path = "room.glb";
  shot.rig = SmallRig(0.6, 20, 0);
  shot.rig.rgb.intrinsics = ScaledIntrinsics(KinectV1RgbIntrinsics(), 0.2);  // 128 x 96
  shot.frames = 2;
  ASSERT_EQ(RenderSequence({shot}, SmallJob(/*rgb=*/true), dir_.string()), 2);
  const Sequence s = ReadSequence(Path("sequence.json"));
  EXPECT_TRUE(s.rgb_truth);
  ASSERT_TRUE(s.shots[0].rgb_camera.has_value());
  EXPECT_FALSE(s.shots[0].rgb_camera->grey);
  ExpectSameIntrinsics(ReadIntrinsics(Path("rgb_intrinsics.yaml")), shot.rig.rgb.intrinsics);
  for (const char* frame : {"000000", "000001"}) {
    const cv::Mat rgb = cv::imread(Path("rgb/") + frame + ".png", cv::IMREAD_UNCHANGED);
    const cv::Mat labels = cv::imread(Path("rgb_labels/") + frame + ".png", cv::IMREAD_UNCHANGED);
    const cv::Mat depth = cv::imread(Path("rgb_depth_gt/") + frame + ".exr", cv::IMREAD_UNCHANGED);
    EXPECT_EQ(rgb.type(), CV_8UC3);
    ASSERT_EQ(labels.type(), CV_8UC1);
    ASSERT_EQ(depth.type(), CV_32FC1);
    for (const cv::Mat& image : {rgb, labels, depth}) {
      EXPECT_EQ(image.cols, 128);
      EXPECT_EQ(image.rows, 96);
    }
    // The floor below, the box ahead, nothing above the room's horizon; depth where a surface is.
    EXPECT_GT(cv::countNonZero(labels == ToByte(Label::kGround)), 0);
    EXPECT_GT(cv::countNonZero(labels == ToByte(Label::kObstacle)), 0);
    EXPECT_TRUE(cv::countNonZero((labels != 0) != (depth > 0)) == 0) << frame;
    const cv::Mat sensor_labels =
        cv::imread(Path("labels/") + frame + ".png", cv::IMREAD_UNCHANGED);
    const cv::Mat exact = cv::imread(Path("depth_gt/") + frame + ".exr", cv::IMREAD_UNCHANGED);
    const cv::Mat box = sensor_labels == ToByte(Label::kObstacle);
    EXPECT_GT(cv::countNonZero(box), 0);
    EXPECT_EQ(cv::countNonZero(box & (exact > 0)), 0) << "the depth camera saw the absorbing box";
  }
}

TEST_F(DatasetTest, GreyFramesAreTheColourFramesGreyAndTheDepthIsUntouched) {
  const Scene room = Room(0.0f);
  Shot shot;
  shot.scene = &room;
  shot.scene_path = "room.glb";
  shot.rig = SmallRig(0.6, 20, 0);
  shot.frames = 2;
  RenderJob grey = SmallJob(/*rgb=*/true);
  grey.rgb_grey = true;
  const std::string none = Path("none"), colour = Path("colour"), g = Path("grey");
  for (const std::string& folder : {none, colour, g}) std::filesystem::create_directories(folder);
  RenderSequence({shot}, SmallJob(/*rgb=*/false), none);
  RenderSequence({shot}, SmallJob(/*rgb=*/true), colour);
  RenderSequence({shot}, grey, g);
  const Sequence s = ReadSequence(g + "/sequence.json");
  ASSERT_TRUE(s.shots[0].rgb_camera.has_value());
  EXPECT_TRUE(s.shots[0].rgb_camera->grey);
  EXPECT_FALSE(ReadSequence(none + "/sequence.json").rgb_truth);
  for (const char* file : {"/rgb_labels", "/rgb_depth_gt", "/rgb", "/rgb_intrinsics.yaml"}) {
    EXPECT_FALSE(std::filesystem::exists(none + file)) << file;
  }
  for (const char* frame : {"000000", "000001"}) {
    const cv::Mat c = cv::imread(colour + "/rgb/" + frame + ".png", cv::IMREAD_UNCHANGED);
    const cv::Mat y = cv::imread(g + "/rgb/" + frame + ".png", cv::IMREAD_UNCHANGED);
    ASSERT_EQ(c.type(), CV_8UC3);
    ASSERT_EQ(y.type(), CV_8UC1);
    cv::Mat expected;
    cv::cvtColor(c, expected, cv::COLOR_BGR2GRAY);
    EXPECT_EQ(cv::countNonZero(expected != y), 0) << frame;
    // What the depth detectors read does not depend on the RGB camera's options.
    for (const std::string& depth_file :
         {std::string("/depth/") + frame + ".png", std::string("/depth_gt/") + frame + ".exr",
          std::string("/labels/") + frame + ".png"}) {
      const std::string reference = Bytes(none + depth_file);
      EXPECT_FALSE(reference.empty());
      EXPECT_TRUE(Bytes(colour + depth_file) == reference) << depth_file;
      EXPECT_TRUE(Bytes(g + depth_file) == reference) << depth_file;
    }
  }
}

}  // namespace
}  // namespace floorbench::sim
