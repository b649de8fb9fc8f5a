#include "core/mono_features.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

namespace floorbench {
namespace {

const cv::Size kSize(640, 480);

// Smoothed uniform noise stretched to the full grey range: corners everywhere, a fixed seed.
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

// The image of `image` under h: out(h x) = image(x).
cv::Mat1b Warp(const cv::Mat1b& image, const cv::Matx33d& h) {
  cv::Mat1b out;
  cv::warpPerspective(image, out, h, image.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

cv::Point2f Apply(const cv::Matx33d& h, const cv::Point2f& p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1);
  return {float(q[0] / q[2]), float(q[1] / q[2])};
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// A mild homography of a plane seen from a moving camera.
const cv::Matx33d kMildWarp(1.02, 0.015, 6.3, -0.01, 0.99, 4.7, 2e-5, 1e-5, 1);

// Rotation by `deg` and scale about the image centre, then a shift.
cv::Matx33d Similarity(double deg, double scale, double dx, double dy) {
  const cv::Mat m = cv::getRotationMatrix2D(cv::Point2f(319.5f, 239.5f), deg, scale);
  return {m.at<double>(0, 0),
          m.at<double>(0, 1),
          m.at<double>(0, 2) + dx,
          m.at<double>(1, 0),
          m.at<double>(1, 1),
          m.at<double>(1, 2) + dy,
          0,
          0,
          1};
}

TEST(ToGrey, ConvertsGreyColourAndSixteenBit) {
  const cv::Mat1b grey = Texture(cv::Size(64, 48), 1);
  EXPECT_EQ(ToGrey(grey).data, grey.data);  // a view, not a copy

  cv::Mat bgr, bgra, expected;
  cv::Mat channels[] = {grey, 255 - grey, grey / 2};
  cv::merge(channels, 3, bgr);
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  cv::cvtColor(bgr, expected, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::norm(ToGrey(bgr), expected, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(ToGrey(bgra), expected, cv::NORM_INF), 0);

  cv::Mat sixteen;
  grey.convertTo(sixteen, CV_16U, 257);  // 255 -> 65535
  EXPECT_EQ(cv::norm(ToGrey(sixteen), grey, cv::NORM_INF), 0);
  cv::Mat bgr16;
  bgr.convertTo(bgr16, CV_16U, 257);
  EXPECT_EQ(cv::norm(ToGrey(bgr16), expected, cv::NORM_INF), 0);
}

TEST(ToGrey, RejectsEmptyAndOtherTypes) {
  EXPECT_THROW(ToGrey(cv::Mat()), InputError);
  EXPECT_THROW(ToGrey(cv::Mat1f(4, 4, 0.5f)), InputError);
  EXPECT_THROW(ToGrey(cv::Mat(4, 4, CV_8UC2, cv::Scalar(1, 2))), InputError);
  EXPECT_THROW(ToGrey(cv::Mat(4, 4, CV_16SC1, cv::Scalar(1))), InputError);
}

TEST(FeatureOptions, ChecksRangesAndTheGrid) {
  EXPECT_NO_THROW(FeatureOptions().Check());
  FeatureOptions o;
  o.max_corners = o.grid_cols * o.grid_rows - 1;
  try {
    o.Check();
    ADD_FAILURE() << "max_corners below the cell count was accepted";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.key(), "max_corners");
  }
  o = {};
  o.lk_window_px = 3;
  EXPECT_THROW(o.Check(), OptionError);
  o = {};
  o.quality = 1;
  EXPECT_THROW(o.Check(), OptionError);
}

TEST(DetectCorners, FillsEveryCellUpToItsShare) {
  const cv::Mat1b image = Texture(kSize, 2);
  FeatureOptions o;  // 8 x 6 cells
  o.max_corners = 480;
  const std::vector<cv::Point2f> corners = DetectCorners(image, o);
  // A uniformly textured image has more than enough corners in each cell: all of them fill up.
  ASSERT_EQ(corners.size(), 480u);
  // Cells as DetectCorners cuts them: the image less its 6 px border, split evenly.
  const cv::Rect usable(6, 6, kSize.width - 12, kSize.height - 12);
  for (int gy = 0; gy < o.grid_rows; ++gy) {
    for (int gx = 0; gx < o.grid_cols; ++gx) {
      const float x0 = usable.x + usable.width * gx / o.grid_cols;
      const float x1 = usable.x + usable.width * (gx + 1) / o.grid_cols;
      const float y0 = usable.y + usable.height * gy / o.grid_rows;
      const float y1 = usable.y + usable.height * (gy + 1) / o.grid_rows;
      // Sub-pixel refinement moves a corner by at most a pixel: count with that slack.
      int inside = 0, near = 0;
      for (const cv::Point2f& p : corners) {
        inside += p.x > x0 + 1 && p.x < x1 - 1 && p.y > y0 + 1 && p.y < y1 - 1;
        near += p.x > x0 - 1 && p.x < x1 + 1 && p.y > y0 - 1 && p.y < y1 + 1;
      }
      EXPECT_LE(inside, 10) << "cell " << gx << ", " << gy;
      EXPECT_GE(near, 10) << "cell " << gx << ", " << gy;
    }
  }
  for (size_t i = 0; i < corners.size(); ++i) {
    for (size_t j = i + 1; j < corners.size(); ++j) {
      ASSERT_GT(cv::norm(corners[i] - corners[j]), o.min_distance_px - 2);
    }
  }
}

TEST(DetectCorners, NeverMoreThanMaxCorners) {
  FeatureOptions o;
  o.max_corners = 100;  // 48 cells: 2 or 3 each
  EXPECT_EQ(DetectCorners(Texture(kSize, 3), o).size(), 100u);
  // A small image: the grid coarsens to 16 px cells, the budget still holds.
  const std::vector<cv::Point2f> small = DetectCorners(Texture(cv::Size(60, 40), 4), o);
  EXPECT_GT(small.size(), 0u);
  EXPECT_LE(small.size(), 100u);
  EXPECT_TRUE(DetectCorners(Texture(cv::Size(10, 10), 5), o).empty());
  EXPECT_TRUE(DetectCorners(cv::Mat1b(kSize, 90), o).empty());
}

// An area-sampled checkerboard: the chequer sign is a product of x and y signs, so a pixel's
// average is the product of its row and column averages, exactly.
cv::Mat1b Checkerboard(cv::Size size, double square, cv::Point2d origin) {
  auto mean_sign = [&](int i, double o) {
    // The pixel [i - 0.5, i + 0.5]'s mean of the square wave that is +1 on the even squares
    // from o on and -1 on the odd ones, from the wave's integral since o: pairs of squares add
    // to 0, an odd square left over adds `square`, then the part of the current one.
    auto integral = [&](double t) {
      const double s = (t - o) / square, k = std::floor(s);
      const bool even = static_cast<long>(k) % 2 == 0;  // also for k < 0: -2 % 2 == 0
      return (even ? 0.0 : square) + (even ? 1.0 : -1.0) * (s - k) * square;
    };
    return integral(i + 0.5) - integral(i - 0.5);
  };
  cv::Mat1b out(size);
  for (int y = 0; y < size.height; ++y) {
    const double sy = mean_sign(y, origin.y);
    for (int x = 0; x < size.width; ++x) {
      out(y, x) = cv::saturate_cast<std::uint8_t>(120 + 80 * sy * mean_sign(x, origin.x));
    }
  }
  return out;
}

TEST(DetectCorners, FindsCheckerboardCornersToATenthOfAPixel) {
  const double square = 29;
  const cv::Point2d origin(13.37, 12.6);  // no corner near the 6 px border
  const cv::Mat1b board = Checkerboard(kSize, square, origin);
  FeatureOptions o;
  o.max_corners = 48 * 10;
  const std::vector<cv::Point2f> corners = DetectCorners(board, o);
  std::vector<cv::Point2d> truth;
  for (double y = origin.y; y < kSize.height; y += square) {
    for (double x = origin.x; x < kSize.width; x += square) {
      if (x > 8 && y > 8 && x < kSize.width - 9 && y < kSize.height - 9) truth.emplace_back(x, y);
    }
  }
  ASSERT_GT(truth.size(), 300u);
  EXPECT_EQ(corners.size(), truth.size());
  for (const cv::Point2f& c : corners) {
    double best = 1e9;
    for (const cv::Point2d& t : truth) best = std::min(best, cv::norm(cv::Point2d(c) - t));
    EXPECT_LT(best, 0.1) << c;
  }
}

// The response's window sums roll from row to row over a ring of block_size rows: for even and odd
// windows, every corner sits on (within cornerSubPix's pixel of) a 3 x 3 maximum of OpenCV's own
// Harris response.
TEST(DetectCorners, AreMaximaOfOpenCvsHarrisResponse) {
  const cv::Mat1b image = Texture(kSize, 11);
  for (const int block : {2, 3, 5, 7}) {
    SCOPED_TRACE("block_size " + std::to_string(block));
    FeatureOptions o;
    o.block_size = block;
    cv::Mat1f response, dilated;
    cv::cornerHarris(image, response, block, 3, o.harris_k, cv::BORDER_REFLECT_101);
    cv::dilate(response, dilated, cv::Mat());
    const std::vector<cv::Point2f> corners = DetectCorners(image, o);
    ASSERT_EQ(corners.size(), 500u);
    for (const cv::Point2f& c : corners) {
      bool on_maximum = false;
      for (int y = int(c.y) - 1; y <= int(c.y) + 2; ++y) {
        for (int x = int(c.x) - 1; x <= int(c.x) + 2; ++x) {
          on_maximum |= std::hypot(x - c.x, y - c.y) <= 1.5 && response(y, x) >= dilated(y, x) &&
                        response(y, x) > 0;
        }
      }
      EXPECT_TRUE(on_maximum) << c;
    }
  }
}

TEST(TrackFeatures, LucasKanadeFollowsAHomography) {
  const cv::Mat1b first = Texture(kSize, 6), second = Warp(first, kMildWarp);
  const FeatureSummary s = TrackFeatures(first, second, FeatureOptions());
  ASSERT_EQ(s.status, Status::kOk) << s.message;
  EXPECT_EQ(s.features, 500);
  EXPECT_GT(s.tracks.size(), 0.9 * s.features);
  std::vector<double> errors;
  for (const FeatureTrack& t : s.tracks)
    errors.push_back(cv::norm(t.second - Apply(kMildWarp, t.first)));
  EXPECT_LT(Median(errors), 0.1);
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() * 95 / 100], 0.3);
  EXPECT_GE(s.features_ms, 0);
  EXPECT_GT(s.tracking_ms, 0);
}

TEST(TrackFeatures, ForwardBackwardCheckDropsAChangedRegion) {
  const cv::Mat1b first = Texture(kSize, 7);
  cv::Mat1b second = Warp(first, kMildWarp);
  // Image 2 shows other texture in a box: nothing there corresponds to image 1.
  const cv::Rect changed(200, 150, 200, 160);
  Texture(kSize, 8)(changed).copyTo(second(changed));
  // Corners whose true image lies well inside the box, away from the textures' seam.
  const cv::Rect deep(changed.x + 15, changed.y + 15, changed.width - 30, changed.height - 30);
  int corners_inside = 0;
  for (const cv::Point2f& c : DetectCorners(first, FeatureOptions())) {
    corners_inside += deep.contains(Apply(kMildWarp, c));
  }
  ASSERT_GT(corners_inside, 30);
  // The backward pass over all four levels (the default) or the three finest. With one or two it
  // keeps 6-7 of the 41 (docs/monocular.md).
  for (const int levels : {8, 2}) {
    SCOPED_TRACE("lk_check_levels " + std::to_string(levels));
    FeatureOptions o;
    o.lk_check_levels = levels;
    const FeatureSummary s = TrackFeatures(first, second, o);
    ASSERT_EQ(s.status, Status::kOk) << s.message;
    int kept_inside = 0, kept_outside = 0;
    for (const FeatureTrack& t : s.tracks) {
      if (deep.contains(Apply(kMildWarp, t.first))) {
        ++kept_inside;
      } else {
        ++kept_outside;
      }
    }
    EXPECT_LT(kept_inside, 0.1 * corners_inside);
    EXPECT_GT(kept_outside, 0.8 * (s.features - corners_inside));
  }
}

TEST(TrackFeatures, OrbMatchesARotatedScaledView) {
  const cv::Matx33d h = Similarity(15, 1.1, 4, -3);
  const cv::Mat1b first = Texture(kSize, 9), second = Warp(first, h);
  FeatureOptions o;
  o.matcher = FeatureMatcher::kOrb;
  const FeatureSummary s = TrackFeatures(first, second, o);
  ASSERT_EQ(s.status, Status::kOk) << s.message;
  int correct = 0;
  for (const FeatureTrack& t : s.tracks) correct += cv::norm(t.second - Apply(h, t.first)) < 2;
  EXPECT_GT(s.tracks.size(), 100u);
  EXPECT_GT(correct, 0.9 * s.tracks.size());
}

TEST(TrackFeatures, RejectsDifferentSizesAndReportsBlankImages) {
  const cv::Mat1b a = Texture(kSize, 10), b = Texture(cv::Size(320, 240), 11);
  EXPECT_THROW(TrackFeatures(a, b, FeatureOptions()), InputError);
  EXPECT_THROW(TrackFeatures(cv::Mat1b(), cv::Mat1b(), FeatureOptions()), InputError);
  const cv::Mat1b blank(kSize, 128);
  for (FeatureMatcher m : {FeatureMatcher::kLucasKanade, FeatureMatcher::kOrb}) {
    FeatureOptions o;
    o.matcher = m;
    const FeatureSummary s = TrackFeatures(blank, blank, o);
    EXPECT_EQ(s.status, Status::kTooFewPoints);
    EXPECT_EQ(s.features, 0);
    EXPECT_TRUE(s.tracks.empty());
    EXPECT_FALSE(s.message.empty());
  }
  // Corners in image 1 but nothing to follow or match in a blank image 2.
  for (FeatureMatcher m : {FeatureMatcher::kLucasKanade, FeatureMatcher::kOrb}) {
    FeatureOptions o;
    o.matcher = m;
    const FeatureSummary s = TrackFeatures(a, blank, o);
    EXPECT_EQ(s.status, Status::kTooFewPoints);
    EXPECT_EQ(s.features, 500);
    EXPECT_TRUE(s.tracks.empty());
  }
}

}  // namespace
}  // namespace floorbench
