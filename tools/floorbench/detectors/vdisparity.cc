// The V-disparity baseline of Labayrade, Aubert & Tarel: a Hough line in the V-disparity image.
#include "core/vdisparity.h"

#include "tools/floorbench/detectors/typed.h"

namespace floorbench::detectors {
namespace {

DepthMethod<VDisparityOptions, VDisparityResult> VDisparityMethod() {
  DepthMethod<VDisparityOptions, VDisparityResult> m;
  m.detect = [](const DepthImage& depth, const CameraIntrinsics& k, const VDisparityOptions& o,
                const Calibration&) { return DetectVDisparity(depth, k, o); };
  m.model = [](const VDisparityResult& r, const Calibration&) {
    return Json{{"model",
                 {{"formula", "disparity_px = slope*row + intercept"},
                  {"slope", r.slope_px},
                  {"intercept", r.intercept_px},
                  {"hough_angle_deg", r.hough_angle_deg}}},
                {"fit_rms_px", r.fit_rms}};
  };
  return m;
}

const bool kRegistered = Register(DepthDetector({.name = "vdisp",
                                                 .title = "V-disparity",
                                                 .order = 40,
                                                 .threshold_unit = "px of disparity",
                                                 .default_grid = "0.05:3:0.05",
                                                 .fit_rms_unit = "px"},
                                                VDisparityOptions{}, VDisparityMethod()));

}  // namespace
}  // namespace floorbench::detectors
