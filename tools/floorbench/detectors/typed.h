// What most detector files need to register a depth detector: its Options struct behind the
// type-erased Options, and a Detector made of three functions (detect, model, summary).
#pragma once

#include <chrono>
#include <memory>
#include <utility>

#include "tools/floorbench/detectors/registry.h"

namespace floorbench::detectors {

template <typename T>
class TypedOptions : public Options {
 public:
  explicit TypedOptions(T value) : value(std::move(value)) {}
  std::unique_ptr<Options> Clone() const override {
    return std::make_unique<TypedOptions<T>>(*this);
  }
  bool Set(const std::string& key, const Json& v, const std::string& source) override {
    return SetOption(&value, key, v, source);
  }
  Json ToJson() const override { return OptionsToJson(value); }
  std::vector<OptionInfo> Describe() const override { return DescribeOptions(value); }
  void Check() const override { value.Check(); }

  T value;
};

// The typed options behind `options`; throws std::logic_error for another detector's.
template <typename T>
const T& OptionsAs(const Options& options) {
  const auto* typed = dynamic_cast<const TypedOptions<T>*>(&options);
  if (typed == nullptr) throw std::logic_error("options of another detector");
  return typed->value;
}

template <typename T, typename R>
struct DepthMethod {
  // Runs on one frame; `calibration` is empty for detectors without one.
  std::function<R(const DepthImage&, const CameraIntrinsics&, const T&, const Calibration&)> detect;
  // The report's model part: {"model": {...}, "fit_rms_m": ..., ...}.
  std::function<Json(const R&, const Calibration&)> model;
  std::function<std::string(const R&)> summary;  // "" when there is nothing to add
};

template <typename T, typename R>
class TypedDetector : public Detector {
 public:
  TypedDetector(T options, Calibration calibration, DepthMethod<T, R> method)
      : options_(std::move(options)),
        calibration_(std::move(calibration)),
        method_(std::move(method)) {}

  Detection Run(const DepthImage& depth, const CameraIntrinsics& intrinsics) const override {
    const auto start = std::chrono::steady_clock::now();
    R result = method_.detect(depth, intrinsics, options_, calibration_);
    const double ms = MillisecondsSince(start);
    return Detection::Of(std::move(result), ms);
  }
  Json Model(const Detection& d) const override { return method_.model(Typed(d), calibration_); }
  std::string Summary(const Detection& d) const override {
    return method_.summary ? method_.summary(Typed(d)) : "";
  }

 private:
  const R& Typed(const Detection& d) const {
    const R* r = d.As<R>();
    if (r == nullptr) throw std::logic_error("a detection of another detector");
    return *r;
  }
  T options_;
  Calibration calibration_;
  DepthMethod<T, R> method_;
};

// Fills in default_options and build of a depth-frame detector.
template <typename T, typename R>
DetectorInfo DepthDetector(DetectorInfo info, T defaults, DepthMethod<T, R> method) {
  info.input = InputKind::kDepthFrame;
  info.default_options = [defaults] { return std::make_unique<TypedOptions<T>>(defaults); };
  info.build = [method](const Options& options,
                        const Calibration* calibration) -> std::unique_ptr<Detector> {
    const T& typed = OptionsAs<T>(options);
    typed.Check();
    return std::make_unique<TypedDetector<T, R>>(
        typed, calibration != nullptr ? *calibration : Calibration{}, method);
  };
  return info;
}

}  // namespace floorbench::detectors
