// A1 of Kircali & Tek: every pixel against a reference curve fitted once on a ground-only frame.
#include "core/curve_detectors.h"
#include "tools/floorbench/detectors/curve_model.h"
#include "tools/floorbench/detectors/typed.h"

namespace floorbench::detectors {
namespace {

// A1's options: the detector's, and the fit that makes its reference curve.
struct A1Options {
  FixedPitchOptions detect;
  CurveFitOptions calibration;  // plain least squares, as the paper fits it
  void Check() const {
    detect.Check();
    CheckGroup("calibration", calibration);
  }
};

template <typename V>
void Fields(V& v, A1Options& o) {
  Fields(v, o.detect);
  Nested(v, "calibration", o.calibration);
}

Calibration FromReference(ReferenceCurve ref) {
  Calibration c;
  c.width = ref.width;
  c.height = ref.height;
  c.source = ref.source;
  c.report = {{"model", CurveJson(ref.curve)}, {"fit_rms_m", ref.rms_m}, {"source", ref.source}};
  c.data = std::move(ref);
  return c;
}

const ReferenceCurve& Reference(const Calibration& c) {
  return std::any_cast<const ReferenceCurve&>(c.data);
}

CalibrationInfo ReferenceCurveCalibration() {
  CalibrationInfo info;
  info.what = "reference curve";
  info.hint = "--reference REF.json (make one with floorbench calibrate)";
  info.make = [](const DepthImage& ground, const CameraIntrinsics&, const Options& options,
                 const std::string& source) {
    const CurveFitSummary fit =
        CalibrateReferenceCurve(ground, OptionsAs<A1Options>(options).calibration);
    if (!fit.ok()) {
      throw InputError(source + ": reference curve fit failed (" +
                       std::string(StatusName(fit.status)) + "): " + fit.message);
    }
    Calibration c = FromReference({fit.curve, fit.rms_m, ground.cols, ground.rows, source});
    c.report["pixels"] = fit.num_points;
    c.report["iterations"] = fit.iterations;
    return c;
  };
  info.read = [](const std::string& path) { return FromReference(ReadReferenceCurve(path)); };
  info.write = [](const Calibration& c, const std::string& path) {
    WriteReferenceCurve(Reference(c), path);
  };
  return info;
}

DepthMethod<A1Options, CurveDetectionResult> A1Method() {
  DepthMethod<A1Options, CurveDetectionResult> m;
  m.detect = [](const DepthImage& depth, const CameraIntrinsics& k, const A1Options& o,
                const Calibration& c) {
    const ReferenceCurve& ref = Reference(c);
    CurveDetectionResult r = DetectFixedPitch(depth, k, ref.curve, o.detect);
    r.fit_rms = ref.rms_m;  // A1 fits nothing per frame: the calibration fit's error
    return r;
  };
  m.model = [](const CurveDetectionResult& r, const Calibration& c) {
    Json j = CurveModel(r);
    j.erase("inlier_rms_m");
    j.erase("inlier_fraction");
    j["reference"] = c.source;
    return j;
  };
  return m;
}

DetectorInfo A1Info() {
  DetectorInfo info = CurveDetectorInfo("a1", "A1 fixed pitch", 10);
  info.calibration = ReferenceCurveCalibration();
  return DepthDetector(std::move(info), A1Options{}, A1Method());
}

const bool kA1Registered = Register(A1Info());

}  // namespace
}  // namespace floorbench::detectors
