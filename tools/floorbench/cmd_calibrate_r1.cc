// floorbench calibrate-r1: the monocular camera's R1 (pitch, roll and height above the floor)
// from one image of a checkerboard lying on the floor (Zhou & Li §4.1), into R1.json.
#include <CLI/CLI.hpp>
#include <Eigen/Dense>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/depth_io.h"
#include "core/image_io.h"
#include "core/r1_calibration.h"
#include "core/types.h"
#include "tools/floorbench/commands.h"

namespace floorbench::cli {
namespace {

namespace fs = std::filesystem;

struct CalibrateR1Args {
  std::string image, board, intrinsics, out, overlay;
  double square_m = 0;
};

void CheckOutputs(const CalibrateR1Args& args) {
  if (SamePath(args.out, args.image)) throw InputError(args.out + ": --out names the input image");
  if (SamePath(args.overlay, args.image)) {
    throw InputError(args.overlay + ": --overlay names the input image");
  }
  if (SamePath(args.overlay, args.out)) {
    throw InputError(args.overlay + ": --overlay and --out name the same path");
  }
  if (!args.overlay.empty() &&
      ImageFormatOf(args.overlay).value_or(ImageFormat::kExr) == ImageFormat::kExr) {
    throw InputError(args.overlay + ": --overlay is not an image file name (.png, .jpg)");
  }
}

// Intrinsics without a size take the image's; with one, it must be the image's.
CameraIntrinsics ImageIntrinsics(const CalibrateR1Args& args, const cv::Mat& image) {
  CameraIntrinsics k = ReadIntrinsics(args.intrinsics);
  if (k.width == 0 && k.height == 0) {
    k.width = image.cols;
    k.height = image.rows;
  } else if (k.width != image.cols || k.height != image.rows) {
    throw InputError(args.image + ": the image is " + std::to_string(image.cols) + "x" +
                     std::to_string(image.rows) + " but " + args.intrinsics + " is for " +
                     std::to_string(k.width) + "x" + std::to_string(k.height));
  }
  return k;
}

// The floor's vanishing line: pixels whose level ray is horizontal, g · K⁻¹ x = 0.
void DrawHorizon(cv::Mat3b* overlay, const LevelRotation& r1, const CameraIntrinsics& k) {
  const Eigen::Vector3d g = r1.camera_from_level.col(1);
  Eigen::Matrix3d k_inverse;
  k_inverse << 1 / k.fx, 0, -k.cx / k.fx, 0, 1 / k.fy, -k.cy / k.fy, 0, 0, 1;
  const Eigen::Vector3d line = k_inverse.transpose() * g;  // a u + b v + c = 0
  const double a = line.x(), b = line.y(), c = line.z();
  const double w = overlay->cols, h = overlay->rows;
  cv::Point p1, p2;
  bool visible = false;
  if (std::abs(b) >= std::abs(a)) {
    const double v1 = -(c + a * -w) / b, v2 = -(c + a * 2 * w) / b;
    if (std::abs(v1) < 1e6 && std::abs(v2) < 1e6) {
      p1 = cv::Point(static_cast<int>(-w), static_cast<int>(std::lround(v1)));
      p2 = cv::Point(static_cast<int>(2 * w), static_cast<int>(std::lround(v2)));
      visible = cv::clipLine(cv::Rect(0, 0, overlay->cols, overlay->rows), p1, p2);
    }
  } else {
    const double u1 = -(c + b * -h) / a, u2 = -(c + b * 2 * h) / a;
    if (std::abs(u1) < 1e6 && std::abs(u2) < 1e6) {
      p1 = cv::Point(static_cast<int>(std::lround(u1)), static_cast<int>(-h));
      p2 = cv::Point(static_cast<int>(std::lround(u2)), static_cast<int>(2 * h));
      visible = cv::clipLine(cv::Rect(0, 0, overlay->cols, overlay->rows), p1, p2);
    }
  }
  const cv::Scalar yellow(0, 220, 255);
  if (visible) {
    cv::line(*overlay, p1, p2, yellow, 2, cv::LINE_AA);
    const cv::Point left = p1.x < p2.x ? p1 : p2;
    cv::putText(*overlay, "horizon", left + cv::Point(6, -6), cv::FONT_HERSHEY_SIMPLEX, 0.5, yellow,
                1, cv::LINE_AA);
    return;
  }
  // The top centre pixel's ray points down: the whole image lies below the horizon.
  const bool above = g.dot(k_inverse * Eigen::Vector3d(w / 2, 0, 1)) > 0;
  cv::putText(*overlay, above ? "horizon above the image" : "horizon below the image",
              cv::Point(8, above ? 40 : overlay->rows - 10), cv::FONT_HERSHEY_SIMPLEX, 0.5, yellow,
              1, cv::LINE_AA);
}

cv::Mat3b Overlay(const cv::Mat3b& image, const BoardSpec& board, const R1Calibration& c,
                  const CameraIntrinsics& k) {
  cv::Mat3b overlay = image.clone();
  cv::drawChessboardCorners(overlay, cv::Size(board.cols, board.rows), c.corners, true);
  DrawHorizon(&overlay, c.r1, k);
  char caption[160];
  std::snprintf(caption, sizeof caption, "pitch %.2f  roll %.2f deg  height %.3f m  rms %.2f px",
                c.r1.PitchDeg(), c.r1.RollDeg(), *c.r1.height_m, c.reprojection_rms_px);
  cv::putText(overlay, caption, cv::Point(8, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(overlay, caption, cv::Point(8, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return overlay;
}

int RunCalibrateR1(const CalibrateR1Args& args) {
  if (!(std::isfinite(args.square_m) && args.square_m > 0)) {
    throw InputError("--square: must be > 0 metres");
  }
  const BoardSpec board = ParseBoard(args.board, args.square_m, "--board");
  CheckOutputs(args);
  const cv::Mat3b image = ReadColourImage(args.image);  // grey too, for the overlay
  const CameraIntrinsics k = ImageIntrinsics(args, image);
  const R1Calibration c = CalibrateR1(image, board, k);
  if (c.status != Status::kOk) throw InputError(args.image + ": " + c.message);
  const std::string json = R1Json(c.r1);
  std::vector<std::string> paths = {args.out};
  cv::Mat3b overlay;
  if (!args.overlay.empty()) {
    overlay = Overlay(image, board, c, k);
    paths.push_back(args.overlay);
  }
  WriteFilesAtomic(paths, [&](std::size_t i, const std::string& temp) {
    if (i == 1) return WriteImageFile(overlay, temp);
    std::ofstream file(temp, std::ios::binary | std::ios::trunc);
    file << json;
    file.close();
    return static_cast<bool>(file);
  });
  nlohmann::json report = {{"r1", args.out},
                           {"image", args.image},
                           {"pitch_deg", c.r1.PitchDeg()},
                           {"roll_deg", c.r1.RollDeg()},
                           {"height_m", *c.r1.height_m},
                           {"corners", c.corners.size()},
                           {"reprojection_rms_px", c.reprojection_rms_px}};
  std::cout << report.dump() << std::endl;
  return 0;
}

}  // namespace

void AddCalibrateR1Command(CLI::App* app, CommandRunner* runner) {
  CLI::App* cmd = app->add_subcommand(
      "calibrate-r1",
      "A monocular camera's R1 (pitch, roll, height) from an image of a checkerboard on the floor");
  CalibrateR1Args& args = runner->Add(cmd, RunCalibrateR1);
  cmd->add_option("--image", args.image, "Image of the board on the floor (PNG or JPEG)")
      ->required();
  cmd->add_option("--board", args.board,
                  "The board's inner corners COLSxROWS, e.g. 8x5 for 9 x 6 squares")
      ->required();
  cmd->add_option("--square", args.square_m, "Side of one square in metres")->required();
  cmd->add_option("--intrinsics", args.intrinsics,
                  "The camera's intrinsics (OpenCV YAML/JSON: fx, fy, cx, cy, optional size)")
      ->required();
  cmd->add_option("--out", args.out, "R1.json to write")->required();
  cmd->add_option("--overlay", args.overlay,
                  "Image to write: the detected corners and the horizon on the input");
}

}  // namespace floorbench::cli
