// R1 from a checkerboard lying on the floor (Zhou & Li §4.1): the board's corners give the floor
// homography H = K [r1 r3 t], hence the camera's rotation from the board and its height above it;
// R1 keeps the floor normal (pitch and roll) and takes the heading along the optical axis.
// Also R1.json, the file that carries it (docs/formats.md).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/ground_homography.h"
#include "core/types.h"

namespace floorbench {

// By default the bundled board (scenes/checkerboard_floor): 9 x 6 squares of 0.1 m.
struct BoardSpec {
  int cols = 8, rows = 5;  // inner corners, as OpenCV counts them (squares - 1)
  double square_m = 0.1;   // side of one square
  void Check() const;      // throws OptionError("board" / "square", ...): 3..1000 corners a side
};

// Parses "COLSxROWS" (e.g. "8x5"); throws InputError naming `source`.
BoardSpec ParseBoard(const std::string& text, double square_m, const std::string& source);

struct R1Calibration {
  Status status = Status::kOk;  // kNoGroundFound: the board was not found; kDegenerate: a
  std::string message;          // homography that is no floor seen from above
  LevelRotation r1;  // with height_m: the camera above the board's plane (its top surface)
  std::vector<cv::Point2f> corners;  // the board's inner corners in the image, sub-pixel
  double reprojection_rms_px = 0;    // of the corners under the recovered pose
};

// From >= 4 floor points: floor coordinates (x, y) in metres on the floor plane and their pixels.
// The floor's own axes (and their handedness) do not matter: only its normal and the distance to
// it are kept. The homography's pose is refined on the reprojection error (reprojection_rms_px).
// kDegenerate with the reason: fewer than 4 points, non-finite or collinear ones (on the floor or
// in the image), points on both sides of the camera, an optical axis within 1 deg of vertical
// (no heading), or a floor that is not below the camera (seen from below, or upside down).
// Throws std::invalid_argument when the two lists differ in length.
R1Calibration R1FromFloorPoints(const std::vector<Eigen::Vector2d>& floor_m,
                                const std::vector<Eigen::Vector2d>& pixels,
                                const CameraIntrinsics& k);

// Finds the board in a grey or colour image (8 or 16 bits, 1, 3 or 4 channels; else
// InputError, as ToGrey) with findChessboardCornersSB, refines the corners with cornerSubPix and
// calibrates from them; k is the image's camera (no lens distortion). Corner (i, j) of the grid
// is the floor point (i, j) * square_m.
R1Calibration CalibrateR1(const cv::Mat& image, const BoardSpec& board, const CameraIntrinsics& k);

// R1.json: {"pitch_deg", "roll_deg", "height_m", "camera_from_level": [[...],[...],[...]]}.
// The reader takes either the angles or the matrix (both: the matrix's pitch and roll must be
// the angles within 0.01 deg, and the matrix is used); height_m is optional; other keys are
// refused. Throws InputError naming the file and the key.
LevelRotation ReadR1(const std::string& path);
std::string R1Json(const LevelRotation& r1);                     // what WriteR1 writes, for reports
void WriteR1(const LevelRotation& r1, const std::string& path);  // atomic

}  // namespace floorbench
