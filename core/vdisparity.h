// The V-disparity baseline of Labayrade, Aubert & Tarel (2002), as the depth paper implements it.
#pragma once

#include "core/camera.h"
#include "core/segmentation.h"

namespace floorbench {

struct VDisparityOptions {
  // Constant band in pixels of disparity d = f b / z; or sensor-aware, converted from metres.
  ThresholdOptions threshold = MakeThreshold(ThresholdMode::kConstant, 0.5);
  // The V-disparity image has this many disparity columns spanning [0, the high percentile of the
  // frame's disparities]; 0 = as many as the frame has rows, so a 45-degree line is typical.
  int disparity_bins = 0;
  double max_disparity_percentile = 0.99;
  // Hough normal angle range of the ground line (Matlab's convention), as in the depth paper.
  double min_angle_deg = -60.0;
  double max_angle_deg = -30.0;
  double angle_step_deg = 1.0;  // the least-squares refinement below recovers finer angles
  double rho_step = 1.0;
  int min_cell_count = 2;  // V-disparity cells with fewer pixels do not vote
  // Weighted least squares on the cells within this many columns of the Hough line.
  bool refine = true;
  double refine_band_bins = 3.0;
  double reliable_rms_px = 0.5;  // RMS (disparity px) of voting cells about the line
  int min_line_rows = 20;        // rows with a voting cell near the line, or no ground
  void Check() const;
};

template <typename V>
void Fields(V& v, VDisparityOptions& o) {
  Nested(v, "threshold", o.threshold);
  v.Int("disparity_bins", o.disparity_bins, AtLeast(0),
        "disparity columns of the V-disparity image; 0 = the frame's row count");
  v.Num("max_disparity_percentile", o.max_disparity_percentile, AboveUpTo(0, 1),
        "the disparity axis spans [0, this percentile]");
  v.Num("min_angle_deg", o.min_angle_deg, OpenBetween(-90, 90), "Hough normal angle: lowest");
  v.Num("max_angle_deg", o.max_angle_deg, OpenBetween(-90, 90), "Hough normal angle: highest");
  v.Num("angle_step_deg", o.angle_step_deg, Above(0), "Hough angle step");
  v.Num("rho_step", o.rho_step, Above(0), "Hough distance step, cells");
  v.Int("min_cell_count", o.min_cell_count, AtLeast(0), "cells with fewer pixels do not vote");
  v.Bool("refine", o.refine, "weighted least squares on the cells near the Hough line");
  v.Num("refine_band_bins", o.refine_band_bins, Above(0), "refinement band, disparity columns");
  v.Num("reliable_rms_px", o.reliable_rms_px, Above(0), "reliable when the line RMS is below");
  v.Int("min_line_rows", o.min_line_rows, AtLeast(2), "rows near the line, or no ground");
}

struct VDisparityResult : SegmentationResult {
  // Ground line d(v) = slope_px * v + intercept_px (disparity in pixels, v = row).
  double slope_px = 0, intercept_px = 0;
  double hough_angle_deg = 0;
  cv::Mat1f vdisparity;  // rows x disparity_bins counts, for plots
  double bin_width_px = 0;
};

VDisparityResult DetectVDisparity(const DepthImage& depth, const CameraIntrinsics& intrinsics,
                                  const VDisparityOptions& options = {});

}  // namespace floorbench
