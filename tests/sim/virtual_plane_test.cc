// The monocular detector on the bundled virtual-plane trap (recipe mono_virtual_plane: a checkered
// wall ahead carries more corners than the floor), rendered in process as the dataset renders it:
// the constrained searches keep to the floor, the dominant homography takes the wall.
#include <gtest/gtest.h>

#include <string>

#include "core/mono_evaluation.h"
#include "sim/gltf_loader.h"
#include "sim/raycaster.h"
#include "sim/recipe.h"
#include "sim/rgb_camera.h"

namespace floorbench::sim {
namespace {

struct View {
  cv::Mat3b image;
  CastResult truth;
  Eigen::Isometry3d world_from_rgb;
};

class VirtualPlaneTrap : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const std::string scenes = FLOORBENCH_SCENES_DIR;
    const Recipe recipe = ReadRecipe(scenes + "/recipes/mono_virtual_plane.json");
    const RecipeShot& shot = recipe.shots.at(0);
    scene_ = new Scene(LoadGltfScene(scenes + "/poster_wall.glb"));
    const RayCaster caster(*scene_);
    std::vector<FramePose> poses = PlanFrames(shot.rig, shot.trajectory, ShotFrames(shot));
    camera_ = shot.rig.rgb;
    double exposure = 0;
    // Frames 30 and 33: 5 pairs a second at 15 fps, where the wall fills the upper image.
    for (const int i : {30, 33}) {
      CameraPose pose = poses.at(i).camera;
      pose.height_m += scene_->floor_y;
      View v;
      v.world_from_rgb = pose.WorldFromCamera() * camera_.DepthFromRgb();
      const cv::Mat3f radiance = RenderRadiance(caster, camera_, v.world_from_rgb, scene_->lights);
      v.image = ExposeRgb(radiance, FrameExposure(camera_, radiance, &exposure),
                          camera_.noise_sigma, 1000 + i);
      v.truth = caster.Cast(camera_.intrinsics, v.world_from_rgb);
      views_.push_back(v);
    }
  }
  static void TearDownTestSuite() {
    delete scene_;
    views_.clear();
  }

  static PairScore Run(HomographyMethod method) {
    MonoDetectorOptions o;
    o.search.method = method;
    const LevelRotation r1 = LevelRotationOfPose(views_[0].world_from_rgb, scene_->floor_y);
    const MonoGroundResult r =
        DetectGroundMono(views_[0].image, views_[1].image, camera_.intrinsics, r1, o);
    PairGroundTruth truth;
    truth.labels = views_[0].truth.labels;
    truth.depth = views_[0].truth.depth;
    truth.world_from_camera1 = views_[0].world_from_rgb;
    truth.world_from_camera2 = views_[1].world_from_rgb;
    truth.floor_y = scene_->floor_y;
    truth.k = camera_.intrinsics;
    return ScorePair(r, truth, {});
  }

  static Scene* scene_;
  static RgbCamera camera_;
  static std::vector<View> views_;
};

Scene* VirtualPlaneTrap::scene_ = nullptr;
RgbCamera VirtualPlaneTrap::camera_;
std::vector<View> VirtualPlaneTrap::views_;

double Precision(const PairScore& s) {
  return static_cast<double>(s.true_positive) / (s.true_positive + s.false_positive);
}
double Recall(const PairScore& s) {
  return static_cast<double>(s.true_positive) / (s.true_positive + s.false_negative);
}

TEST_F(VirtualPlaneTrap, TheConstrainedSearchesKeepToTheFloor) {
  for (const HomographyMethod m : {HomographyMethod::kTwoPoint, HomographyMethod::kPaper}) {
    const PairScore s = Run(m);
    ASSERT_TRUE(s.ok) << HomographyMethodName(m);
    EXPECT_GE(Precision(s), 0.95) << HomographyMethodName(m);
    EXPECT_GE(Recall(s), 0.9) << HomographyMethodName(m);
    EXPECT_FALSE(s.virtual_plane) << HomographyMethodName(m);
    EXPECT_LT(s.yaw_error_deg, 0.3) << HomographyMethodName(m);
  }
}

TEST_F(VirtualPlaneTrap, TheDominantHomographyTakesTheWall) {
  for (const HomographyMethod m : {HomographyMethod::kUnconstrained, HomographyMethod::kUsac}) {
    const PairScore s = Run(m);
    ASSERT_TRUE(s.ok) << HomographyMethodName(m);
    EXPECT_LT(Precision(s), 0.5) << HomographyMethodName(m);
    EXPECT_TRUE(s.virtual_plane) << HomographyMethodName(m);
  }
}

}  // namespace
}  // namespace floorbench::sim
