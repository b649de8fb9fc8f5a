// floorbench's own detector: the ground's inverse depth is linear in pixel coordinates.
#include <cstdio>

#include "core/plane_detector.h"
#include "tools/floorbench/detectors/typed.h"

namespace floorbench::detectors {
namespace {

DepthMethod<PlaneOptions, PlaneDetectionResult> PlaneMethod() {
  DepthMethod<PlaneOptions, PlaneDetectionResult> m;
  m.detect = [](const DepthImage& depth, const CameraIntrinsics& k, const PlaneOptions& o,
                const Calibration&) { return DetectPlane(depth, k, o); };
  m.model = [](const PlaneDetectionResult& r, const Calibration&) {
    return Json{{"model",
                 {{"formula", "1/z = alpha*u + beta*v + gamma"},
                  {"alpha", r.plane.alpha},
                  {"beta", r.plane.beta},
                  {"gamma", r.plane.gamma},
                  {"height_m", r.plane.height_m},
                  {"pitch_deg", r.plane.pitch_deg},
                  {"roll_deg", r.plane.roll_deg}}},
                {"fit_rms_px", r.fit_rms},
                {"inliers", r.inliers}};
  };
  m.summary = [](const PlaneDetectionResult& r) {
    char buf[80];
    std::snprintf(buf, sizeof buf, "h %.3f m, pitch %.2f, roll %.2f", r.plane.height_m,
                  r.plane.pitch_deg, r.plane.roll_deg);
    return std::string(buf);
  };
  return m;
}

const bool kPlaneRegistered =
    Register(DepthDetector({.name = "plane",
                            .title = "inverse-depth plane",
                            .order = 50,
                            .threshold_unit = "m of height",
                            .default_grid = "0.002:0.01:0.001,0.0125:0.03:0.0025,0.035:0.06:0.005,"
                                            "0.07:0.1:0.01,0.125:0.2:0.025,0.25:0.3:0.05",
                            .fit_rms_unit = "px"},
                           PlaneOptions{}, PlaneMethod()));

}  // namespace
}  // namespace floorbench::detectors
