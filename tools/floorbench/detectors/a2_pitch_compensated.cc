// A2 of Kircali & Tek: the curve refitted every frame on the depth envelope.
#include "core/curve_detectors.h"
#include "tools/floorbench/detectors/curve_model.h"
#include "tools/floorbench/detectors/typed.h"

namespace floorbench::detectors {
namespace {

DepthMethod<PitchCompensatedOptions, CurveDetectionResult> A2Method() {
  DepthMethod<PitchCompensatedOptions, CurveDetectionResult> m;
  m.detect = [](const DepthImage& depth, const CameraIntrinsics& k,
                const PitchCompensatedOptions& o,
                const Calibration&) { return DetectPitchCompensated(depth, k, o); };
  m.model = [](const CurveDetectionResult& r, const Calibration&) { return CurveModel(r); };
  return m;
}

DetectorInfo A2Info() {
  DetectorInfo info = CurveDetectorInfo("a2", "A2 pitch compensated", 20);
  AsPublishedEnvelopeFit(&info);
  return DepthDetector(std::move(info), PitchCompensatedOptions{}, A2Method());
}

const bool kA2Registered = Register(A2Info());

}  // namespace
}  // namespace floorbench::detectors
