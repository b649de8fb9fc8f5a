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

// Up to 40 px: under roll the best band swallows the whole frame, and the grid must reach it.
const bool kVdisparityRegistered = Register(DepthDetector(
    {.name = "vdisp",
     .title = "V-disparity",
     .order = 40,
     .threshold_unit = "px of disparity",
     .default_grid = "0.05:0.5:0.05,0.6:1:0.1,1.25:2:0.25,2.5:5:0.5,6:10:1,12:20:2,25:40:5",
     .fit_rms_unit = "px",
     .as_published = {{"refine", false}}},  // the Hough line alone
    VDisparityOptions{}, VDisparityMethod()));

}  // namespace
}  // namespace floorbench::detectors
