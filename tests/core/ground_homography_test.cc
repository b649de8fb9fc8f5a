#include "core/ground_homography.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/types.h"

namespace floorbench {
namespace {

Eigen::Isometry3d Pose(double x, double z, double yaw_deg, double pitch_deg = 25,
                       double roll_deg = 0, double height = 0.6) {
  CameraPose pose = CameraPose::FromRig(height, pitch_deg, roll_deg);
  pose.x_m = x;
  pose.z_m = z;
  pose.yaw_deg = yaw_deg;
  return pose.WorldFromCamera();
}

// Pixels of random floor points seen by camera 1 and where they land in camera 2.
struct Correspondences {
  std::vector<Eigen::Vector2d> x1, x2;
};

Correspondences FloorPoints(const Eigen::Isometry3d& c1, const Eigen::Isometry3d& c2,
                            const CameraIntrinsics& k, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> lateral(-1.5, 1.5), ahead(1.0, 5.0);
  Correspondences c;
  while (static_cast<int>(c.x1.size()) < n) {
    const Eigen::Vector3d forward = c1.linear().col(2);
    const Eigen::Vector3d heading = Eigen::Vector3d(forward.x(), 0, forward.z()).normalized();
    const Eigen::Vector3d left = Eigen::Vector3d::UnitY().cross(heading);
    Eigen::Vector3d p = c1.translation() + ahead(rng) * heading + lateral(rng) * left;
    p.y() = 0;
    const Eigen::Vector3d in1 = c1.inverse() * p, in2 = c2.inverse() * p;
    if (in1.z() < 0.1 || in2.z() < 0.1) continue;
    const Eigen::Vector2d a = k.Project(in1), b = k.Project(in2);
    if (a.x() < 0 || a.y() < 0 || a.x() > 639 || a.y() > 479) continue;
    c.x1.push_back(a);
    c.x2.push_back(b);
  }
  return c;
}

TEST(LevelRotation, AnglesRoundTripAndMatchTheSimulatorsPoses) {
  for (const double pitch : {-10.0, 0.0, 12.5, 25.0, 40.0}) {
    for (const double roll : {-7.0, 0.0, 3.0}) {
      const LevelRotation r1 = LevelRotation::FromAngles(pitch, roll);
      EXPECT_NEAR(r1.PitchDeg(), pitch, 1e-9);
      EXPECT_NEAR(r1.RollDeg(), roll, 1e-9);
      EXPECT_NO_THROW(r1.Check());
      for (const double yaw : {0.0, 37.0, -120.0}) {
        const LevelRotation of_pose = LevelRotationOfPose(Pose(1, 2, yaw, pitch, roll, 0.7));
        EXPECT_LT((of_pose.camera_from_level - r1.camera_from_level).norm(), 1e-12);
        EXPECT_NEAR(*of_pose.height_m, 0.7, 1e-12);
      }
    }
  }
  LevelRotation bad;
  bad.camera_from_level(0, 0) = -1;  // a reflection
  EXPECT_THROW(bad.Check(), OptionError);
  bad = LevelRotation::FromAngles(10, 0, -0.5);
  EXPECT_THROW(bad.Check(), OptionError);
}

TEST(GroundMotion, PlanarReadingRoundTrips) {
  const PlanarMotion p{7.5, 0.12, -0.03};
  const PlanarMotion back = ToPlanarMotion(FromPlanarMotion(p));
  EXPECT_NEAR(back.yaw_left_deg, 7.5, 1e-12);
  EXPECT_NEAR(back.forward_over_height, 0.12, 1e-12);
  EXPECT_NEAR(back.right_over_height, -0.03, 1e-12);
}

TEST(TruePair, ReadsForwardTurnsAndSidewaysMotionInPhysicalTerms) {
  const double h = 0.6;
  // Straight ahead 0.1 m: forward 0.1 / h, eq. 9's z0/d = -forward at θ = 0.
  PairTruth t = TruePair(Pose(0, 0, 0), Pose(0, 0.1, 0), 0, CameraIntrinsics{});
  EXPECT_NEAR(t.planar.forward_over_height, 0.1 / h, 1e-12);
  EXPECT_NEAR(t.planar.right_over_height, 0, 1e-12);
  EXPECT_NEAR(t.planar.yaw_left_deg, 0, 1e-12);
  EXPECT_NEAR(t.motion.z0_over_d, -0.1 / h, 1e-12);
  // World +X is the robot's left at yaw 0; positive yaw turns it left (counter-clockwise from
  // above).
  t = TruePair(Pose(0, 0, 0), Pose(-0.05, 0, 4), 0, CameraIntrinsics{});
  EXPECT_NEAR(t.planar.yaw_left_deg, 4, 1e-12);
  EXPECT_NEAR(t.planar.right_over_height, 0.05 / h, 1e-12);
  // Facing world -X (yaw -90), moving to world -X is forward.
  t = TruePair(Pose(0, 0, -90), Pose(-0.2, 0, -90), 0, CameraIntrinsics{});
  EXPECT_NEAR(t.planar.forward_over_height, 0.2 / h, 1e-12);
  EXPECT_NEAR(t.relative_tilt_deg, 0, 1e-9);
}

TEST(TruePair, EquationNineIsTheFloorsExactHomography) {
  const CameraIntrinsics k;
  const Eigen::Isometry3d c1 = Pose(0.3, -1, 10, 22, 2), c2 = Pose(0.25, -0.9, 13, 22, 2);
  const PairTruth t = TruePair(c1, c2, 0, k);
  const Eigen::Matrix3d eq9 = t.motion.Pixel(k, t.r1);
  const Correspondences c = FloorPoints(c1, c2, k, 50, 1);
  for (std::size_t i = 0; i < c.x1.size(); ++i) {
    EXPECT_LT(((t.homography * c.x1[i].homogeneous()).hnormalized() - c.x2[i]).norm(), 1e-8);
    EXPECT_LT(((eq9 * c.x1[i].homogeneous()).hnormalized() - c.x2[i]).norm(), 1e-8);
  }
}

TEST(TruePair, ProjectWithDepthSeparatesFloorFromObstacles) {
  const CameraIntrinsics k;
  const Eigen::Isometry3d c1 = Pose(0, 0, 0), c2 = Pose(0, 0.15, 2);
  const PairTruth t = TruePair(c1, c2, 0, k);
  // Row 400 of a camera 0.6 m up pitched 25 deg meets the floor at this z-depth.
  const LevelRotation r1 = LevelRotation::FromAngles(25, 0);
  const Eigen::Vector3d ray = k.Ray(320, 400);
  const double down = (r1.camera_from_level.transpose() * ray).y();
  const double floor_depth = 0.6 / down;
  const Eigen::Vector2d on_floor = *ProjectWithDepth({320, 400}, floor_depth, c1, c2, k);
  EXPECT_LT((on_floor - (t.homography * Eigen::Vector3d(320, 400, 1)).hnormalized()).norm(), 1e-9);
  // A box face at 70 % of that depth: closer points move more than the floor's.
  const Eigen::Vector2d on_box = *ProjectWithDepth({320, 400}, 0.7 * floor_depth, c1, c2, k);
  EXPECT_GT((on_box - on_floor).norm(), 5.0);
}

TEST(SolveGroundMotion, TwoNoiseFreeCorrespondencesGiveTheExactMotion) {
  const CameraIntrinsics k;
  int solved = 0;
  for (unsigned seed = 0; seed < 40; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> yaw(-8, 8), step(-0.15, 0.15), pitch(10, 35),
        roll(-4, 4);
    const double p = pitch(rng), r = roll(rng);
    const Eigen::Isometry3d c1 = Pose(0, 0, 30, p, r);
    const Eigen::Isometry3d c2 = Pose(step(rng), step(rng), 30 + yaw(rng), p, r);
    const PairTruth t = TruePair(c1, c2, 0, k);
    const Correspondences c = FloorPoints(c1, c2, k, 2, seed + 100);
    std::vector<Eigen::Vector2d> n1, n2;
    for (int i = 0; i < 2; ++i) {
      n1.push_back(*NormalizePixel(c.x1[i], k, t.r1));
      n2.push_back(*NormalizePixel(c.x2[i], k, t.r1));
    }
    const std::optional<GroundMotion> m = SolveGroundMotion(n1, n2);
    ASSERT_TRUE(m.has_value()) << seed;
    EXPECT_NEAR(m->theta_rad, t.motion.theta_rad, 1e-9) << seed;
    EXPECT_NEAR(m->x0_over_d, t.motion.x0_over_d, 1e-9) << seed;
    EXPECT_NEAR(m->z0_over_d, t.motion.z0_over_d, 1e-9) << seed;
    ++solved;
  }
  EXPECT_EQ(solved, 40);
}

TEST(SolveGroundMotion, LeastSquaresOverManyAndDegenerateSamples) {
  const CameraIntrinsics k;
  const Eigen::Isometry3d c1 = Pose(0, 0, 0), c2 = Pose(0.02, 0.1, -3);
  const PairTruth t = TruePair(c1, c2, 0, k);
  const Correspondences c = FloorPoints(c1, c2, k, 30, 7);
  std::vector<Eigen::Vector2d> n1, n2;
  for (std::size_t i = 0; i < c.x1.size(); ++i) {
    n1.push_back(*NormalizePixel(c.x1[i], k, t.r1));
    n2.push_back(*NormalizePixel(c.x2[i], k, t.r1));
  }
  const std::optional<GroundMotion> m = SolveGroundMotion(n1, n2);
  ASSERT_TRUE(m.has_value());
  EXPECT_NEAR(m->theta_rad, t.motion.theta_rad, 1e-9);
  EXPECT_NEAR(m->z0_over_d, t.motion.z0_over_d, 1e-9);
  // The same point twice is one correspondence: four unknowns, two equations.
  EXPECT_FALSE(SolveGroundMotion({n1[0], n1[0]}, {n2[0], n2[0]}).has_value());
  // On the horizon (v = 0) a point says nothing about the translation.
  EXPECT_FALSE(SolveGroundMotion({{0.1, 0}, {-0.3, 0}}, {{0.1, 0}, {-0.3, 0}}).has_value());
}

TEST(FitGroundForm, AcceptsTheFloorAtAnyScaleAndRejectsAWall) {
  const GroundMotion truth{0.05, -0.02, -0.2};
  const GroundFormFit floor = FitGroundForm(-3.7 * truth.Normalized());
  ASSERT_TRUE(floor.valid);
  EXPECT_LT(floor.deviation, 1e-12);
  EXPECT_NEAR(floor.motion.theta_rad, 0.05, 1e-12);
  EXPECT_NEAR(floor.motion.x0_over_d, -0.02, 1e-12);
  EXPECT_NEAR(floor.motion.z0_over_d, -0.2, 1e-12);
  // A wall 2 m ahead (z = 2 in the level frame, normal along z) under the same motion:
  // Ĥ = R_y (I - t nᵀ / 2) with n = (0, 0, 1).
  const double c = std::cos(0.05), s = std::sin(0.05);
  Eigen::Matrix3d ry;
  ry << c, 0, s, 0, 1, 0, -s, 0, c;
  const Eigen::Vector3d t(0, 0, 0.12);
  const Eigen::Matrix3d wall =
      ry * (Eigen::Matrix3d::Identity() - t * Eigen::RowVector3d(0, 0, 0.5));
  const GroundFormFit fit = FitGroundForm(wall);
  ASSERT_TRUE(fit.valid);
  EXPECT_GT(fit.deviation, 0.05);
  EXPECT_FALSE(FitGroundForm(Eigen::Matrix3d::Zero()).valid);
}

TEST(SymmetricTransferError, ZeroForExactCorrespondencesAndPixelsOtherwise) {
  Eigen::Matrix3d h = Eigen::Matrix3d::Identity();
  h(0, 2) = 3;  // a shift of 3 px
  const Eigen::Matrix3d inverse = h.inverse();
  EXPECT_NEAR(SymmetricTransferError(h, inverse, {10, 20}, {13, 20}), 0, 1e-12);
  EXPECT_NEAR(SymmetricTransferError(h, inverse, {10, 20}, {15, 20}), 2, 1e-12);
}

}  // namespace
}  // namespace floorbench
