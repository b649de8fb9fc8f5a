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

DetectorInfo VDisparityInfo() {
  DetectorInfo info;
  info.name = "vdisp";
  info.title = "V-disparity";
  info.order = 40;
  info.threshold_unit = "px of disparity";
  info.default_grid = "0.05:3:0.05";
  info.fit_rms_unit = "px";
  return DepthDetector(std::move(info), VDisparityOptions{}, VDisparityMethod());
}

const bool kRegistered = Register(VDisparityInfo());

}  // namespace
}  // namespace floorbench::detectors
