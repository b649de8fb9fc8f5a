#include "core/homography_search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/mono_detector.h"

namespace floorbench {
namespace {

constexpr double kHeight = 0.6;

Eigen::Isometry3d Pose(double x, double z, double yaw_deg, double pitch_deg = 25) {
  CameraPose pose = CameraPose::FromRig(kHeight, pitch_deg, 0);
  pose.x_m = x;
  pose.z_m = z;
  pose.yaw_deg = yaw_deg;
  return pose.WorldFromCamera();
}

// Tracks of world points between two poses, with a truth flag and parallax per track.
struct Scene {
  Eigen::Isometry3d c1 = Pose(0, 0, 0), c2 = Pose(-0.02, 0.15, 3);
  CameraIntrinsics k;
  std::vector<FeatureTrack> tracks;
  std::vector<char> is_ground;
  std::vector<double> parallax;  // of the noise-free track against the floor's homography, px
  double min_parallax = 0;       // clutter closer to the floor's motion than this is not added

  bool Add(const Eigen::Vector3d& p_in_world, bool ground, double noise, std::mt19937* rng) {
    const Eigen::Vector3d a = c1.inverse() * p_in_world, b = c2.inverse() * p_in_world;
    if (a.z() < 0.2 || b.z() < 0.2) return false;
    std::normal_distribution<double> n(0, noise);
    const Eigen::Vector2d x1 = k.Project(a), x2 = k.Project(b);
    if (x1.x() < 0 || x1.y() < 0 || x1.x() > 639 || x1.y() > 479) return false;
    const Eigen::Matrix3d h = TruePair(c1, c2, 0, k).homography;
    const double off = (x2 - (h * x1.homogeneous()).hnormalized()).norm();
    if (!ground && off < min_parallax) return false;
    parallax.push_back(off);
    tracks.push_back({cv::Point2f(x1.x() + n(*rng), x1.y() + n(*rng)),
                      cv::Point2f(x2.x() + n(*rng), x2.y() + n(*rng))});
    is_ground.push_back(ground);
    return true;
  }
  void AddFloor(int n, double noise, std::mt19937* rng) {
    std::uniform_real_distribution<double> x(-1.5, 1.5), z(0.9, 4.0);
    for (int added = 0; added < n;) added += Add({x(*rng), 0, z(*rng)}, true, noise, rng);
  }
  // A wall facing the robot at world z = `at`: what a textured wall ahead shows.
  void AddWall(int n, double at, double noise, std::mt19937* rng) {
    std::uniform_real_distribution<double> x(-1.2, 1.2), y(0.05, 1.2);
    for (int added = 0; added < n;) added += Add({x(*rng), y(*rng), at}, false, noise, rng);
  }
  // Points anywhere in front: outliers of every plane.
  void AddClutter(int n, double noise, std::mt19937* rng) {
    std::uniform_real_distribution<double> x(-1.5, 1.5), y(0.15, 1.0), z(1.0, 4.0);
    for (int added = 0; added < n;) added += Add({x(*rng), y(*rng), z(*rng)}, false, noise, rng);
  }
};

struct Score {
  double precision = 0, recall = 0;
};

// Over the decidable tracks: floor, or off it by >= 2 px of parallax (as the evaluation scores).
Score ScoreOf(const HomographySearchResult& r, const Scene& s) {
  int tp = 0, fp = 0, fn = 0;
  for (std::size_t i = 0; i < s.tracks.size(); ++i) {
    if (!s.is_ground[i] && s.parallax[i] < 2.0) continue;
    tp += r.inlier[i] && s.is_ground[i];
    fp += r.inlier[i] && !s.is_ground[i];
    fn += !r.inlier[i] && s.is_ground[i];
  }
  return {tp + fp > 0 ? double(tp) / (tp + fp) : 0, tp + fn > 0 ? double(tp) / (tp + fn) : 0};
}

HomographySearchOptions WithMethod(HomographyMethod method) {
  HomographySearchOptions o;
  o.method = method;
  return o;
}

LevelRotation TrueR1(const Scene& s) { return LevelRotationOfPose(s.c1); }

TEST(RansacIterations, MatchTheReferenceTable) {
  EXPECT_EQ(RansacIterations(0.5, 2, 0.99), 17);
  EXPECT_EQ(RansacIterations(0.5, 4, 0.99), 72);
  EXPECT_EQ(RansacIterations(0.5, 5, 0.99), 146);
  EXPECT_EQ(RansacIterations(0.7, 2, 0.99), 49);
  EXPECT_EQ(RansacIterations(0.7, 4, 0.99), 567);
  EXPECT_EQ(RansacIterations(0.7, 5, 0.99), 1893);
  EXPECT_EQ(RansacIterations(0.0, 2, 0.99), 1);
}

TEST(TwoPoint, NoiseFreeTracksGiveTheExactMotionAndExactlyTheFloor) {
  std::mt19937 rng(3);
  Scene s;
  s.min_parallax = 3;  // every clutter point is off the floor's motion by more than inlier_px
  s.AddFloor(150, 0, &rng);
  s.AddClutter(150, 0, &rng);
  const HomographySearchResult r =
      SearchGroundHomography(s.tracks, s.k, TrueR1(s), WithMethod(HomographyMethod::kTwoPoint));
  ASSERT_TRUE(r.ok()) << r.message;
  const PairTruth t = TruePair(s.c1, s.c2, 0, s.k);
  EXPECT_NEAR(r.motion.theta_rad, t.motion.theta_rad, 1e-7);
  EXPECT_NEAR(r.motion.x0_over_d, t.motion.x0_over_d, 1e-7);
  EXPECT_NEAR(r.motion.z0_over_d, t.motion.z0_over_d, 1e-7);
  const Score score = ScoreOf(r, s);
  EXPECT_EQ(score.recall, 1.0);
  EXPECT_EQ(score.precision, 1.0);
  EXPECT_LT(r.iterations, 60);
}

TEST(TwoPoint, NoisyTracksWithSixtyPercentOutliers) {
  for (unsigned seed : {1u, 2u, 3u}) {
    std::mt19937 rng(seed);
    Scene s;
    s.AddFloor(120, 0.3, &rng);
    s.AddClutter(180, 0.3, &rng);
    const HomographySearchResult r =
        SearchGroundHomography(s.tracks, s.k, TrueR1(s), WithMethod(HomographyMethod::kTwoPoint));
    ASSERT_TRUE(r.ok()) << r.message;
    const PairTruth t = TruePair(s.c1, s.c2, 0, s.k);
    const PlanarMotion found = ToPlanarMotion(r.motion);
    EXPECT_NEAR(found.yaw_left_deg, t.planar.yaw_left_deg, 0.15);
    EXPECT_NEAR(found.forward_over_height, t.planar.forward_over_height, 0.005);
    const Score score = ScoreOf(r, s);
    EXPECT_GE(score.precision, 0.95) << seed;
    EXPECT_GE(score.recall, 0.9) << seed;
  }
}

TEST(Search, ConstrainedMethodsAvoidTheVirtualPlaneOfAWallWithMoreCorners) {
  std::mt19937 rng(11);
  Scene s;
  s.AddFloor(90, 0.2, &rng);
  s.AddWall(200, 2.5, 0.2, &rng);
  const LevelRotation r1 = TrueR1(s);
  for (const HomographyMethod m : {HomographyMethod::kTwoPoint, HomographyMethod::kPaper}) {
    const HomographySearchResult r = SearchGroundHomography(s.tracks, s.k, r1, WithMethod(m));
    ASSERT_TRUE(r.ok()) << HomographyMethodName(m) << ": " << r.message;
    const Score score = ScoreOf(r, s);
    EXPECT_GE(score.precision, 0.95) << HomographyMethodName(m);
    EXPECT_GE(score.recall, 0.9) << HomographyMethodName(m);
  }
  for (const HomographyMethod m : {HomographyMethod::kUnconstrained, HomographyMethod::kUsac}) {
    const HomographySearchResult r = SearchGroundHomography(s.tracks, s.k, r1, WithMethod(m));
    ASSERT_TRUE(r.ok()) << HomographyMethodName(m) << ": " << r.message;
    // The wall wins: most of its inliers are not floor, and its homography is far from eq. 9.
    EXPECT_LT(ScoreOf(r, s).precision, 0.5) << HomographyMethodName(m);
    EXPECT_GT(r.form_deviation, 0.05) << HomographyMethodName(m);
  }
}

TEST(Search, SameSeedSameResult) {
  std::mt19937 rng(5);
  Scene s;
  s.AddFloor(100, 0.3, &rng);
  s.AddClutter(100, 0.3, &rng);
  for (const HomographyMethod m : {HomographyMethod::kTwoPoint, HomographyMethod::kPaper,
                                   HomographyMethod::kUnconstrained, HomographyMethod::kUsac}) {
    const auto a = SearchGroundHomography(s.tracks, s.k, TrueR1(s), WithMethod(m));
    const auto b = SearchGroundHomography(s.tracks, s.k, TrueR1(s), WithMethod(m));
    EXPECT_EQ(a.inlier, b.inlier) << HomographyMethodName(m);
    EXPECT_EQ(a.motion.theta_rad, b.motion.theta_rad) << HomographyMethodName(m);
  }
}

TEST(Search, DegenerateCasesReturnTheirStatus) {
  std::mt19937 rng(9);
  const HomographySearchOptions two = WithMethod(HomographyMethod::kTwoPoint);
  Scene s;
  s.AddFloor(8, 0, &rng);
  EXPECT_EQ(SearchGroundHomography(s.tracks, s.k, TrueR1(s), two).status,
            MonoStatus::kTooFewTracks);

  Scene still;  // both views from the same pose
  still.c2 = still.c1;
  still.AddFloor(100, 0, &rng);
  EXPECT_EQ(SearchGroundHomography(still.tracks, still.k, TrueR1(still), two).status,
            MonoStatus::kNoMotion);

  Scene turning;  // a turn on the spot: the camera centre stays where it is
  turning.c2 = turning.c1;
  turning.c2.linear() =
      Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()).toRotationMatrix() * turning.c1.linear();
  turning.AddFloor(80, 0, &rng);
  turning.AddClutter(80, 0, &rng);
  const HomographySearchResult spin =
      SearchGroundHomography(turning.tracks, turning.k, TrueR1(turning), two);
  EXPECT_EQ(spin.status, MonoStatus::kPureRotation) << spin.message;
  EXPECT_NEAR(spin.motion.theta_rad, 0.05, 1e-6);

  Scene high;  // only points above the horizon (a wall's upper part)
  high.c1 = Pose(0, 0, 0, 0);
  high.c2 = Pose(-0.02, 0.15, 3, 0);
  std::uniform_real_distribution<double> x(-1, 1), y(0.7, 1.5);
  while (high.tracks.size() < 60) high.Add({x(rng), y(rng), 2.5}, false, 0, &rng);
  EXPECT_EQ(SearchGroundHomography(high.tracks, high.k, TrueR1(high), two).status,
            MonoStatus::kNearHorizon);

  Scene up;  // R1 looking 60 deg up: every pixel is above the horizon
  up.AddFloor(60, 0, &rng);
  EXPECT_EQ(SearchGroundHomography(up.tracks, up.k, LevelRotation::FromAngles(-60, 0), two).status,
            MonoStatus::kNoGroundInView);

  Scene same;  // one point tracked many times: no sample has two points
  for (int i = 0; i < 40; ++i) same.tracks.push_back({{320, 400}, {321, 406}});
  same.is_ground.assign(40, 1);
  EXPECT_EQ(SearchGroundHomography(same.tracks, same.k, TrueR1(same), two).status,
            MonoStatus::kDegenerateSamples);
}

TEST(Search, OptionsAreChecked) {
  HomographySearchOptions o;
  o.inlier_px = 0;
  EXPECT_THROW(o.Check(), OptionError);
  o = {};
  o.min_inliers = o.min_tracks + 1;
  EXPECT_THROW(o.Check(), OptionError);
}

}  // namespace
}  // namespace floorbench

namespace floorbench {
namespace {

TEST(DetectGroundMono, AnUntexturedPairHasTooFewFeatures) {
  const cv::Mat1b blank(480, 640, static_cast<std::uint8_t>(128));
  const MonoGroundResult r =
      DetectGroundMono(blank, blank, CameraIntrinsics{}, LevelRotation::FromAngles(25, 0), {});
  EXPECT_EQ(r.mono_status, MonoStatus::kTooFewFeatures) << r.message;
  EXPECT_EQ(r.status, Status::kTooFewPoints);
  EXPECT_FALSE(r.ok());
  ASSERT_EQ(r.labels.size(), blank.size());
  EXPECT_EQ(cv::countNonZero(r.labels), 0);  // all invalid: nothing is said of any pixel
}

}  // namespace
}  // namespace floorbench
