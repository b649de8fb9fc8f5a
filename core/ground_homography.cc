#include "core/ground_homography.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "core/types.h"

namespace floorbench {
namespace {

Eigen::Matrix3d KInverse(const CameraIntrinsics& k) {
  Eigen::Matrix3d m;
  m << 1 / k.fx, 0, -k.cx / k.fx, 0, 1 / k.fy, -k.cy / k.fy, 0, 0, 1;
  return m;
}

// R_y(θ) of eq. 7: what the second level frame is of the first, turned by θ to the left.
Eigen::Matrix3d RotationY(double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix3d r;
  r << c, 0, s, 0, 1, 0, -s, 0, c;
  return r;
}

std::optional<Eigen::Vector2d> Dehomogenise(const Eigen::Vector3d& p) {
  if (!(p.z() > 1e-12) || !p.allFinite()) return std::nullopt;
  return Eigen::Vector2d(p.x() / p.z(), p.y() / p.z());
}

// With θ fixed, (a, b) by least squares from the same two equations per correspondence.
bool SolveTranslation(const std::vector<Eigen::Vector2d>& p, const std::vector<Eigen::Vector2d>& q,
                      double c, double s, double* a, double* b) {
  Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
  Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double u = p[i].x(), v = p[i].y(), u2 = q[i].x(), v2 = q[i].y();
    const Eigen::Vector2d row1(-v, u2 * v), row2(0, v * v2);
    const double r1 = -(c * (u2 - u) - s * (u * u2 + 1)), r2 = v - c * v2 + s * u * v2;
    normal += row1 * row1.transpose() + row2 * row2.transpose();
    rhs += row1 * r1 + row2 * r2;
  }
  const Eigen::JacobiSVD<Eigen::Matrix2d> svd(normal);
  if (!(svd.singularValues()(1) > 1e-12 * svd.singularValues()(0))) return false;
  const Eigen::Vector2d ab = normal.ldlt().solve(rhs);
  if (!ab.allFinite()) return false;
  *a = ab.x();
  *b = ab.y();
  return true;
}

}  // namespace

LevelRotation LevelRotation::FromAngles(double pitch_deg, double roll_deg,
                                        std::optional<double> height_m) {
  LevelRotation r;
  r.camera_from_level = (Eigen::AngleAxisd(-roll_deg / kDegPerRad, Eigen::Vector3d::UnitZ()) *
                         Eigen::AngleAxisd(pitch_deg / kDegPerRad, Eigen::Vector3d::UnitX()))
                            .toRotationMatrix();
  r.height_m = height_m;
  return r;
}

// Gravity in the camera frame is R1's second column: (sin r cos p, cos r cos p, sin p).
double LevelRotation::PitchDeg() const {
  return std::asin(std::clamp(camera_from_level(2, 1), -1.0, 1.0)) * kDegPerRad;
}

double LevelRotation::RollDeg() const {
  return std::atan2(camera_from_level(0, 1), camera_from_level(1, 1)) * kDegPerRad;
}

void LevelRotation::Check() const {
  const Eigen::Matrix3d& r = camera_from_level;
  if (!r.allFinite() ||
      (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      r.determinant() < 0) {
    throw OptionError("camera_from_level", "must be a rotation matrix (orthonormal, det +1)");
  }
  if (height_m && !(std::isfinite(*height_m) && *height_m > 0)) {
    throw OptionError("height_m", "must be > 0 metres");
  }
}

Eigen::Matrix3d GroundMotion::Normalized() const {
  const double c = std::cos(theta_rad), s = std::sin(theta_rad);
  Eigen::Matrix3d h;
  h << c, x0_over_d, s, 0, 1, 0, -s, z0_over_d, c;
  return h;
}

Eigen::Matrix3d GroundMotion::Pixel(const CameraIntrinsics& k, const LevelRotation& r1) const {
  const Eigen::Matrix3d kr = k.Matrix() * r1.camera_from_level;
  const Eigen::Matrix3d kr_inverse = r1.camera_from_level.transpose() * KInverse(k);
  return kr * Normalized() * kr_inverse;
}

double GroundMotion::TranslationOverHeight() const { return std::hypot(x0_over_d, z0_over_d); }

PlanarMotion ToPlanarMotion(const GroundMotion& m) {
  // t / d = -R_y(θ)ᵀ (a, 0, b): the second camera's centre in the first level frame.
  const double c = std::cos(m.theta_rad), s = std::sin(m.theta_rad);
  PlanarMotion p;
  p.yaw_left_deg = m.theta_rad * kDegPerRad;
  p.right_over_height = s * m.z0_over_d - c * m.x0_over_d;
  p.forward_over_height = -(s * m.x0_over_d + c * m.z0_over_d);
  return p;
}

GroundMotion FromPlanarMotion(const PlanarMotion& p) {
  GroundMotion m;
  m.theta_rad = p.yaw_left_deg / kDegPerRad;
  const double c = std::cos(m.theta_rad), s = std::sin(m.theta_rad);
  m.x0_over_d = -(c * p.right_over_height + s * p.forward_over_height);
  m.z0_over_d = s * p.right_over_height - c * p.forward_over_height;
  return m;
}

std::optional<Eigen::Vector2d> NormalizePixel(const Eigen::Vector2d& pixel,
                                              const CameraIntrinsics& k, const LevelRotation& r1) {
  const Eigen::Vector3d ray = r1.camera_from_level.transpose() * k.Ray(pixel.x(), pixel.y());
  if (!(ray.z() > 1e-9)) return std::nullopt;
  return Eigen::Vector2d(ray.x() / ray.z(), ray.y() / ray.z());
}

std::optional<Eigen::Vector2d> Transfer(const Eigen::Matrix3d& h, const Eigen::Vector2d& p) {
  return Dehomogenise(h * p.homogeneous());
}

void AppendGroundEquations(const Eigen::Vector2d& p, const Eigen::Vector2d& q,
                           std::vector<Eigen::Vector4d>* rows, std::vector<double>* rhs) {
  const double u = p.x(), v = p.y(), u2 = q.x(), v2 = q.y();
  rows->emplace_back(u2 - u, -(u * u2 + 1), -v, u2 * v);
  rhs->push_back(0);
  rows->emplace_back(v2, -u * v2, 0, v * v2);
  rhs->push_back(v);
}

std::optional<GroundMotion> SolveGroundMotion(const std::vector<Eigen::Vector2d>& p,
                                              const std::vector<Eigen::Vector2d>& q) {
  if (p.size() != q.size() || p.size() < 2) return std::nullopt;
  std::vector<Eigen::Vector4d> rows;
  std::vector<double> rhs;
  rows.reserve(2 * p.size());
  rhs.reserve(2 * p.size());
  for (std::size_t i = 0; i < p.size(); ++i) AppendGroundEquations(p[i], q[i], &rows, &rhs);
  Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
  Eigen::Vector4d b = Eigen::Vector4d::Zero();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    normal += rows[i] * rows[i].transpose();
    b += rows[i] * rhs[i];
  }
  // Rank 4 or nothing: the condition of AᵀA is the square of A's.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eigen(normal);
  const double largest = eigen.eigenvalues()(3);
  if (!(largest > 0) || !(eigen.eigenvalues()(0) > 1e-14 * largest)) return std::nullopt;
  const Eigen::Vector4d x = normal.ldlt().solve(b);
  const double norm = std::hypot(x(0), x(1));
  // Far from cos² + sin² = 1: the sample is no ground pair (or too noisy to tell).
  if (!x.allFinite() || norm < 0.75 || norm > 1.25) return std::nullopt;
  GroundMotion m;
  m.theta_rad = std::atan2(x(1), x(0));
  m.x0_over_d = x(2);
  m.z0_over_d = x(3);
  SolveTranslation(p, q, std::cos(m.theta_rad), std::sin(m.theta_rad), &m.x0_over_d, &m.z0_over_d);
  return m;
}

GroundFormFit FitGroundForm(const Eigen::Matrix3d& h) {
  GroundFormFit fit;
  if (!h.allFinite() || !(std::abs(h(1, 1)) > 1e-9 * h.cwiseAbs().maxCoeff())) return fit;
  const Eigen::Matrix3d m = h / h(1, 1);
  fit.motion.theta_rad = std::atan2(m(0, 2) - m(2, 0), m(0, 0) + m(2, 2));
  fit.motion.x0_over_d = m(0, 1);
  fit.motion.z0_over_d = m(2, 1);
  fit.deviation = (m - fit.motion.Normalized()).norm();
  fit.valid = std::isfinite(fit.deviation);
  return fit;
}

double SymmetricTransferError(const Eigen::Matrix3d& h, const Eigen::Matrix3d& h_inverse,
                              const Eigen::Vector2d& x1, const Eigen::Vector2d& x2) {
  const Eigen::Vector3d forward = h * x1.homogeneous(), backward = h_inverse * x2.homogeneous();
  if (std::abs(forward.z()) < 1e-12 || std::abs(backward.z()) < 1e-12) {
    return std::numeric_limits<double>::infinity();
  }
  const double e1 = (forward.hnormalized() - x2).squaredNorm();
  const double e2 = (backward.hnormalized() - x1).squaredNorm();
  return std::sqrt(0.5 * (e1 + e2));
}

LevelRotation LevelRotationOfPose(const Eigen::Isometry3d& world_from_camera, double floor_y,
                                  bool with_height) {
  const Eigen::Matrix3d world_from_cam = world_from_camera.linear();
  const Eigen::Vector3d down(0, -1, 0);
  Eigen::Vector3d forward = world_from_cam.col(2);
  forward.y() = 0;
  if (!(forward.norm() > 1e-9)) {
    throw std::invalid_argument("LevelRotationOfPose: the optical axis is vertical");
  }
  forward.normalize();
  Eigen::Matrix3d world_from_level;
  world_from_level.col(0) = down.cross(forward);
  world_from_level.col(1) = down;
  world_from_level.col(2) = forward;
  LevelRotation r1;
  r1.camera_from_level = world_from_cam.transpose() * world_from_level;
  if (with_height) r1.height_m = world_from_camera.translation().y() - floor_y;
  return r1;
}

PairTruth TruePair(const Eigen::Isometry3d& world_from_camera1,
                   const Eigen::Isometry3d& world_from_camera2, double floor_y,
                   const CameraIntrinsics& k) {
  PairTruth truth;
  truth.r1 = LevelRotationOfPose(world_from_camera1, floor_y);
  const LevelRotation r1_second = LevelRotationOfPose(world_from_camera2, floor_y);
  truth.height_m = *truth.r1.height_m;
  const Eigen::Matrix3d world_from_level1 =
      world_from_camera1.linear() * truth.r1.camera_from_level;
  const Eigen::Matrix3d world_from_level2 =
      world_from_camera2.linear() * r1_second.camera_from_level;
  const Eigen::Matrix3d level2_from_level1 = world_from_level2.transpose() * world_from_level1;
  const Eigen::Vector3d t = world_from_level1.transpose() *
                            (world_from_camera2.translation() - world_from_camera1.translation());
  const double theta = std::atan2(level2_from_level1(0, 2), level2_from_level1(0, 0));
  const Eigen::Vector3d seen = -RotationY(theta) * t / truth.height_m;
  truth.motion = {theta, seen.x(), seen.z()};
  truth.planar = ToPlanarMotion(truth.motion);
  const Eigen::AngleAxisd tilt(truth.r1.camera_from_level.transpose() *
                               r1_second.camera_from_level);
  truth.relative_tilt_deg = std::abs(tilt.angle()) * kDegPerRad;
  // The floor's exact homography, whatever the rig does: H = K (R + t nᵀ / h) K⁻¹ in camera 1.
  const Eigen::Isometry3d camera2_from_camera1 = world_from_camera2.inverse() * world_from_camera1;
  const Eigen::Vector3d down_in_camera1 =
      world_from_camera1.linear().transpose() * Eigen::Vector3d(0, -1, 0);
  const Eigen::Matrix3d plane = camera2_from_camera1.linear() + camera2_from_camera1.translation() *
                                                                    down_in_camera1.transpose() /
                                                                    truth.height_m;
  truth.homography = k.Matrix() * plane * KInverse(k);
  truth.homography /= truth.homography(2, 2);
  return truth;
}

std::optional<Eigen::Vector2d> ProjectWithDepth(const Eigen::Vector2d& x1, double depth_m,
                                                const Eigen::Isometry3d& world_from_camera1,
                                                const Eigen::Isometry3d& world_from_camera2,
                                                const CameraIntrinsics& k) {
  const Eigen::Vector3d p_in_camera1 = depth_m * k.Ray(x1.x(), x1.y());
  const Eigen::Vector3d p_in_camera2 =
      world_from_camera2.inverse() * (world_from_camera1 * p_in_camera1);
  if (!(p_in_camera2.z() > 1e-9)) return std::nullopt;
  return k.Project(p_in_camera2);
}

}  // namespace floorbench
