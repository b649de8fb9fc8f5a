// What every ground detector returns, and the per-pixel classification they share.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/ground_spread.h"
#include "core/threshold.h"
#include "core/types.h"

namespace floorbench {

struct SegmentationResult {
  Status status = Status::kOk;
  std::string message;
  LabelImage labels;     // same size as the input; all kInvalid when status is not kOk
  double fit_rms = 0;    // RMS error of the model fit, in the model's unit (see each method)
  bool reliable = true;  // fit_rms within the method's bound
  GroundSpread spread;   // threshold.mode auto: the inliers' spread the band was set from
  // threshold.mode constant: each pixel's signed residual to the ground model in the threshold's
  // unit (negative: closer / above, +-inf where the model has no ground), so that the labels are
  // exactly LabelsFromResidual(residual, depth, T). Empty in the other modes, and where the band
  // changes the fit itself. What lets eval score every threshold from one run (ScoreBandSweep).
  cv::Mat1f residual;
  bool ok() const { return status == Status::kOk; }
};

// Labels at constant band T from signed residuals: obstacle below -T, drop-off above T, ground
// between; invalid where depth <= 0. Compared in float (T rounded once), as ScoreBandSweep does.
void LabelsFromResidual(const cv::Mat1f& residual, const DepthImage& depth, double band,
                        LabelImage* labels);

// Sets status, message and an all-invalid label image of the frame's size.
void MarkFailed(const DepthImage& depth, Status status, std::string message,
                SegmentationResult* result);

// Classifies pixel depth z against ground depth z_ground with half-width band: ground within it,
// obstacle when closer, drop-off when farther. Invalid depth (<= 0) stays kInvalid.
inline Label ClassifyDepth(float z, float z_ground, float band) {
  if (!(z > 0.f)) return Label::kInvalid;
  if (z < z_ground - band) return Label::kObstacle;
  if (z > z_ground + band) return Label::kDropOff;
  return Label::kGround;
}

// Per row r: obstacle when z < lo[r], drop-off when z > hi[r], ground between.
void ClassifyByRowBounds(const DepthImage& depth, const std::vector<float>& lo,
                         const std::vector<float>& hi, LabelImage* labels);

// A quantity that varies smoothly along an image row, given at knots u_j = min(j kRowKnotPx, cols -
// 1), j = 0 .. RowKnots(cols) - 1, filled in between by linear interpolation: per-pixel loops
// then need no lookups, divisions or roots, and vectorise.
inline constexpr int kRowKnotPx = 16;
inline int RowKnots(int cols) { return (cols + kRowKnotPx - 2) / kRowKnotPx + 1; }
inline int RowKnotColumn(int j, int cols) { return std::min(j * kRowKnotPx, cols - 1); }
void InterpolateRowKnots(const float* knot_values, int cols, float* row);

// A1/A2: ground depth depends on the row only; ground_by_row has one entry per image row. In
// threshold mode auto the band is set from the spread fitted on rows [first_row, last_row] (the
// rows the model was fitted on), stored in result->spread; in mode constant result->residual is
// depth minus the row's ground depth.
void ClassifyByRow(const DepthImage& depth, const std::vector<float>& ground_by_row,
                   const ThresholdOptions& threshold, double focal_px, int first_row, int last_row,
                   SegmentationResult* result);

// Rotated rows (A3, and A2's refit with roll 0): row vr of the image rotated by roll holds pixels
// (cx + cos(roll) t + sin(roll) vr, cy - sin(roll) t + cos(roll) vr). Sets [t0, t1] to the part
// inside a cols x rows image; false when the row misses it.
// Distance from (cx, cy) to the farthest image corner: bounds |rotated row - cy| at any roll, also
// for a principal point far off the image centre.
double FarthestCornerDistance(double cx, double cy, int cols, int rows);

bool RotatedRowSpan(double vr, double sin_roll, double cos_roll, double cx, double cy, int cols,
                    int rows, double* t0, double* t1);

}  // namespace floorbench
