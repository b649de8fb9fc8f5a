#include "core/r1_calibration.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <stdexcept>

#include "core/depth_io.h"
#include "core/mono_features.h"

namespace floorbench {
namespace {

// Points whose spread across their main direction is below this fraction of the spread along it
// are taken as collinear: no plane (or no view of it) follows from them.
constexpr double kMinSpreadRatio = 1e-3;
// Within this angle of vertical the optical axis gives no heading on the floor.
constexpr double kMinAxisFromVerticalDeg = 1.0;
// The angles and the matrix of one R1.json must agree this well.
constexpr double kAngleAgreementDeg = 0.01;
constexpr int kMaxBoardCorners = 1000;

R1Calibration Degenerate(std::string message) {
  R1Calibration out;
  out.status = Status::kDegenerate;
  out.message = std::move(message);
  return out;
}

// sqrt(smallest / largest eigenvalue) of the points' scatter: 0 for collinear points.
double SpreadRatio(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& p : points) scatter += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(scatter);
  const Eigen::Vector2d values = eigen.eigenvalues();  // ascending
  if (!(values(1) > 0)) return 0;
  return std::sqrt(std::max(values(0), 0.0) / values(1));
}

std::vector<cv::Point2d> ToCv(const std::vector<Eigen::Vector2d>& points) {
  std::vector<cv::Point2d> out;
  out.reserve(points.size());
  for (const Eigen::Vector2d& p : points) out.emplace_back(p.x(), p.y());
  return out;
}

// The board's pose in the camera (camera_from_board) from H = K [r1 r2 t] (§4.1): columns scaled
// by the mean of |p1| and |p2|, signed so that the board lies in front of the camera, then the
// nearest rotation. False when the points lie on both sides of the camera.
bool PoseFromHomography(const Eigen::Matrix3d& h, const CameraIntrinsics& k,
                        const std::vector<Eigen::Vector2d>& floor_m, Eigen::Matrix3d* rotation,
                        Eigen::Vector3d* translation) {
  const Eigen::Matrix3d m = k.Matrix().inverse() * h;
  int in_front = 0;
  for (const Eigen::Vector2d& x : floor_m) in_front += (m * x.homogeneous()).z() > 0;
  if (in_front != 0 && in_front != static_cast<int>(floor_m.size())) return false;
  const double sign = in_front == 0 ? -1.0 : 1.0;
  Eigen::Matrix3d r;
  r.col(0) = sign * m.col(0).normalized();
  r.col(1) = sign * m.col(1).normalized();
  r.col(2) = r.col(0).cross(r.col(1));
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  *rotation = svd.matrixU() * svd.matrixV().transpose();
  *translation = sign * 2.0 / (m.col(0).norm() + m.col(1).norm()) * m.col(2);
  return rotation->allFinite() && translation->allFinite();
}

// Levenberg-Marquardt on the reprojection error from the homography's pose; the RMS in pixels.
double RefinePose(const std::vector<Eigen::Vector2d>& floor_m,
                  const std::vector<Eigen::Vector2d>& pixels, const CameraIntrinsics& k,
                  Eigen::Matrix3d* rotation, Eigen::Vector3d* translation) {
  std::vector<cv::Point3d> object;
  for (const Eigen::Vector2d& x : floor_m) object.emplace_back(x.x(), x.y(), 0.0);
  const std::vector<cv::Point2d> image = ToCv(pixels);
  cv::Mat k_cv, r_cv, rvec, tvec;
  cv::eigen2cv(k.Matrix(), k_cv);
  cv::eigen2cv(*rotation, r_cv);
  cv::Rodrigues(r_cv, rvec);
  cv::eigen2cv(*translation, tvec);
  cv::solvePnPRefineLM(
      object, image, k_cv, cv::noArray(), rvec, tvec,
      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-15));
  cv::Rodrigues(rvec, r_cv);
  Eigen::Matrix3d refined_r;
  Eigen::Vector3d refined_t;
  cv::cv2eigen(r_cv, refined_r);
  cv::cv2eigen(tvec, refined_t);
  // Kept only when it is a pose that still has every point in front of the camera.
  bool in_front = refined_r.allFinite() && refined_t.allFinite();
  for (const cv::Point3d& x : object) {
    in_front = in_front && (refined_r * Eigen::Vector3d(x.x, x.y, 0) + refined_t).z() > 0;
  }
  if (in_front) {
    *rotation = refined_r;
    *translation = refined_t;
  }
  double sum = 0;
  for (std::size_t i = 0; i < floor_m.size(); ++i) {
    const Eigen::Vector3d p =
        *rotation * Eigen::Vector3d(floor_m[i].x(), floor_m[i].y(), 0) + *translation;
    sum += (k.Project(p) - pixels[i]).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(floor_m.size()));
}

// The smallest image distance between neighbouring corners of the grid.
double MinCornerSpacing(const std::vector<cv::Point2f>& corners, const BoardSpec& board) {
  const auto at = [&](int i, int j) {
    return corners[static_cast<std::size_t>(j * board.cols + i)];
  };
  double spacing = std::numeric_limits<double>::infinity();
  for (int j = 0; j < board.rows; ++j) {
    for (int i = 0; i < board.cols; ++i) {
      if (i + 1 < board.cols) spacing = std::min(spacing, cv::norm(at(i, j) - at(i + 1, j)));
      if (j + 1 < board.rows) spacing = std::min(spacing, cv::norm(at(i, j) - at(i, j + 1)));
    }
  }
  return spacing;
}

// findChessboardCornersSB finds the board (exhaustively when its quick search fails); on a
// foreshortened floor board its corners are off by 0.2-0.7 px, and cornerSubPix in a window that
// stays inside the smallest square brings them to 0.04-0.06 px RMS on exact renders (what
// findChessboardCorners + cornerSubPix reach too, but that search takes seconds on a textured
// floor without a board).
bool FindCorners(const cv::Mat1b& grey, const BoardSpec& board, std::vector<cv::Point2f>* corners) {
  const cv::Size size(board.cols, board.rows);
  const std::size_t count = static_cast<std::size_t>(board.cols) * board.rows;
  bool found = cv::findChessboardCornersSB(grey, size, *corners, 0);
  if (!found || corners->size() != count) {
    found = cv::findChessboardCornersSB(grey, size, *corners, cv::CALIB_CB_EXHAUSTIVE);
  }
  if (!found || corners->size() != count) return false;
  const int half_window =
      std::clamp(static_cast<int>(0.4 * MinCornerSpacing(*corners, board)), 2, 10);
  cv::cornerSubPix(grey, *corners, cv::Size(half_window, half_window), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS | cv::TermCriteria::COUNT, 100, 1e-4));
  return true;
}

// Numbers as R1.json writes them (they read back exactly) and as messages show them.
std::string Number(double x) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.17g", x);
  return text;
}
std::string Short(double x) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.6g", x);
  return text;
}

// Typed fields of one R1.json; every failure names the file and the key.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& problem) const {
    throw InputError(file_ + ": " + (key.empty() ? "" : key + ": ") + problem);
  }

  double Number(const cv::FileNode& node, const std::string& key) const {
    if (!node.isInt() && !node.isReal()) Fail(key, "must be a number");
    const double value = static_cast<double>(node);
    if (!std::isfinite(value)) Fail(key, "must be finite");
    return value;
  }

  Eigen::Matrix3d Matrix(const cv::FileNode& node, const std::string& key) const {
    const char* const shape = "must be 3 rows of 3 numbers, [[r00, r01, r02], [...], [...]]";
    if (!node.isSeq() || node.size() != 3) Fail(key, shape);
    Eigen::Matrix3d m;
    for (int i = 0; i < 3; ++i) {
      const cv::FileNode row = node[i];
      if (!row.isSeq() || row.size() != 3) Fail(key, shape);
      for (int j = 0; j < 3; ++j) {
        m(i, j) = Number(row[j], key + "[" + std::to_string(i) + "][" + std::to_string(j) + "]");
      }
    }
    return m;
  }

 private:
  std::string file_;
};

cv::FileStorage OpenJson(const std::string& path) {
  cv::FileStorage fs = OpenJsonFile(path);
  if (!fs.root().isMap()) throw InputError(path + ": not a valid JSON object");
  return fs;
}

double AngleDifferenceDeg(double a, double b) { return std::abs(std::remainder(a - b, 360.0)); }

}  // namespace

void BoardSpec::Check() const {
  if (cols < 3 || rows < 3 || cols > kMaxBoardCorners || rows > kMaxBoardCorners) {
    throw OptionError("board", "needs 3 to " + std::to_string(kMaxBoardCorners) +
                                   " inner corners a side, got " + std::to_string(cols) + "x" +
                                   std::to_string(rows));
  }
  if (!(std::isfinite(square_m) && square_m > 0)) {
    throw OptionError("square", "must be > 0 metres");
  }
}

BoardSpec ParseBoard(const std::string& text, double square_m, const std::string& source) {
  static const std::regex kPattern("([0-9]{1,6})[xX]([0-9]{1,6})");
  std::smatch match;
  if (!std::regex_match(text, match, kPattern)) {
    throw InputError(source + ": '" + text +
                     "' is not COLSxROWS, the board's inner corners (e.g. 8x5 for 9 x 6 squares)");
  }
  BoardSpec board;
  board.cols = std::stoi(match[1].str());
  board.rows = std::stoi(match[2].str());
  board.square_m = square_m;
  CheckAt(board, source);
  return board;
}

R1Calibration R1FromFloorPoints(const std::vector<Eigen::Vector2d>& floor_m,
                                const std::vector<Eigen::Vector2d>& pixels,
                                const CameraIntrinsics& k) {
  if (floor_m.size() != pixels.size()) {
    throw std::invalid_argument("R1FromFloorPoints: as many pixels as floor points needed");
  }
  k.Check(/*require_size=*/false);
  if (floor_m.size() < 4) {
    return Degenerate("needs at least 4 floor points, got " + std::to_string(floor_m.size()));
  }
  for (std::size_t i = 0; i < floor_m.size(); ++i) {
    if (!floor_m[i].allFinite() || !pixels[i].allFinite()) {
      return Degenerate("point " + std::to_string(i) + " is not finite");
    }
  }
  if (SpreadRatio(floor_m) < kMinSpreadRatio) return Degenerate("the floor points are collinear");
  if (SpreadRatio(pixels) < kMinSpreadRatio) {
    return Degenerate("the pixels are collinear: the floor is seen edge-on");
  }
  // Method 0: the normalised DLT on all points, then Levenberg-Marquardt on the transfer error.
  const cv::Mat h_cv = cv::findHomography(ToCv(floor_m), ToCv(pixels), 0);
  if (h_cv.empty()) return Degenerate("no homography fits the points");
  Eigen::Matrix3d h;
  cv::cv2eigen(h_cv, h);
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  if (!h.allFinite() || !PoseFromHomography(h, k, floor_m, &rotation, &translation)) {
    return Degenerate("the floor points lie on both sides of the camera");
  }
  R1Calibration out;
  out.reprojection_rms_px = RefinePose(floor_m, pixels, k, &rotation, &translation);
  // Gravity points from the camera onto the plane, along its normal.
  const Eigen::Vector3d normal = rotation.col(2);
  const double distance = normal.dot(translation);
  const Eigen::Vector3d gravity = distance > 0 ? normal : Eigen::Vector3d(-normal);
  const double from_vertical_deg = std::acos(std::min(1.0, std::abs(gravity.z()))) * kDegPerRad;
  if (from_vertical_deg < kMinAxisFromVerticalDeg) {
    return Degenerate("the optical axis is within " + Short(kMinAxisFromVerticalDeg) +
                      " deg of the floor normal: no heading on the floor");
  }
  if (!(gravity.y() > 0)) {
    return Degenerate(
        "the camera is below the plane (or upside down): the floor must lie towards the image's "
        "bottom");
  }
  out.r1 = LevelRotation::FromAngles(std::asin(gravity.z()) * kDegPerRad,
                                     std::atan2(gravity.x(), gravity.y()) * kDegPerRad,
                                     std::abs(distance));
  return out;
}

R1Calibration CalibrateR1(const cv::Mat& image, const BoardSpec& board, const CameraIntrinsics& k) {
  board.Check();
  const cv::Mat1b grey = ToGrey(image);
  std::vector<cv::Point2f> corners;
  if (!FindCorners(grey, board, &corners)) {
    R1Calibration out;
    out.status = Status::kNoGroundFound;
    out.message = "no checkerboard of " + std::to_string(board.cols) + "x" +
                  std::to_string(board.rows) + " inner corners found";
    return out;
  }
  std::vector<Eigen::Vector2d> floor_m, pixels;
  for (int j = 0; j < board.rows; ++j) {
    for (int i = 0; i < board.cols; ++i) {
      floor_m.emplace_back(i * board.square_m, j * board.square_m);
      const cv::Point2f& c = corners[static_cast<std::size_t>(j * board.cols + i)];
      pixels.emplace_back(c.x, c.y);
    }
  }
  R1Calibration out = R1FromFloorPoints(floor_m, pixels, k);
  out.corners = std::move(corners);
  return out;
}

LevelRotation ReadR1(const std::string& path) {
  const cv::FileStorage fs = OpenJson(path);
  const Reader r(path);
  const cv::FileNode root = fs.root();
  for (const std::string& key : root.keys()) {
    if (key != "pitch_deg" && key != "roll_deg" && key != "height_m" &&
        key != "camera_from_level") {
      r.Fail(key, "unknown key (R1.json has pitch_deg, roll_deg, height_m, camera_from_level)");
    }
  }
  const bool has_pitch = !root["pitch_deg"].empty(), has_roll = !root["roll_deg"].empty();
  const bool has_matrix = !root["camera_from_level"].empty();
  if (has_pitch != has_roll) r.Fail(has_pitch ? "roll_deg" : "pitch_deg", "missing");
  if (!has_pitch && !has_matrix) r.Fail("", "needs pitch_deg and roll_deg, or camera_from_level");
  std::optional<double> height;
  if (!root["height_m"].empty()) {
    height = r.Number(root["height_m"], "height_m");
    if (!(*height > 0)) r.Fail("height_m", "must be > 0 metres");
  }
  LevelRotation r1;
  if (has_pitch) {
    const double pitch = r.Number(root["pitch_deg"], "pitch_deg");
    const double roll = r.Number(root["roll_deg"], "roll_deg");
    if (!(std::abs(pitch) < 90)) r.Fail("pitch_deg", "must be in (-90, 90)");
    if (!(std::abs(roll) <= 180)) r.Fail("roll_deg", "must be in [-180, 180]");
    r1 = LevelRotation::FromAngles(pitch, roll);
  }
  if (has_matrix) {
    const LevelRotation from_angles = r1;
    r1.camera_from_level = r.Matrix(root["camera_from_level"], "camera_from_level");
    CheckAt(r1, path);
    if (has_pitch &&
        (AngleDifferenceDeg(r1.PitchDeg(), from_angles.PitchDeg()) > kAngleAgreementDeg ||
         AngleDifferenceDeg(r1.RollDeg(), from_angles.RollDeg()) > kAngleAgreementDeg)) {
      r.Fail("", "pitch_deg and roll_deg (" + Short(from_angles.PitchDeg()) + ", " +
                     Short(from_angles.RollDeg()) + ") disagree with camera_from_level's (" +
                     Short(r1.PitchDeg()) + ", " + Short(r1.RollDeg()) + ") by more than " +
                     Short(kAngleAgreementDeg) + " deg");
    }
  }
  r1.height_m = height;
  return r1;
}

std::string R1Json(const LevelRotation& r1) {
  r1.Check();
  std::string json = "{\n  \"pitch_deg\": " + Number(r1.PitchDeg()) +
                     ",\n  \"roll_deg\": " + Number(r1.RollDeg()) + ",\n";
  if (r1.height_m) json += "  \"height_m\": " + Number(*r1.height_m) + ",\n";
  json += "  \"camera_from_level\": [\n";
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d row = r1.camera_from_level.row(i);
    json += "    [" + Number(row.x()) + ", " + Number(row.y()) + ", " + Number(row.z()) + "]" +
            (i < 2 ? ",\n" : "\n");
  }
  return json + "  ]\n}\n";
}

void WriteR1(const LevelRotation& r1, const std::string& path) {
  WriteTextAtomic(R1Json(r1), path);
}

}  // namespace floorbench
