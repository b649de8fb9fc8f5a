// A3 of Kircali & Tek: a roll search by row-histogram peaks, then A2 on the rotated rows.
#include <cstdio>

#include "core/roll_compensated.h"
#include "tools/floorbench/detectors/curve_model.h"
#include "tools/floorbench/detectors/typed.h"

namespace floorbench::detectors {
namespace {

DepthMethod<RollCompensatedOptions, CurveDetectionResult> A3Method() {
  DepthMethod<RollCompensatedOptions, CurveDetectionResult> m;
  m.detect = [](const DepthImage& depth, const CameraIntrinsics& k, const RollCompensatedOptions& o,
                const Calibration&) { return DetectRollCompensated(depth, k, o); };
  m.model = [](const CurveDetectionResult& r, const Calibration&) {
    Json j = CurveModel(r);
    j["roll_deg"] = r.roll_deg;
    return j;
  };
  m.summary = [](const CurveDetectionResult& r) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "roll found %.1f deg", r.roll_deg);
    return std::string(buf);
  };
  return m;
}

DetectorInfo A3Info() {
  DetectorInfo info = CurveDetectorInfo("a3", "A3 pitch and roll compensated", 30);
  AsPublishedEnvelopeFit(&info);
  return DepthDetector(std::move(info), RollCompensatedOptions{}, A3Method());
}

const bool kA3Registered = Register(A3Info());

}  // namespace
}  // namespace floorbench::detectors
