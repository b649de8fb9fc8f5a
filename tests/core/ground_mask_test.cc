#include "core/ground_mask.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace floorbench {
namespace {

const cv::Size kSize(640, 480);
constexpr double kPi = 3.14159265358979323846;

cv::Mat1b Texture(cv::Size size, std::uint64_t seed) {
  cv::Mat1f noise(size);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.5);
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  cv::Mat1b out;
  noise.convertTo(out, CV_8U);
  return out;
}

cv::Matx33d ToCv(const Eigen::Matrix3d& h) {
  cv::Matx33d m;
  for (int i = 0; i < 9; ++i) m.val[i] = h(i / 3, i % 3);
  return m;
}

// The image of `image` under h: out(h x) = image(x).
cv::Mat1b Warp(const cv::Mat1b& image, const Eigen::Matrix3d& h) {
  cv::Mat1b out;
  cv::warpPerspective(image, out, ToCv(h), image.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

Eigen::Matrix3d Shift(double dx, double dy) {
  Eigen::Matrix3d t = Eigen::Matrix3d::Identity();
  t(0, 2) = dx;
  t(1, 2) = dy;
  return t;
}

// A floor-like homography: a slight forward motion with perspective.
Eigen::Matrix3d FloorWarp() {
  Eigen::Matrix3d h;
  h << 1.03, 0.02, -4.0, 0.004, 1.05, -6.0, 1e-5, 8e-5, 1.0;
  return h;
}

// Pixels inside `region`, shrunk by `margin` px (grown when it is negative).
cv::Mat1b Inside(const cv::Rect& region, int margin) {
  cv::Mat1b m(kSize, std::uint8_t{0});
  m(cv::Rect(region.x + margin, region.y + margin, region.width - 2 * margin,
             region.height - 2 * margin) &
    cv::Rect(cv::Point(), kSize))
      .setTo(255);
  return m;
}

// Image-1 pixels whose H image lies in `region` of image 2, the region shrunk by `margin`.
cv::Mat1b Preimage(const Eigen::Matrix3d& h, const cv::Rect& region, int margin) {
  cv::Mat1b m;
  cv::warpPerspective(Inside(region, margin), m, ToCv(h), kSize,
                      cv::INTER_NEAREST | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT, 0);
  return m;
}

double Share(const GroundMask& mask, const cv::Mat1b& where, MaskState state) {
  cv::Mat1b is_state;
  cv::compare(mask.state, static_cast<int>(state), is_state, cv::CMP_EQ);
  const int total = cv::countNonZero(where);
  EXPECT_GT(total, 0);
  cv::Mat1b both;
  cv::bitwise_and(is_state, where, both);
  return double(cv::countNonZero(both)) / total;
}

struct Scene {
  cv::Mat1b first, second;
  Eigen::Matrix3d h = FloorWarp();
  cv::Rect flat{60, 260, 130, 110};     // untextured in image 1 (and so in image 2)
  cv::Rect moving{380, 110, 150, 130};  // in image 2: moves unlike the floor
};

// Image 2 = the textured floor moved by H, except a box in which the scene moved otherwise, with
// a brightness and contrast change that NCC must not see, and noise.
Scene MakeScene() {
  Scene s;
  s.first = Texture(kSize, 21);
  s.first(s.flat).setTo(128);
  s.second = Warp(s.first, s.h);
  const cv::Mat1b other = Warp(s.first, Shift(9, 6) * s.h);
  other(s.moving).copyTo(s.second(s.moving));
  cv::Mat1f changed, noise(kSize);
  s.second.convertTo(changed, CV_32F, 0.8, 20);
  cv::RNG(7).fill(noise, cv::RNG::NORMAL, 0.0, 2.0);  // and sensor noise
  cv::Mat1f(changed + noise).convertTo(s.second, CV_8U);
  return s;
}

TEST(ComputeGroundMask, SeparatesFloorMotionFromOtherMotion) {
  const Scene s = MakeScene();
  const GroundMaskOptions o;  // 11 px window
  const GroundMask mask = ComputeGroundMask(s.first, s.second, s.h, cv::Mat1b(), o);
  ASSERT_EQ(mask.state.size(), kSize);
  ASSERT_EQ(mask.ncc.size(), kSize);
  EXPECT_GT(mask.milliseconds, 0);

  // Consistent and textured: inside image 2 with a whole window, clear of the two boxes.
  cv::Mat1b consistent = Preimage(s.h, cv::Rect(cv::Point(), kSize), 8);
  cv::Mat1b excluded = Preimage(s.h, s.moving, -12);
  cv::bitwise_or(excluded, Inside(s.flat, -8), excluded);
  consistent.setTo(0, excluded);
  EXPECT_GE(Share(mask, consistent, MaskState::kGround), 0.95);

  EXPECT_GE(Share(mask, Preimage(s.h, s.moving, 8), MaskState::kNotGround), 0.90);
  EXPECT_EQ(Share(mask, Inside(s.flat, 6), MaskState::kUnknown), 1.0);
  // Where H x falls outside image 2 (the floor moved out of view): unknown, never ground.
  cv::Mat1b outside = Preimage(s.h, cv::Rect(cv::Point(), kSize), 0);
  cv::bitwise_not(outside, outside);
  EXPECT_EQ(Share(mask, outside, MaskState::kUnknown), 1.0);
  // The correlation is defined exactly where the state is not unknown.
  int mismatches = 0;
  for (int y = 0; y < kSize.height; ++y) {
    for (int x = 0; x < kSize.width; ++x) {
      mismatches += std::isnan(mask.ncc(y, x)) !=
                    (mask.state(y, x) == static_cast<std::uint8_t>(MaskState::kUnknown));
    }
  }
  EXPECT_EQ(mismatches, 0);
}

TEST(ComputeGroundMask, NothingAboveTheHorizonIsGround) {
  const Scene s = MakeScene();
  cv::Mat1b below(kSize, std::uint8_t{255});
  below.rowRange(0, 120).setTo(0);
  const GroundMask mask = ComputeGroundMask(s.first, s.second, s.h, below, GroundMaskOptions());
  cv::Mat1b above = 255 - below;
  EXPECT_EQ(Share(mask, above, MaskState::kNotGround), 1.0);
  cv::Mat1b consistent = Preimage(s.h, cv::Rect(cv::Point(), kSize), 8);
  consistent.setTo(0, Preimage(s.h, s.moving, -12) | Inside(s.flat, -8) | above);
  EXPECT_GE(Share(mask, consistent, MaskState::kGround), 0.95);
}

TEST(ComputeGroundMask, PointsBehindTheSecondViewAreUnknown) {
  // det H = 1 > 0, yet w = 1 - x / 320 < 0 right of x = 320; some of those pixels land inside
  // image 2, and image 2 is built to match them there: only w tells that they are not seen.
  Eigen::Matrix3d h;
  h << -1.5, 0, 800, -1.875, 1, 600, -1.0 / 320, 0, 1;
  ASSERT_NEAR(h.determinant(), 1.0, 1e-12);
  const cv::Mat1b first = Texture(kSize, 22), second = Warp(first, h);
  const GroundMask mask = ComputeGroundMask(first, second, h, cv::Mat1b(), GroundMaskOptions());
  cv::Mat1b behind(kSize, std::uint8_t{0});
  behind.colRange(315, kSize.width).setTo(255);  // w <= 0 within half a window
  EXPECT_EQ(Share(mask, behind, MaskState::kUnknown), 1.0);
  // The same pixels would correlate: a mask that ignored w would call them ground.
  cv::Mat1b lands_inside = Preimage(h, cv::Rect(cv::Point(), kSize), 8);
  cv::bitwise_and(lands_inside, behind, lands_inside);
  ASSERT_GT(cv::countNonZero(lands_inside), 5000);
  // And -H is the same homography: the sign of its scale is not the caller's to get right.
  const GroundMask flipped = ComputeGroundMask(first, second, -h, cv::Mat1b(), GroundMaskOptions());
  EXPECT_EQ(cv::norm(flipped.state, mask.state, cv::NORM_INF), 0);
}

TEST(ComputeGroundMask, IdenticalImagesAreGroundUnderTheIdentity) {
  const cv::Mat1b image = Texture(kSize, 23);
  const GroundMask mask = ComputeGroundMask(image, image, Eigen::Matrix3d::Identity(), cv::Mat1b(),
                                            GroundMaskOptions());
  EXPECT_EQ(cv::countNonZero(mask.Binary()), kSize.area());
  double lo = 0, hi = 0;
  cv::minMaxLoc(mask.ncc, &lo, &hi);
  EXPECT_NEAR(lo, 1.0, 1e-5);
  EXPECT_NEAR(hi, 1.0, 1e-5);
}

TEST(GroundMask, BinaryIsGroundOnly) {
  GroundMask mask;
  mask.state = (cv::Mat1b(1, 3) << 0, 128, 255);
  const cv::Mat1b binary = mask.Binary();
  EXPECT_EQ(binary(0, 0), 0);
  EXPECT_EQ(binary(0, 1), 0);
  EXPECT_EQ(binary(0, 2), 255);
}

TEST(ComputeGroundMask, RejectsBadInputAndOptions) {
  const cv::Mat1b a = Texture(kSize, 24), small = Texture(cv::Size(320, 240), 25);
  const Eigen::Matrix3d id = Eigen::Matrix3d::Identity();
  const GroundMaskOptions o;
  EXPECT_THROW(ComputeGroundMask(a, small, id, cv::Mat1b(), o), InputError);
  EXPECT_THROW(ComputeGroundMask(a, a, id, small, o), InputError);
  EXPECT_THROW(ComputeGroundMask(cv::Mat1b(), cv::Mat1b(), id, cv::Mat1b(), o), InputError);
  Eigen::Matrix3d bad = id;
  bad(0, 1) = std::nan("");
  EXPECT_THROW(ComputeGroundMask(a, a, bad, cv::Mat1b(), o), InputError);
  GroundMaskOptions even;
  even.window_px = 10;
  try {
    even.Check();
    ADD_FAILURE() << "an even window was accepted";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.key(), "window_px");
  }
  GroundMaskOptions ncc;
  ncc.min_ncc = 1.5;
  EXPECT_THROW(ncc.Check(), OptionError);
}

LevelRotation Level(const Eigen::Matrix3d& camera_from_level) {
  LevelRotation r;
  r.camera_from_level = camera_from_level;
  return r;
}

Eigen::Matrix3d Rx(double rad) { return Eigen::AngleAxisd(rad, Eigen::Vector3d::UnitX()).matrix(); }

// Every column of the mask is 255 exactly on the rows first < y < last.
void ExpectRows(const cv::Mat1b& mask, double first, double last) {
  for (int y = 0; y < mask.rows; ++y) {
    const bool expected = y > first && y < last;
    for (int x = 0; x < mask.cols; ++x) {
      ASSERT_EQ(mask(y, x), expected ? 255 : 0) << "row " << y << " column " << x;
    }
  }
}

TEST(BelowHorizonMask, PitchPutsTheHorizonAtCyMinusFyTanPitch) {
  CameraIntrinsics k;
  k.fx = 600;
  k.fy = 560;  // the rows depend on fy only
  const double pitch = 20 * kPi / 180;
  const double horizon = k.cy - k.fy * std::tan(pitch);  // 35.67
  ExpectRows(BelowHorizonMask(k, Level(Rx(pitch)), 640, 480, 0), horizon, 1e9);
  // margin m: the ray's angle below the horizon exceeds atan(m).
  const double m = 0.1;
  ExpectRows(BelowHorizonMask(k, Level(Rx(pitch)), 640, 480, m),
             k.cy + k.fy * std::tan(std::atan(m) - pitch), 1e9);
  // Looking up: the horizon is below the centre.
  ExpectRows(BelowHorizonMask(k, Level(Rx(-0.1)), 640, 480, 0), k.cy + k.fy * std::tan(0.1), 1e9);
}

TEST(BelowHorizonMask, RaysPastTheNadirPointBackwards) {
  // Pitched down 80°: the horizon is far above the image, and rows more than 10° below the
  // optical axis point behind the level frame's forward axis (r.z < 0): not in the mask.
  CameraIntrinsics k;
  const double pitch = 80 * kPi / 180;
  ExpectRows(BelowHorizonMask(k, Level(Rx(pitch)), 640, 480, 0), -1,
             k.cy + k.fy * std::tan(kPi / 2 - pitch));
}

TEST(BelowHorizonMask, RollTiltsTheHorizonThroughThePrincipalPoint) {
  CameraIntrinsics k;
  k.fx = 600;
  k.fy = 560;
  const double roll = 10 * kPi / 180;
  // R1 = Rz(roll): r.y = -sin(roll) xn + cos(roll) yn > 0 <=> y > cy + fy/fx tan(roll) (x - cx).
  const cv::Mat1b mask = BelowHorizonMask(
      k, Level(Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).matrix()), 640, 480, 0);
  for (int x = 0; x < 640; x += 7) {
    const double boundary = k.cy + k.fy / k.fx * std::tan(roll) * (x - k.cx);
    for (int y = 0; y < 480; ++y) ASSERT_EQ(mask(y, x), y > boundary ? 255 : 0) << x << ", " << y;
  }
}

}  // namespace
}  // namespace floorbench
