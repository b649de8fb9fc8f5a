#include "core/ground_mask.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/types.h"

namespace floorbench {
namespace {

std::string SizeText(const cv::Mat& m) {
  return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

// A row's columns lo..hi (none when lo > hi).
struct Span {
  int lo = 0, hi = -1;
};

// Narrows `span` to the integer x with a x + b >= 0.
void Restrict(double a, double b, Span* span) {
  constexpr double kFar = 1e9;  // beyond any image, and safe to convert to int
  if (a == 0) {
    if (b < 0) *span = Span{};
    return;
  }
  const double edge = std::clamp(-b / a, -kFar, kFar);
  if (a > 0) {
    span->lo = std::max(span->lo, static_cast<int>(std::ceil(edge)));
  } else {
    span->hi = std::min(span->hi, static_cast<int>(std::floor(edge)));
  }
}

// Per row of image 1, the pixels x whose H x lands in front of view 2 (w > 0) and inside image 2.
// Every condition is linear in x along a row, so the pixels are one span. warpPerspective alone
// would accept w < 0: those points map through infinity to plausible pixels.
std::vector<Span> WarpSpans(const cv::Matx33d& h, cv::Size size1, cv::Size size2) {
  const double max_x = size2.width - 1, max_y = size2.height - 1;
  std::vector<Span> spans(size1.height);
  for (int y = 0; y < size1.height; ++y) {
    const double cu = h(0, 1) * y + h(0, 2), cv = h(1, 1) * y + h(1, 2);
    const double cw = h(2, 1) * y + h(2, 2);
    Span s{0, size1.width - 1};
    Restrict(h(2, 0), cw - 1e-12, &s);                         // w > 0
    Restrict(h(0, 0), cu, &s);                                 // u >= 0
    Restrict(max_x * h(2, 0) - h(0, 0), max_x * cw - cu, &s);  // u <= max_x w
    Restrict(h(1, 0), cv, &s);                                 // v >= 0
    Restrict(max_y * h(2, 0) - h(1, 0), max_y * cw - cv, &s);  // v <= max_y w
    spans[y] = s;
  }
  return spans;
}

// The spans of pixels whose whole window (side 2 half + 1) lies in `spans`; the image's own edges
// do not count, as the window sums complete windows there by reflection.
std::vector<Span> ErodeSpans(const std::vector<Span>& spans, int half, int width) {
  const int rows = static_cast<int>(spans.size());
  std::vector<Span> out(rows);
  for (int y = 0; y < rows; ++y) {
    int lo = 0, hi = width - 1;
    for (int j = std::max(0, y - half); j <= std::min(rows - 1, y + half); ++j) {
      lo = std::max(lo, spans[j].lo);
      hi = std::min(hi, spans[j].hi);
    }
    out[y] = {lo == 0 ? 0 : lo + half, hi == width - 1 ? hi : hi - half};
  }
  return out;
}

// Images reused by every call on a thread: fresh pages cost a fault each, and this machine's
// faults are dear (the 8 MB below cost more than the arithmetic when allocated per call).
struct MaskScratch {
  cv::Mat1b warped;
  cv::Mat1w aa, bb, ab;  // products of two 8-bit values fit 16 bits
  cv::Mat1i sa, sb, saa, sbb, sab;
  std::vector<float> cov, norm;  // one row's covariance and sqrt(var_a var_b), scaled by n⁴
};

// Window sums of an 8- or 16-bit image, exact in 32-bit integers.
void WindowSums(const cv::Mat& image, int window, cv::Mat1i* sums) {
  cv::boxFilter(image, *sums, CV_32S, cv::Size(window, window), cv::Point(-1, -1), false,
                cv::BORDER_REFLECT);
}

}  // namespace

void GroundMaskOptions::Check() const {
  CheckFields(*this);
  if (window_px % 2 == 0) {
    throw OptionError("window_px", "must be odd, not " + std::to_string(window_px));
  }
}

cv::Mat1b GroundMask::Binary() const {
  cv::Mat1b binary;
  cv::compare(state, static_cast<int>(MaskState::kGround), binary, cv::CMP_EQ);
  return binary;
}

cv::Mat1b BelowHorizonMask(const CameraIntrinsics& k, const LevelRotation& r1, int width,
                           int height, double margin) {
  // Level ray r = R1ᵀ K⁻¹ (x, y, 1) = M (x, y, 1), with M written out.
  const Eigen::Matrix3d& r = r1.camera_from_level;
  Eigen::Matrix3d k_inverse;
  k_inverse << 1 / k.fx, 0, -k.cx / k.fx, 0, 1 / k.fy, -k.cy / k.fy, 0, 0, 1;
  const Eigen::Matrix3d m = r.transpose() * k_inverse;
  cv::Mat1b mask(height, width);
  for (int y = 0; y < height; ++y) {
    std::uint8_t* out = mask[y];
    for (int x = 0; x < width; ++x) {
      const double ray_y = m(1, 0) * x + m(1, 1) * y + m(1, 2);
      const double ray_z = m(2, 0) * x + m(2, 1) * y + m(2, 2);
      out[x] = (ray_z > 1e-9 && ray_y > margin * ray_z) ? 255 : 0;
    }
  }
  return mask;
}

GroundMask ComputeGroundMask(const cv::Mat1b& first, const cv::Mat1b& second,
                             const Eigen::Matrix3d& ground_homography,
                             const cv::Mat1b& below_horizon, const GroundMaskOptions& options) {
  options.Check();
  if (first.empty() || second.empty()) throw InputError("ComputeGroundMask: empty image");
  if (first.size() != second.size()) {
    throw InputError("ComputeGroundMask: images differ in size: " + SizeText(first) + " and " +
                     SizeText(second));
  }
  if (!below_horizon.empty() && below_horizon.size() != first.size()) {
    throw InputError("ComputeGroundMask: below-horizon mask is " + SizeText(below_horizon) +
                     ", the images " + SizeText(first));
  }
  if (!ground_homography.allFinite()) {
    throw InputError("ComputeGroundMask: the ground homography is not finite");
  }
  const auto start = std::chrono::steady_clock::now();
  // The scale's sign decides which points are in front of view 2 (w > 0): fix it by det H > 0,
  // which holds for a plane with both cameras on the same side, the floor's case.
  const double sign = ground_homography.determinant() < 0 ? -1 : 1;
  cv::Matx33d h;
  for (int i = 0; i < 9; ++i) h.val[i] = sign * ground_homography(i / 3, i % 3);

  static thread_local MaskScratch scratch;
  MaskScratch& m = scratch;
  // warped(x) = second(H x)
  cv::warpPerspective(second, m.warped, h, first.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                      cv::BORDER_CONSTANT, 0);
  const int n = options.window_px;
  const std::vector<Span> valid =
      ErodeSpans(WarpSpans(h, first.size(), second.size()), n / 2, first.cols);
  cv::multiply(first, first, m.aa, 1, CV_16U);
  cv::multiply(m.warped, m.warped, m.bb, 1, CV_16U);
  cv::multiply(first, m.warped, m.ab, 1, CV_16U);
  WindowSums(first, n, &m.sa);
  WindowSums(m.warped, n, &m.sb);
  WindowSums(m.aa, n, &m.saa);
  WindowSums(m.bb, n, &m.sbb);
  WindowSums(m.ab, n, &m.sab);

  GroundMask mask;
  mask.state.create(first.size());
  mask.ncc.create(first.size());
  const double count = double(n) * n;
  // Window std below min_texture <=> n² var = count Σa² - (Σa)² below (count min_texture)².
  const float min_var = static_cast<float>(std::pow(count * options.min_texture, 2));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float min_ncc = static_cast<float>(options.min_ncc);
  constexpr auto kGround = static_cast<std::uint8_t>(MaskState::kGround);
  constexpr auto kNotGround = static_cast<std::uint8_t>(MaskState::kNotGround);
  constexpr auto kUnknown = static_cast<std::uint8_t>(MaskState::kUnknown);
  const std::vector<std::uint8_t> everywhere(first.cols, 255);
  m.cov.resize(first.cols);
  m.norm.resize(first.cols);
  float *cov = m.cov.data(), *norm = m.norm.data();
  const int cols = first.cols;
  for (int y = 0; y < first.rows; ++y) {
    std::uint8_t* __restrict state = mask.state[y];
    float* __restrict ncc = mask.ncc[y];
    const std::uint8_t* below = below_horizon.empty() ? everywhere.data() : below_horizon[y];
    const int lo = std::max(0, valid[y].lo), hi = std::min(cols - 1, valid[y].hi);
    const int *sa = m.sa[y], *sb = m.sb[y], *saa = m.saa[y], *sbb = m.sbb[y], *sab = m.sab[y];
    // Above the horizon nothing is ground, whatever the images say; elsewhere out of view of
    // image 2 is unknown.
    for (int x = 0; x < cols; ++x) {
      ncc[x] = nan;
      state[x] = below[x] ? kUnknown : kNotGround;
    }
    if (lo > hi) continue;
    // Exact integer moments in doubles, then float; branch-free so that the loops vectorise, with
    // the square roots in cv::sqrt over the row.
    for (int x = lo; x <= hi; ++x) {
      const double a = sa[x], b = sb[x];
      const float var_a = static_cast<float>(count * saa[x] - a * a);
      const float var_b = static_cast<float>(count * sbb[x] - b * b);
      const bool ok = (var_a >= min_var) & (var_b >= min_var) & (var_a > 0) & (var_b > 0);
      cov[x] = static_cast<float>(count * sab[x] - a * b);
      norm[x] = ok ? var_a * var_b : nan;
    }
    cv::Mat1f norm_row(1, hi - lo + 1, norm + lo);
    cv::sqrt(norm_row, norm_row);
    for (int x = lo; x <= hi; ++x) ncc[x] = cov[x] / norm[x];  // NaN where untextured
    for (int x = lo; x <= hi; ++x) {
      const float r = ncc[x];
      const std::uint8_t seen = r >= min_ncc ? kGround : (r == r ? kNotGround : kUnknown);
      state[x] = below[x] ? seen : kNotGround;
    }
  }
  mask.milliseconds = MillisecondsSince(start);
  return mask;
}

}  // namespace floorbench
