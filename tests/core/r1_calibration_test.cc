#include "core/r1_calibration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/types.h"
#include "tests/testing/temp_dir_test.h"

namespace floorbench {
namespace {

CameraIntrinsics Intrinsics() {
  CameraIntrinsics k;
  k.fx = 530.0;
  k.fy = 522.0;
  k.cx = 325.25;
  k.cy = 236.75;
  return k;
}

struct Rig {
  double height, pitch, roll, yaw;
};

Eigen::Isometry3d WorldFromCamera(const Rig& rig) {
  CameraPose pose = CameraPose::FromRig(rig.height, rig.pitch, rig.roll);
  pose.x_m = 0.3;
  pose.z_m = -0.2;
  pose.yaw_deg = rig.yaw;
  return pose.WorldFromCamera();
}

// A board's corners on the floor (world y = floor_y), its axes turned by board_yaw_deg and, when
// mirrored, left-handed seen from above; `ahead` metres in front of the camera along its heading.
struct Board {
  std::vector<Eigen::Vector2d> floor_m;
  std::vector<Eigen::Vector3d> world;
};

Board FloorBoard(const Eigen::Isometry3d& world_from_camera, double board_yaw_deg, bool mirrored,
                 double ahead = 1.4, double floor_y = 0, int cols = 8, int rows = 5,
                 double square = 0.1) {
  const Eigen::Vector3d forward = world_from_camera.linear().col(2);
  const Eigen::Vector3d heading = Eigen::Vector3d(forward.x(), 0, forward.z()).normalized();
  Eigen::Vector3d origin = world_from_camera.translation() + ahead * heading;
  origin.y() = floor_y;
  const double a = board_yaw_deg * kRadPerDeg;
  const Eigen::Vector3d e1(std::cos(a), 0, std::sin(a));
  const Eigen::Vector3d e2 =
      (mirrored ? -1.0 : 1.0) * Eigen::Vector3d(-std::sin(a), 0, std::cos(a));
  const Eigen::Vector3d centre =
      origin - e1 * (cols - 1) * square / 2 - e2 * (rows - 1) * square / 2;
  Board board;
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < cols; ++i) {
      board.floor_m.emplace_back(i * square, j * square);
      board.world.push_back(centre + i * square * e1 + j * square * e2);
    }
  }
  return board;
}

std::vector<Eigen::Vector2d> Project(const Board& board, const Eigen::Isometry3d& world_from_camera,
                                     const CameraIntrinsics& k) {
  std::vector<Eigen::Vector2d> pixels;
  for (const Eigen::Vector3d& p : board.world)
    pixels.push_back(k.Project(world_from_camera.inverse() * p));
  return pixels;
}

TEST(R1FromFloorPoints, RecoversPitchRollAndHeightFromExactPoints) {
  const CameraIntrinsics k = Intrinsics();
  const Rig rigs[] = {{0.3, 10, 0, 0},    {0.6, 25, 0, 30},   {1.2, 40, 5, -60},
                      {0.5, 18, -5, 135}, {0.8, 32, 3, -170}, {0.45, 12, -2.5, 90}};
  const double board_yaws[] = {0, 17, -45, 90, 123, -160};
  int case_index = 0;
  for (const Rig& rig : rigs) {
    const Eigen::Isometry3d pose = WorldFromCamera(rig);
    const LevelRotation truth = LevelRotationOfPose(pose, 0.0);
    for (const double board_yaw : board_yaws) {
      for (const bool mirrored : {false, true}) {
        SCOPED_TRACE("rig " + std::to_string(case_index) + " board yaw " +
                     std::to_string(board_yaw) + (mirrored ? " mirrored" : ""));
        const Board board = FloorBoard(pose, board_yaw, mirrored);
        const R1Calibration c = R1FromFloorPoints(board.floor_m, Project(board, pose, k), k);
        ASSERT_EQ(c.status, Status::kOk) << c.message;
        EXPECT_NEAR(c.r1.PitchDeg(), rig.pitch, 1e-6);
        EXPECT_NEAR(c.r1.RollDeg(), rig.roll, 1e-6);
        ASSERT_TRUE(c.r1.height_m.has_value());
        EXPECT_NEAR(*c.r1.height_m, rig.height, 1e-6);
        // The heading is the optical axis on the floor: the whole matrix is the pose's R1.
        EXPECT_LT((c.r1.camera_from_level - truth.camera_from_level).cwiseAbs().maxCoeff(), 1e-8);
        EXPECT_LT(c.reprojection_rms_px, 1e-6);
      }
    }
    ++case_index;
  }
}

TEST(R1FromFloorPoints, FourHandPickedPointsAreEnough) {
  const CameraIntrinsics k = Intrinsics();
  const Rig rig{0.7, 22, -3, 10};
  const Eigen::Isometry3d pose = WorldFromCamera(rig);
  const Board board = FloorBoard(pose, 40, false, 1.5, 0, 2, 2, 0.8);
  ASSERT_EQ(board.floor_m.size(), 4u);
  const R1Calibration c = R1FromFloorPoints(board.floor_m, Project(board, pose, k), k);
  ASSERT_EQ(c.status, Status::kOk) << c.message;
  EXPECT_NEAR(c.r1.PitchDeg(), rig.pitch, 1e-6);
  EXPECT_NEAR(c.r1.RollDeg(), rig.roll, 1e-6);
  EXPECT_NEAR(*c.r1.height_m, rig.height, 1e-6);
}

TEST(R1FromFloorPoints, NoisyCornersGiveTheReprojectionRms) {
  const CameraIntrinsics k = Intrinsics();
  const Rig rig{0.6, 25, 2, 0};
  const Eigen::Isometry3d pose = WorldFromCamera(rig);
  const Board board = FloorBoard(pose, 0, false);
  std::vector<Eigen::Vector2d> pixels = Project(board, pose, k);
  // Alternating +-0.3 px in x: an RMS that no pose can remove entirely, but at most 0.3 px.
  for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i].x() += (i % 2 == 0 ? 0.3 : -0.3);
  const R1Calibration c = R1FromFloorPoints(board.floor_m, pixels, k);
  ASSERT_EQ(c.status, Status::kOk) << c.message;
  EXPECT_GT(c.reprojection_rms_px, 0.1);
  EXPECT_LE(c.reprojection_rms_px, 0.3 + 1e-9);
  EXPECT_NEAR(c.r1.PitchDeg(), rig.pitch, 0.2);
  EXPECT_NEAR(c.r1.RollDeg(), rig.roll, 0.2);
  EXPECT_NEAR(*c.r1.height_m, rig.height, 0.005);
}

TEST(R1FromFloorPoints, DegenerateInputsSayWhy) {
  const CameraIntrinsics k = Intrinsics();
  const Eigen::Isometry3d pose = WorldFromCamera({0.6, 25, 0, 0});
  const Board board = FloorBoard(pose, 10, false);
  const std::vector<Eigen::Vector2d> pixels = Project(board, pose, k);

  auto expect = [&](const std::vector<Eigen::Vector2d>& floor,
                    const std::vector<Eigen::Vector2d>& px, const std::string& words) {
    const R1Calibration c = R1FromFloorPoints(floor, px, k);
    EXPECT_EQ(c.status, Status::kDegenerate);
    EXPECT_NE(c.message.find(words), std::string::npos) << c.message;
  };
  expect({board.floor_m.begin(), board.floor_m.begin() + 3}, {pixels.begin(), pixels.begin() + 3},
         "at least 4");
  // One row of the board: collinear on the floor and in the image.
  expect({board.floor_m.begin(), board.floor_m.begin() + 8}, {pixels.begin(), pixels.begin() + 8},
         "collinear");
  std::vector<Eigen::Vector2d> nan_pixels = pixels;
  nan_pixels[3].y() = std::nan("");
  expect(board.floor_m, nan_pixels, "not finite");

  // Looking straight down: no heading.
  const Eigen::Isometry3d down = WorldFromCamera({1.0, 89.7, 0, 0});
  const Board under = FloorBoard(down, 0, false, 0.0);
  expect(under.floor_m, Project(under, down, k), "optical axis");

  // A board on the ceiling, seen from below by a camera looking up.
  const Eigen::Isometry3d up = WorldFromCamera({0.6, -35, 0, 0});
  const Board ceiling = FloorBoard(up, 0, false, 2.0, 2.0);
  expect(ceiling.floor_m, Project(ceiling, up, k), "below the plane");

  // A floor that runs from behind the camera to in front of it.
  const Eigen::Isometry3d flat = WorldFromCamera({0.6, 5, 0, 0});
  const Board across = FloorBoard(flat, 0, false, 0.0, 0, 8, 5, 0.5);
  expect(across.floor_m, Project(across, flat, k), "both sides");

  EXPECT_THROW(R1FromFloorPoints(board.floor_m, {pixels.begin(), pixels.end() - 1}, k),
               std::invalid_argument);
}

// A board image drawn in closed form: the board's texture warped by its exact homography (4x
// supersampled), so the calibration's error is the corner detector's alone.
cv::Mat3b DrawBoard(const Eigen::Isometry3d& world_from_camera, const CameraIntrinsics& k) {
  constexpr int kSquarePx = 40, kMarginPx = 40, kCols = 9, kRows = 6, kScale = 4;
  cv::Mat1b texture(kRows * kSquarePx + 2 * kMarginPx, kCols * kSquarePx + 2 * kMarginPx,
                    uchar{255});
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kCols; ++c) {
      if ((r + c) % 2 == 0) {
        texture(
            cv::Rect(kMarginPx + c * kSquarePx, kMarginPx + r * kSquarePx, kSquarePx, kSquarePx))
            .setTo(0);
      }
    }
  }
  // Texture pixel (u, v) -> floor: the first inner corner at the origin, 0.1 m squares.
  const double square = 0.1, m_per_px = square / kSquarePx;
  const Board board = FloorBoard(world_from_camera, 0, false);
  const Eigen::Vector3d origin = board.world[0], e1 = (board.world[1] - origin) / square,
                        e2 = (board.world[8] - origin) / square;
  Eigen::Matrix3d floor_from_texture;
  const double first = kMarginPx + kSquarePx - 0.5;  // pixel centres at integers
  floor_from_texture << m_per_px, 0, -first * m_per_px, 0, m_per_px, -first * m_per_px, 0, 0, 1;
  const Eigen::Isometry3d camera_from_world = world_from_camera.inverse();
  Eigen::Matrix3d camera_from_floor;
  camera_from_floor.col(0) = camera_from_world.linear() * e1;
  camera_from_floor.col(1) = camera_from_world.linear() * e2;
  camera_from_floor.col(2) = camera_from_world * origin;
  Eigen::Matrix3d kk;
  const CameraIntrinsics fine = ScaledIntrinsics(k, kScale);
  kk << fine.fx, 0, fine.cx, 0, fine.fy, fine.cy, 0, 0, 1;
  const Eigen::Matrix3d h = kk * camera_from_floor * floor_from_texture;
  cv::Mat h_cv(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) h_cv.at<double>(i, j) = h(i, j);
  cv::Mat1b big, small;
  cv::warpPerspective(texture, big, h_cv, cv::Size(fine.width, fine.height), cv::INTER_LINEAR,
                      cv::BORDER_CONSTANT, cv::Scalar(120));
  cv::resize(big, small, cv::Size(k.width, k.height), 0, 0, cv::INTER_AREA);
  cv::Mat3b colour;
  cv::cvtColor(small, colour, cv::COLOR_GRAY2BGR);
  return colour;
}

TEST(CalibrateR1, FindsTheBoardInAnImageAndCalibrates) {
  const CameraIntrinsics k = Intrinsics();
  const Rig rig{0.6, 25, 2, 20};
  const Eigen::Isometry3d pose = WorldFromCamera(rig);
  const cv::Mat3b image = DrawBoard(pose, k);
  const BoardSpec board{8, 5, 0.1};
  for (const cv::Mat& input : {cv::Mat(image), [&] {
                                 cv::Mat grey;
                                 cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
                                 return grey;
                               }()}) {
    const R1Calibration c = CalibrateR1(input, board, k);
    ASSERT_EQ(c.status, Status::kOk) << c.message;
    EXPECT_EQ(c.corners.size(), 40u);
    EXPECT_NEAR(c.r1.PitchDeg(), rig.pitch, 0.05);
    EXPECT_NEAR(c.r1.RollDeg(), rig.roll, 0.05);
    EXPECT_NEAR(*c.r1.height_m, rig.height, 0.002);
    EXPECT_LT(c.reprojection_rms_px, 0.2);
  }
}

TEST(CalibrateR1, NoBoardIsNoGroundFoundNamingTheSize) {
  const CameraIntrinsics k = Intrinsics();
  const cv::Mat3b grey(k.height, k.width, cv::Vec3b(128, 128, 128));
  const R1Calibration c = CalibrateR1(grey, {8, 5, 0.1}, k);
  EXPECT_EQ(c.status, Status::kNoGroundFound);
  EXPECT_NE(c.message.find("8x5"), std::string::npos) << c.message;
  // The wrong board size for the image's board is not found either.
  const cv::Mat3b image = DrawBoard(WorldFromCamera({0.6, 25, 0, 0}), k);
  EXPECT_EQ(CalibrateR1(image, {9, 6, 0.1}, k).status, Status::kNoGroundFound);
  EXPECT_THROW(CalibrateR1(cv::Mat(), {8, 5, 0.1}, k), InputError);
}

TEST(BoardSpec, ParsesColsByRows) {
  const BoardSpec b = ParseBoard("8x5", 0.025, "--board");
  EXPECT_EQ(b.cols, 8);
  EXPECT_EQ(b.rows, 5);
  EXPECT_EQ(b.square_m, 0.025);
  EXPECT_EQ(ParseBoard("9X6", 0.1, "--board").rows, 6);
  for (const char* bad : {"8", "8x", "x5", "8x5x2", "8 x 5", "-8x5", "8.5x5", ""}) {
    try {
      ParseBoard(bad, 0.1, "--board");
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("--board: ", 0), 0u) << e.what();
    }
  }
  EXPECT_THROW(ParseBoard("2x5", 0.1, "--board"), InputError);
  EXPECT_THROW(ParseBoard("8x5", 0.0, "--board"), InputError);
  EXPECT_THROW(ParseBoard("8x5", std::nan(""), "--board"), InputError);
}

class R1File : public test::TempDirTest {
 protected:
  // The InputError of reading `text` as R1.json: it names the file and carries `words`.
  void ExpectBad(const std::string& text, const std::string& words) {
    const std::string path = WriteText("R1.json", text);
    try {
      ReadR1(path);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
      EXPECT_NE(message.find(words), std::string::npos) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  }
};

TEST_F(R1File, RoundTripsExactly) {
  const LevelRotation r1 = LevelRotation::FromAngles(23.456789, -4.321, 0.61234);
  const std::string path = Path("R1.json");
  WriteR1(r1, path);
  const LevelRotation back = ReadR1(path);
  EXPECT_EQ(back.camera_from_level, r1.camera_from_level);
  ASSERT_TRUE(back.height_m.has_value());
  EXPECT_EQ(*back.height_m, *r1.height_m);
  std::ifstream in(path);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(in), {}), R1Json(r1));
  // Without a height, no height_m key.
  const LevelRotation no_height = LevelRotation::FromAngles(10, 1);
  EXPECT_EQ(R1Json(no_height).find("height_m"), std::string::npos);
  WriteR1(no_height, path);
  EXPECT_FALSE(ReadR1(path).height_m.has_value());
}

TEST_F(R1File, TakesEitherTheAnglesOrTheMatrix) {
  const LevelRotation truth = LevelRotation::FromAngles(25, 3);
  const LevelRotation angles =
      ReadR1(WriteText("a.json", R"({"pitch_deg": 25, "roll_deg": 3, "height_m": 0.6})"));
  EXPECT_LT((angles.camera_from_level - truth.camera_from_level).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(angles.height_m, 0.6);
  const Eigen::Matrix3d& m = truth.camera_from_level;
  std::string rows;
  for (int i = 0; i < 3; ++i) {
    char row[160];
    std::snprintf(row, sizeof(row), "%s[%.17g, %.17g, %.17g]", i ? ", " : "", m(i, 0), m(i, 1),
                  m(i, 2));
    rows += row;
  }
  const LevelRotation matrix =
      ReadR1(WriteText("m.json", R"({"camera_from_level": [)" + rows + "]}"));
  EXPECT_EQ(matrix.camera_from_level, m);
  EXPECT_FALSE(matrix.height_m.has_value());
  EXPECT_NEAR(matrix.PitchDeg(), 25, 1e-12);
  EXPECT_NEAR(matrix.RollDeg(), 3, 1e-12);
  // Both, agreeing within 0.01 deg.
  const LevelRotation both = ReadR1(WriteText(
      "b.json",
      R"({"pitch_deg": 25.005, "roll_deg": 2.995, "camera_from_level": [)" + rows + "]}"));
  EXPECT_EQ(both.camera_from_level, m);
}

TEST_F(R1File, BadFilesNameTheFileAndTheProblem) {
  const std::string identity = R"("camera_from_level": [[1, 0, 0], [0, 1, 0], [0, 0, 1]])";
  ExpectBad("", "empty");
  ExpectBad("pitch 25", "not a valid JSON object");
  ExpectBad("[25, 3]", "not a valid JSON object");
  ExpectBad(R"({"height_m": 0.6})", "needs pitch_deg and roll_deg, or camera_from_level");
  ExpectBad(R"({"pitch_deg": 25})", "roll_deg: missing");
  ExpectBad(R"({"roll_deg": 1})", "pitch_deg: missing");
  ExpectBad(R"({"pitch_deg": "25", "roll_deg": 0})", "pitch_deg: must be a number");
  ExpectBad(R"({"pitch_deg": 1e999, "roll_deg": 0})", "pitch_deg: must be finite");
  ExpectBad(R"({"pitch_deg": 95, "roll_deg": 0})", "pitch_deg: must be in (-90, 90)");
  ExpectBad(R"({"pitch_deg": 25, "roll_deg": 0, "height_m": 0})", "height_m: must be > 0");
  ExpectBad(R"({"pitch_deg": 25, "roll_deg": 0, "height_m": -0.6})", "height_m: must be > 0");
  ExpectBad(R"({"pitch_deg": 25, "roll_deg": 0, "height_m": 1e999})", "height_m: must be finite");
  ExpectBad(R"({"pitch_deg": 25, "roll_deg": 0, "height": 0.6})", "height: unknown key");
  ExpectBad(R"({"camera_from_level": [[2, 0, 0], [0, 2, 0], [0, 0, 2]]})",
            "camera_from_level: must be a rotation");
  ExpectBad(R"({"camera_from_level": [[-1, 0, 0], [0, 1, 0], [0, 0, 1]]})",
            "camera_from_level: must be a rotation");
  ExpectBad(R"({"camera_from_level": [1, 0, 0, 0, 1, 0, 0, 0, 1]})",
            "camera_from_level: must be 3 rows of 3 numbers");
  ExpectBad(R"({"camera_from_level": [[1, 0, 0], [0, 1, 0]]})",
            "camera_from_level: must be 3 rows of 3 numbers");
  ExpectBad(R"({"camera_from_level": [[1, 0, 0], [0, 1e999, 0], [0, 0, 1]]})",
            "camera_from_level[1][1]: must be finite");
  ExpectBad(R"({"pitch_deg": 25, "roll_deg": 0, )" + identity + "}", "disagree");
  ExpectBad(R"({"pitch_deg": 0.02, "roll_deg": 0, )" + identity + "}", "disagree");
  try {
    ReadR1(Path("missing.json"));
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), Path("missing.json") + ": file not found");
  }
}

}  // namespace
}  // namespace floorbench
