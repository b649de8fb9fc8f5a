#include "core/segmentation.h"

#include <algorithm>
#include <cmath>

namespace floorbench {

void MarkFailed(const DepthImage& depth, Status status, std::string message,
                SegmentationResult* result) {
  result->status = status;
  result->message = std::move(message);
  result->labels = LabelImage(depth.rows, depth.cols, ToByte(Label::kInvalid));
  result->reliable = false;
}

void ClassifyByRowBounds(const DepthImage& depth, const std::vector<float>& lo,
                         const std::vector<float>& hi, LabelImage* labels) {
  labels->create(depth.rows, depth.cols);
  const int cols = depth.cols;  // a local: stores through uint8_t* would force reloads
  for (int r = 0; r < depth.rows; ++r) {
    const float* __restrict z = depth.ptr<float>(r);
    std::uint8_t* __restrict out = labels->ptr<std::uint8_t>(r);
    const float l = lo[r], h = hi[r];
    for (int c = 0; c < cols; ++c) {
      const float v = z[c];
      // Branch-free so the compiler vectorises it: 0 invalid, 1 ground, 2 closer, 3 farther.
      const int valid = v > 0.f, closer = v<l, farther = v> h;
      out[c] = static_cast<std::uint8_t>(valid * (1 + closer + 2 * farther));
    }
  }
}

void InterpolateRowKnots(const float* knot_values, int cols, float* row) {
  const int spans = RowKnots(cols) - 1;
  for (int j = 0; j < spans; ++j) {
    const int u0 = j * kRowKnotPx, width = RowKnotColumn(j + 1, cols) - u0;
    const float r0 = knot_values[j];
    const float step = (knot_values[j + 1] - r0) / static_cast<float>(width);
    float* __restrict span = row + u0;
    if (width == kRowKnotPx) {  // a fixed trip count: one vector
      // Not unrolled first: GCC 12 would then build step * i lane by lane.
#pragma GCC unroll 1
      for (int i = 0; i < kRowKnotPx; ++i) span[i] = r0 + step * static_cast<float>(i);
    } else {
      for (int i = 0; i < width; ++i) span[i] = r0 + step * static_cast<float>(i);
    }
  }
  row[cols - 1] = knot_values[spans];
}

void LabelsFromResidual(const cv::Mat1f& residual, const DepthImage& depth, double band,
                        LabelImage* labels) {
  labels->create(depth.rows, depth.cols);
  const float t = static_cast<float>(band);
  const int cols = depth.cols;
  for (int r = 0; r < depth.rows; ++r) {
    const float* __restrict z = depth.ptr<float>(r);
    const float* __restrict e = residual.ptr<float>(r);
    std::uint8_t* __restrict out = labels->ptr<std::uint8_t>(r);
    for (int c = 0; c < cols; ++c) {
      const int valid = z[c] > 0.f, closer = e[c]<-t, farther = e[c]> t;
      out[c] = static_cast<std::uint8_t>(valid * (1 + closer + 2 * farther));
    }
  }
}

void ClassifyByRow(const DepthImage& depth, const std::vector<float>& ground_by_row,
                   const ThresholdOptions& threshold, double focal_px, int first_row, int last_row,
                   SegmentationResult* result) {
  LabelImage* labels = &result->labels;
  GroundSpread* spread = &result->spread;
  if (threshold.mode == ThresholdMode::kConstant) {
    result->residual.create(depth.rows, depth.cols);
    for (int r = 0; r < depth.rows; ++r) {
      const float* __restrict z = depth.ptr<float>(r);
      float* __restrict e = result->residual.ptr<float>(r);
      const float g = ground_by_row[r];
      for (int c = 0; c < depth.cols; ++c) e[c] = z[c] - g;
    }
    LabelsFromResidual(result->residual, depth, threshold.constant, labels);
    return;
  }
  if (threshold.SelfCalibrated()) {
    *spread =
        EstimateGroundSpreadByRow(depth, ground_by_row, first_row, last_row, threshold, focal_px);
  }
  const BandForm form = threshold.Form(focal_px, spread);
  std::vector<float> lo(depth.rows), hi(depth.rows);
  for (int r = 0; r < depth.rows; ++r) {
    const double band = form.At(static_cast<double>(ground_by_row[r]));
    lo[r] = static_cast<float>(ground_by_row[r] - band);
    hi[r] = static_cast<float>(ground_by_row[r] + band);
  }
  ClassifyByRowBounds(depth, lo, hi, labels);
}

namespace {
// Narrows [t0, t1] to where 0 <= p + t dp <= hi.
void ClipToRange(double p, double dp, double hi, double* t0, double* t1) {
  if (std::abs(dp) < 1e-12) {
    if (p < 0 || p > hi) *t1 = *t0 - 1;
    return;
  }
  double a = -p / dp, b = (hi - p) / dp;
  if (a > b) std::swap(a, b);
  *t0 = std::max(*t0, a);
  *t1 = std::min(*t1, b);
}
}  // namespace

double FarthestCornerDistance(double cx, double cy, int cols, int rows) {
  const double dx = std::max(std::abs(cx), std::abs(cols - 1.0 - cx));
  const double dy = std::max(std::abs(cy), std::abs(rows - 1.0 - cy));
  return std::hypot(dx, dy);
}

bool RotatedRowSpan(double vr, double sin_roll, double cos_roll, double cx, double cy, int cols,
                    int rows, double* t0, double* t1) {
  *t0 = -static_cast<double>(cols + rows);
  *t1 = cols + rows;
  ClipToRange(cx + sin_roll * vr, cos_roll, cols - 1.0, t0, t1);
  ClipToRange(cy + cos_roll * vr, -sin_roll, rows - 1.0, t0, t1);
  return *t1 >= *t0;
}

}  // namespace floorbench
