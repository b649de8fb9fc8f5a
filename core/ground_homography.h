// The ground's normalized homography (Zhou & Li, eq. 9) and the geometry around it: the level
// rotation R1, the 3-DOF ground motion, its physical reading, the 2-point solver, the fit of a
// general homography to eq. 9, and the truth of a pair from two camera poses.
//
// Frames: the camera frame is OpenCV's (x right, y down, z forward). The level frame shares the
// camera's centre, has y down along gravity and z forward along the robot's heading (x = y × z,
// right). R1 = camera_from_level. A pixel x normalises to the level ray p = (K R1)⁻¹ x, written
// (u, v) = (p.x / p.z, p.y / p.z); floor points have v > 0 (below the horizon, v = 0).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"

namespace floorbench {

// R1: the camera's rotation from the level frame, with the camera's height above the floor when
// it is known (a checkerboard calibration measures it).
struct LevelRotation {
  Eigen::Matrix3d camera_from_level = Eigen::Matrix3d::Identity();
  std::optional<double> height_m;

  // floorbench's angle conventions (docs/formats.md): pitch down positive, then roll about the
  // optical axis, right side down positive. R1 = Rz(-roll) Rx(pitch).
  static LevelRotation FromAngles(double pitch_deg, double roll_deg,
                                  std::optional<double> height_m = std::nullopt);
  double PitchDeg() const;
  double RollDeg() const;
  // Throws OptionError("camera_from_level", ...) unless the matrix is a rotation (det +1,
  // orthonormal to 1e-6), or OptionError("height_m", ...) for a height that is not > 0.
  void Check() const;
};

// The ground's normalized homography between two views in eq. 9's three parameters:
//   Ĥ = [[cos θ, a, sin θ], [0, 1, 0], [-sin θ, b, cos θ]],  a = x0/d, b = z0/d,
// with (x0, 0, z0) = -R_y(θ) t the first camera's centre seen from the second level frame, t the
// second camera's centre in the first level frame and d the camera's height above the floor.
struct GroundMotion {
  double theta_rad = 0;
  double x0_over_d = 0;
  double z0_over_d = 0;

  Eigen::Matrix3d Normalized() const;  // Ĥ
  // The pixel homography from view 1 to view 2: K R1 Ĥ R1ᵀ K⁻¹.
  Eigen::Matrix3d Pixel(const CameraIntrinsics& k, const LevelRotation& r1) const;
  double TranslationOverHeight() const;  // |(x0, z0)| / d, what the no-motion gate reads
};

// The robot's motion from view 1 to view 2 in view 1's level frame.
struct PlanarMotion {
  double yaw_left_deg = 0;         // about the floor normal, counter-clockwise seen from above
  double forward_over_height = 0;  // the camera's translation along the heading, over d
  double right_over_height = 0;    // and to the right, over d
};

PlanarMotion ToPlanarMotion(const GroundMotion& motion);
GroundMotion FromPlanarMotion(const PlanarMotion& motion);

// A pixel's level ray as (u, v), or nullopt when it does not point forward of the camera in the
// level frame (p.z <= 1e-9).
std::optional<Eigen::Vector2d> NormalizePixel(const Eigen::Vector2d& pixel,
                                              const CameraIntrinsics& k, const LevelRotation& r1);

// Where Ĥ sends a normalized point (u, v); nullopt when it maps to or behind the horizon.
std::optional<Eigen::Vector2d> Transfer(const Eigen::Matrix3d& h, const Eigen::Vector2d& p);

// The two linear equations of one correspondence p -> q under eq. 9 (homography-ground.md):
// rows of A (4 columns: cos θ, sin θ, a, b) and right-hand sides r, appended.
void AppendGroundEquations(const Eigen::Vector2d& p, const Eigen::Vector2d& q,
                           std::vector<Eigen::Vector4d>* rows, std::vector<double>* rhs);

// The ground motion through normalized correspondences p[i] -> q[i]: a linear solve (exact for two,
// least squares for more) of (cos θ, sin θ, a, b), then θ from (cos θ, sin θ) and (a, b) re-solved
// with θ fixed. nullopt when the system is degenerate (rank < 4: coincident or collinear-with-the-
// horizon samples, or all near v = 0) or the solution is not finite.
std::optional<GroundMotion> SolveGroundMotion(const std::vector<Eigen::Vector2d>& p,
                                              const std::vector<Eigen::Vector2d>& q);

// How far a general normalized homography is from eq. 9, and the nearest ground motion.
struct GroundFormFit {
  GroundMotion motion;
  // Frobenius distance between Ĥ, scaled so that its middle entry is 1, and eq. 9's matrix of
  // `motion`: 0 for a ground homography, of the order of the entries for any other plane.
  double deviation = 0;
  bool valid = false;  // false when Ĥ(1,1) is ~0 or the result is not finite
};
GroundFormFit FitGroundForm(const Eigen::Matrix3d& normalized_homography);

// Symmetric transfer error in pixels of x1 -> x2 under the pixel homography h (and its inverse):
// sqrt(|h x1 - x2|² + |h⁻¹ x2 - x1|²) / sqrt(2); infinity when a point maps to infinity.
double SymmetricTransferError(const Eigen::Matrix3d& h, const Eigen::Matrix3d& h_inverse,
                              const Eigen::Vector2d& x1, const Eigen::Vector2d& x2);

// The truth of a pair from the simulator's poses (world: y up, floor at y = floor_y).
struct PairTruth {
  LevelRotation r1;     // view 1's (pitch and roll from its pose, yaw along the heading)
  GroundMotion motion;  // in view 1's level frame: exact when view 2 has view 1's R1
  PlanarMotion planar;  // ToPlanarMotion(motion)
  double height_m = 0;  // view 1's camera above the floor
  Eigen::Matrix3d homography = Eigen::Matrix3d::Identity();  // the floor's pixel homography 1 -> 2
  double relative_tilt_deg = 0;  // how far view 2's R1 differs from view 1's (0 on a rigid rig)
};

// The level frame of a camera pose: heading = the optical axis projected on the floor (so a rig's
// yaw offset is part of the heading). world_from_camera.linear() must be a rotation whose optical
// axis is not vertical.
LevelRotation LevelRotationOfPose(const Eigen::Isometry3d& world_from_camera, double floor_y = 0,
                                  bool with_height = true);

PairTruth TruePair(const Eigen::Isometry3d& world_from_camera1,
                   const Eigen::Isometry3d& world_from_camera2, double floor_y,
                   const CameraIntrinsics& k);

// Where a frame-1 pixel with exact z-depth lands in frame 2 (pixel coordinates); nullopt when it is
// behind camera 2. The parallax of a point against the ground's motion is |this - H x1|.
std::optional<Eigen::Vector2d> ProjectWithDepth(const Eigen::Vector2d& x1, double depth_m,
                                                const Eigen::Isometry3d& world_from_camera1,
                                                const Eigen::Isometry3d& world_from_camera2,
                                                const CameraIntrinsics& k);

}  // namespace floorbench
