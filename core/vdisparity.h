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
