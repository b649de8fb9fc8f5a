// floorbench homography: the monocular ground detector (Zhou & Li) on one image pair, on the
// strided pairs of a video, or on every pair of a rendered dataset scored against its truth.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/depth_io.h"
#include "core/mono_detector.h"
#include "tools/floorbench/commands.h"
#include "tools/floorbench/detector_flags.h"
#include "tools/floorbench/evaluate_pairs.h"
#include "tools/floorbench/mono_overlay.h"
#include "tools/floorbench/opencv_gui.h"
#include "tools/floorbench/progress.h"
#include "tools/floorbench/staged_folder.h"

namespace floorbench::cli {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using detectors::Calibration;
using detectors::Detection;
using detectors::DetectorInfo;

constexpr int kOverlayEvery = 25;  // --video without --overlays: one overlay per this many pairs

struct HomographyArgs {
  std::vector<std::string> pair;
  std::string video, dataset, intrinsics, r1, method, out, options;
  std::vector<std::string> set;
  std::optional<int> stride, max_pairs;
  bool overlays = false;
};

// One mode, its flags, and an output that is none of the inputs.
void CheckArgs(const HomographyArgs& a) {
  const int modes = !a.pair.empty() + !a.video.empty() + !a.dataset.empty();
  if (modes != 1) {
    throw InputError("give exactly one of --pair A B, --video FILE, --dataset DIR");
  }
  if (a.dataset.empty()) {
    if (a.intrinsics.empty()) throw InputError("--intrinsics K.yaml is required (the camera's)");
    if (a.r1.empty()) {
      throw InputError("--r1 R1.json is required (make one with floorbench calibrate-r1)");
    }
  } else if (!a.intrinsics.empty()) {
    throw InputError("--intrinsics: --dataset reads its camera from sequence.json");
  }
  if (!a.pair.empty() && (a.stride || a.max_pairs)) {
    throw InputError("--stride and --max-pairs apply to --video and --dataset, not --pair");
  }
  if (a.stride && *a.stride < 1) throw InputError("--stride: must be at least 1");
  if (a.max_pairs && *a.max_pairs < 0) throw InputError("--max-pairs: must be 0 (all) or more");
  std::vector<std::pair<std::string, std::string>> inputs = {{a.video, "--video"},
                                                             {a.dataset, "--dataset"},
                                                             {a.intrinsics, "--intrinsics"},
                                                             {a.r1, "--r1"},
                                                             {a.options, "--options"}};
  for (const std::string& p : a.pair) inputs.emplace_back(p, "--pair");
  for (const auto& [path, flag] : inputs) {
    if (SamePath(a.out, path)) throw InputError(a.out + ": --out names the input of " + flag);
  }
}

// --options FILE, then --method (shorthand for --set search.method=X), then each --set.
std::vector<detectors::Override> Overrides(const HomographyArgs& a) {
  std::vector<detectors::Override> out;
  if (!a.options.empty()) out = OptionsFileOverrides(a.options);
  if (!a.method.empty()) out.push_back({"search.method", a.method, "--method " + a.method});
  for (const detectors::Override& o : detectors::ParseSetFlags(a.set)) out.push_back(o);
  return out;
}

// The homography detector with its options and R1, built once.
struct Configured {
  const DetectorInfo* info = nullptr;
  std::unique_ptr<detectors::Options> options;
  Calibration r1;
  std::unique_ptr<detectors::Detector> detector;

  const LevelRotation& R1() const { return std::any_cast<const LevelRotation&>(r1.data); }
  Json Report(const Detection& d) const { return detectors::Report(*info, *options, *detector, d); }
};

Configured Configure(const HomographyArgs& a) {
  Configured c;
  c.info = &detectors::FindDetector("homography", detectors::InputKind::kImagePair);
  c.options = detectors::ConfiguredOptions(*c.info, Overrides(a));
  c.r1 = c.info->calibration->read(a.r1);
  c.detector = c.info->build(*c.options, &c.r1);
  return c;
}

// Intrinsics without a size take the images'; with one, it must be theirs.
CameraIntrinsics SizedIntrinsics(const std::string& path, const cv::Mat& image,
                                 const std::string& image_name) {
  CameraIntrinsics k = ReadIntrinsics(path);
  if (k.width == 0 && k.height == 0) {
    k.width = image.cols;
    k.height = image.rows;
  } else if (k.width != image.cols || k.height != image.rows) {
    throw InputError(image_name + ": the image is " + std::to_string(image.cols) + "x" +
                     std::to_string(image.rows) + " but " + path + " is for " +
                     std::to_string(k.width) + "x" + std::to_string(k.height));
  }
  return k;
}

std::string FeaturesCsv(const MonoGroundResult& r) {
  std::string csv = "u,v,u2,v2,ground\n";
  char line[96];
  for (std::size_t i = 0; i < r.tracks.size(); ++i) {
    const FeatureTrack& t = r.tracks[i];
    std::snprintf(line, sizeof line, "%.4f,%.4f,%.4f,%.4f,%d\n", t.first.x, t.first.y, t.second.x,
                  t.second.y, r.ground[i] ? 1 : 0);
    csv += line;
  }
  return csv;
}

// 255 ground, 0 not ground or unknown; all 0 without a model.
cv::Mat1b MaskImage(const MonoGroundResult& r, const cv::Size& size) {
  if (r.mask.state.empty()) return cv::Mat1b(size, 0);
  return r.mask.Binary();
}

const MonoGroundResult& Result(const Detection& d) { return *d.As<MonoGroundResult>(); }

int RunPair(const HomographyArgs& a) {
  const Configured c = Configure(a);
  const cv::Mat first = ReadPairImage(a.pair[0]), second = ReadPairImage(a.pair[1]);
  if (first.size() != second.size()) {
    throw InputError(a.pair[1] + ": " + std::to_string(second.cols) + "x" +
                     std::to_string(second.rows) + ", but " + a.pair[0] + " is " +
                     std::to_string(first.cols) + "x" + std::to_string(first.rows));
  }
  const CameraIntrinsics k = SizedIntrinsics(a.intrinsics, first, a.pair[0]);
  const Detection run = c.detector->RunPair(first, second, k);
  const MonoGroundResult& r = Result(run);
  Json report = c.Report(run);
  report["first"] = a.pair[0];
  report["second"] = a.pair[1];
  report["intrinsics"] = a.intrinsics;
  StagedFolder folder(a.out);
  WriteTextAtomic(report.dump(2) + "\n", folder.Path("result.json"));
  WriteTextAtomic(FeaturesCsv(r), folder.Path("features.csv"));
  WriteImagesAtomic({{MaskImage(r, first.size()), folder.Path("ground_mask.png")},
                     {MonoOverlay(first, r, k, c.R1()), folder.Path("overlay.png")}});
  folder.Commit();
  std::cout << report.dump() << std::endl;
  return 0;  // a pair without a model is a result: its status says why
}

// OpenCV's own log lines (a backend that cannot read a file, the image reader looking for the
// frame after the last) stay quiet while a video is read: the one error line says what failed.
class QuietOpenCv {
 public:
  QuietOpenCv() : level_(cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT)) {}
  ~QuietOpenCv() { cv::utils::logging::setLogLevel(level_); }
  QuietOpenCv(const QuietOpenCv&) = delete;
  QuietOpenCv& operator=(const QuietOpenCv&) = delete;

 private:
  cv::utils::logging::LogLevel level_;
};

std::unique_ptr<VideoReader> OpenVideo(const std::string& path) {
  // An image pattern (frames/%06d.png) names no file: its folder must be there.
  const bool pattern = path.find('%') != std::string::npos;
  if (pattern) {
    const fs::path folder = fs::path(path).parent_path();
    if (!folder.empty() && !fs::is_directory(folder)) {
      throw InputError(path + ": folder " + folder.string() + " not found");
    }
  } else if (!fs::is_regular_file(path)) {
    throw InputError(path + ": file not found");
  }
  std::unique_ptr<VideoReader> video = OpenCvGui().open_video(path, pattern);
  if (video == nullptr) {
    throw InputError(path +
                     ": cannot be opened as a video (a file FFmpeg reads, or an image pattern "
                     "such as frames/%06d.png)");
  }
  return video;
}

// The next frame `stride` on, or an empty image at the end.
cv::Mat NextFrame(VideoReader* video, int stride) {
  for (int i = 1; i < stride; ++i) {
    if (!video->Grab()) return {};
  }
  cv::Mat frame;
  if (!video->Read(&frame)) return {};
  return frame.clone();  // the reader may reuse its buffer
}

int RunVideo(const HomographyArgs& a) {
  const Configured c = Configure(a);
  const QuietOpenCv quiet;
  const std::unique_ptr<VideoReader> video = OpenVideo(a.video);
  const int stride = a.stride.value_or(1), max_pairs = a.max_pairs.value_or(0);
  cv::Mat first = NextFrame(video.get(), 1);
  if (first.empty()) throw InputError(a.video + ": no frame could be read");
  const CameraIntrinsics k = SizedIntrinsics(a.intrinsics, first, a.video + " frame 0");
  const double count = video->FrameCount();
  int total = count >= 1 ? static_cast<int>((count - 1) / stride) : 0;  // 0: unknown
  if (max_pairs > 0 && (total == 0 || total > max_pairs)) total = max_pairs;
  StagedFolder folder(a.out);
  fs::create_directories(fs::path(folder.Dir()) / "masks");
  fs::create_directories(fs::path(folder.Dir()) / "overlays");
  ProgressBar progress("homography " + a.video, total);
  std::vector<std::string> lines;
  int index = 0, failed = 0;
  while (max_pairs == 0 || static_cast<int>(lines.size()) < max_pairs) {
    const cv::Mat second = NextFrame(video.get(), stride);
    if (second.empty()) break;
    if (second.size() != first.size()) {
      throw InputError(a.video + ": frame " + std::to_string(index + stride) +
                       " differs in size from frame 0");
    }
    const Detection run = c.detector->RunPair(first, second, k);
    const MonoGroundResult& r = Result(run);
    Json report = c.Report(run);
    report["first"] = index;
    report["second"] = index + stride;
    lines.push_back(report.dump());
    failed += r.mono_status != MonoStatus::kOk;
    const std::string name = FrameFileName(index);
    WriteImageAtomic(MaskImage(r, first.size()), folder.Path("masks/" + name));
    if (a.overlays || lines.size() % kOverlayEvery == 1) {
      WriteImageAtomic(MonoOverlay(first, r, k, c.R1()), folder.Path("overlays/" + name));
    }
    progress.Update(static_cast<int>(lines.size()),
                    std::max(total, static_cast<int>(lines.size())));
    first = second;
    index += stride;
  }
  progress.Finish();
  if (lines.empty()) {
    throw InputError(a.video + ": fewer than " + std::to_string(stride + 1) +
                     " frames, no pair (--stride " + std::to_string(stride) + ")");
  }
  std::string jsonl;
  for (const std::string& line : lines) jsonl += line + "\n";
  WriteTextAtomic(jsonl, folder.Path("pairs.jsonl"));
  folder.Commit();
  std::cout << jsonl;
  std::cout.flush();
  if (failed > 0) {
    std::fprintf(stderr, "floorbench: %d of %zu pairs without a ground model (see status)\n",
                 failed, lines.size());
  }
  return 0;
}

void PrintSummary(const PairEvaluationSummary& s, const std::string& dataset,
                  const std::string& out) {
  const Json& m = s.metrics;
  const auto num = [&](const char* key) {
    return m[key].is_number() ? m[key].get<double>() : std::nan("");
  };
  std::printf("homography (%s) on %s: %d pairs, %d without a model\n", s.method.c_str(),
              dataset.c_str(), m["pairs"].get<int>(), m["failed_pairs"].get<int>());
  std::printf(
      "  precision %.4f  recall %.4f  F1 %.4f  virtual planes %.1f %%  mixed planes %.1f %%\n",
      num("precision"), num("recall"), num("f1"), 100 * num("virtual_plane_rate"),
      100 * num("mixed_plane_rate"));
  std::printf("  motion error median: yaw %.3f deg, forward %.4f h, right %.4f h\n",
              num("yaw_error_deg_median"), num("forward_error_median"), num("right_error_median"));
  std::printf("  mask IoU %.4f (coverage %.2f), %.1f ms a pair (median %.1f); report in %s\n",
              num("mask_iou"), num("mask_coverage"), num("ms_per_pair_mean"),
              num("ms_per_pair_median"), fs::absolute(out).string().c_str());
}

int RunDataset(const HomographyArgs& a) {
  PairEvaluationOptions o;
  o.dataset = a.dataset;
  o.r1 = a.r1;
  o.overrides = Overrides(a);
  o.stride = a.stride.value_or(1);
  o.max_pairs = a.max_pairs.value_or(0);
  ProgressBar progress("homography " + a.dataset, 0);
  o.progress = [&](int done, int total) { progress.Update(done, total); };
  const PairEvaluationSummary summary = EvaluatePairs(o);
  progress.Finish();
  WritePairEvaluation(summary, a.out);
  PrintSummary(summary, a.dataset, a.out);
  return 0;
}

int RunHomography(const HomographyArgs& a) {
  CheckArgs(a);
  if (!a.pair.empty()) return RunPair(a);
  if (!a.video.empty()) return RunVideo(a);
  return RunDataset(a);
}

}  // namespace

void AddHomographyCommand(CLI::App* app, CommandRunner* runner) {
  CLI::App* cmd = app->add_subcommand(
      "homography",
      "Monocular ground detection (Zhou & Li's normalized homography) on an image pair, a video "
      "or a rendered dataset scored against its truth");
  HomographyArgs& args = runner->Add(cmd, RunHomography);
  cmd->add_option("--pair", args.pair, "Two images A B (grey or colour, PNG or JPEG, one size)")
      ->expected(2);
  cmd->add_option("--video", args.video,
                  "A video file (what FFmpeg reads) or an image pattern such as frames/%06d.png "
                  "(numbered from 0 or 1)");
  cmd->add_option("--dataset", args.dataset,
                  "A dataset rendered with RGB truth: every pair scored into metrics.json");
  cmd->add_option("--intrinsics", args.intrinsics,
                  "The camera's intrinsics (OpenCV YAML/JSON: fx, fy, cx, cy, optional size)");
  cmd->add_option("--r1", args.r1,
                  "R1.json (floorbench calibrate-r1); with --dataset the default is the truth");
  cmd->add_option("--method", args.method,
                  "The search: 2pt (default), paper, unconstrained or usac (= --set "
                  "search.method=X)");
  cmd->add_option("--stride", args.stride, "Pairs (i, i + N), default 1 (--video, --dataset)");
  cmd->add_option("--max-pairs", args.max_pairs, "At most N pairs, 0 = all (--video, --dataset)");
  cmd->add_flag(
      "--overlays", args.overlays,
      "--video: an overlay for every pair (default: one in " + std::to_string(kOverlayEvery) + ")");
  AddSetOption(cmd, &args.set);
  cmd->add_option("--options", args.options,
                  "A report's options (result.json or metrics.json): repeat its run; "
                  "--method and --set change it further");
  cmd->add_option("--out", args.out, "Output folder (--pair, --video) or report folder (--dataset)")
      ->required();
}

}  // namespace floorbench::cli
