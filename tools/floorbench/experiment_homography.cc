#include "tools/floorbench/experiment_homography.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "core/camera.h"
#include "core/depth_io.h"
#include "core/image_io.h"
#include "core/mono_detector.h"
#include "core/r1_calibration.h"
#include "core/sequence.h"
#include "tools/floorbench/detector_flags.h"
#include "tools/floorbench/detectors/homography.h"
#include "tools/floorbench/detectors/overrides.h"
#include "tools/floorbench/evaluate_pairs.h"
#include "tools/floorbench/mono_overlay.h"
#include "tools/floorbench/progress.h"
#include "tools/floorbench/recipes.h"

namespace floorbench::cli {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

const std::vector<std::string> kRecipes = {"mono_drive", "mono_turns", "mono_virtual_plane"};
const std::vector<std::string> kSearches = {"2pt", "paper", "unconstrained", "usac"};
constexpr char kBoardRecipe[] = "mono_checkerboard";

// R1 as a user makes it: calibrate-r1 on the checkerboard recipe's image, written to OUT/R1.json.
Json CalibrateFromBoard(const fs::path& board, const fs::path& out) {
  const std::string image_path = (board / "rgb" / FrameFileName(0)).string();
  const cv::Mat image = ReadImage(image_path);
  const CameraIntrinsics k = ReadIntrinsics((board / "rgb_intrinsics.yaml").string());
  const R1Calibration c = CalibrateR1(image, BoardSpec{}, k);
  if (c.status != Status::kOk)
    throw InputError(image_path + ": R1 calibration failed: " + c.message);
  WriteR1(c.r1, (out / "R1.json").string());
  const Sequence sequence = ReadSequence((board / "sequence.json").string());
  const LevelRotation truth =
      LevelRotationOfPose(*sequence.frames.at(0).world_from_rgb, sequence.floor_y);
  return {{"pitch_deg", c.r1.PitchDeg()},
          {"roll_deg", c.r1.RollDeg()},
          {"height_m", *c.r1.height_m},
          {"true_pitch_deg", truth.PitchDeg()},
          {"true_roll_deg", truth.RollDeg()},
          {"true_height_m", *truth.height_m},
          {"reprojection_rms_px", c.reprojection_rms_px}};
}

// The pair to draw: the one where the unconstrained search strays furthest (Fig. 3 d-f), or the
// middle pair when it never does.
int PairToDraw(const PairEvaluationSummary& unconstrained) {
  int best = static_cast<int>(unconstrained.rows.size() / 2);
  double worst = -1;
  for (std::size_t i = 0; i < unconstrained.rows.size(); ++i) {
    const PairScore& s = unconstrained.rows[i].score;
    if (!s.ok || !s.virtual_plane) continue;
    const double error = s.yaw_error_deg + 10 * std::hypot(s.forward_error, s.right_error);
    if (error > worst) {
      worst = error;
      best = static_cast<int>(i);
    }
  }
  return best;
}

// Fig. 3: the chosen pair with each search's features (green ground, red not) and mask.
void DrawOverlays(const fs::path& dataset, const PairRow& row, const std::string& r1_path,
                  const std::vector<detectors::Override>& base, const fs::path& out) {
  const cv::Mat first = ReadColourImage((dataset / "rgb" / FrameFileName(row.first)).string());
  const cv::Mat second = ReadColourImage((dataset / "rgb" / FrameFileName(row.second)).string());
  const CameraIntrinsics k = ReadIntrinsics((dataset / "rgb_intrinsics.yaml").string());
  const detectors::DetectorInfo& info =
      detectors::FindDetector("homography", detectors::InputKind::kImagePair);
  const Sequence sequence = ReadSequence((dataset / "sequence.json").string());
  const detectors::Calibration r1 =
      r1_path.empty() ? detectors::HomographyCalibration(
                            LevelRotationOfPose(*sequence.frames.at(row.first).world_from_rgb,
                                                sequence.floor_y),
                            "truth")
                      : info.calibration->read(r1_path);
  const LevelRotation& level = std::any_cast<const LevelRotation&>(r1.data);
  PairGroundTruth truth;
  truth.labels = ReadLabels((dataset / "rgb_labels" / FrameFileName(row.first)).string());
  truth.depth = ReadDepth((dataset / "rgb_depth_gt" / FrameFileName(row.first, "exr")).string());
  truth.world_from_camera1 = *sequence.frames.at(row.first).world_from_rgb;
  truth.world_from_camera2 = *sequence.frames.at(row.second).world_from_rgb;
  truth.floor_y = sequence.floor_y;
  truth.k = k;
  const MonoScoringOptions scoring;
  std::vector<cv::Mat> tiles;
  for (const std::string& search : kSearches) {
    std::vector<detectors::Override> overrides = base;
    overrides.push_back({"search.method", search, "experiment"});
    const auto options = detectors::ConfiguredOptions(info, overrides);
    const auto detector = info.build(*options, &r1);
    const detectors::Detection d = detector->RunPair(first, second, k);
    const MonoGroundResult& result = *d.As<MonoGroundResult>();
    cv::Mat3b tile =
        MonoTruthOverlay(first, result, k, level, ClassifyFeatures(result, truth, scoring));
    cv::putText(tile, search, {10, tile.rows - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.8,
                cv::Scalar(255, 255, 255), 2);
    tiles.push_back(tile);
  }
  cv::Mat top, bottom, montage;
  cv::hconcat(tiles[0], tiles[1], top);
  cv::hconcat(tiles[2], tiles[3], bottom);
  cv::vconcat(top, bottom, montage);
  WriteImageAtomic(montage, out.string());
}

// The board's R1 serves a recipe whose robot carries the camera as in the board recipe; one with
// another rig gets its own R1 from the truth (a perfect calibration), said in the report.
std::string R1For(const fs::path& dataset, const fs::path& board, const std::string& r1_path) {
  const SequenceRig a = ReadSequence((dataset / "sequence.json").string()).shots.at(0).rig;
  const SequenceRig b = ReadSequence((board / "sequence.json").string()).shots.at(0).rig;
  const bool same = a.height_m == b.height_m && a.pitch_deg == b.pitch_deg &&
                    a.roll_deg == b.roll_deg && a.yaw_offset_deg == b.yaw_offset_deg;
  return same ? r1_path : "";
}

}  // namespace

int RunHomographyExperiment(const HomographyExperimentArgs& args) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  const fs::path out(args.out);
  if (fs::exists(out) && !fs::is_directory(out)) throw InputError(args.out + ": not a folder");
  if (fs::exists(out) && !fs::is_empty(out) && !fs::is_regular_file(out / "experiment.json")) {
    throw InputError(args.out + ": exists and holds something else (choose a new folder)");
  }
  const std::vector<detectors::Override> base = MethodOverrides(args.set, "homography");
  const detectors::DetectorInfo& info =
      detectors::FindDetector("homography", detectors::InputKind::kImagePair);
  detectors::ConfiguredOptions(info, base);  // every override checked before anything renders
  const fs::path data = args.data.empty() ? out / "data" : fs::path(args.data);
  fs::create_directories(out / "eval");
  WriteTextAtomic(Json{{"experiment", "homography"}, {"complete", false}}.dump(2) + "\n",
                  (out / "experiment.json").string());
  const auto start = std::chrono::steady_clock::now();
  for (const std::string& name : kRecipes) {
    MakeRecipeIfMissing({name, (data / name).string(), args.scenes, args.frames, 1.0, true});
  }
  MakeRecipeIfMissing({kBoardRecipe, (data / kBoardRecipe).string(), args.scenes, 0, 1.0, true});
  const Json r1 = CalibrateFromBoard(data / kBoardRecipe, out);
  std::printf("R1 from %s: pitch %.3f deg, roll %.3f deg, height %.4f m\n", kBoardRecipe,
              r1["pitch_deg"].get<double>(), r1["roll_deg"].get<double>(),
              r1["height_m"].get<double>());
  const std::string r1_path = (out / "R1.json").string();
  Json runs = Json::array();
  for (const std::string& name : kRecipes) {
    std::optional<PairEvaluationSummary> unconstrained;
    const std::string r1_used = R1For(data / name, data / kBoardRecipe, r1_path);
    for (const std::string& search : kSearches) {
      PairEvaluationOptions o;
      o.dataset = (data / name).string();
      o.r1 = r1_used;
      o.stride = args.stride;
      o.overrides = base;
      o.overrides.push_back({"search.method", search, "experiment"});
      std::optional<ProgressBar> bar;
      o.progress = [&](int done, int total) {
        if (!bar) bar.emplace(name + " " + search, total);
        bar->Update(done);
      };
      PairEvaluationSummary e = EvaluatePairs(o);
      if (bar) bar->Finish();
      const std::string run = name + "_" + search;
      WritePairEvaluation(e, (out / "eval" / run).string());
      const Json& m = e.metrics;
      std::printf("%-20s %-13s precision %.3f recall %.3f virtual-plane rate %.3f\n", name.c_str(),
                  search.c_str(), m.value("precision", 0.0), m.value("recall", 0.0),
                  m.value("virtual_plane_rate", 0.0));
      runs.push_back({{"recipe", name},
                      {"search", search},
                      {"r1", r1_used.empty() ? "truth" : "R1.json"},
                      {"report", "eval/" + run}});
      if (search == "unconstrained") unconstrained = std::move(e);
    }
    if (unconstrained && !unconstrained->rows.empty()) {
      const PairRow& row = unconstrained->rows[PairToDraw(*unconstrained)];
      DrawOverlays(data / name, row, r1_used, base, out / ("fig3_" + name + "_overlays.jpg"));
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Json experiment = {{"experiment", "homography"},
                           {"complete", true},
                           {"data", fs::absolute(data).string()},
                           {"frames_cap", args.frames},
                           {"stride", args.stride},
                           {"seconds", seconds},
                           {"r1", r1},
                           {"runs", runs}};
  WriteTextAtomic(experiment.dump(2) + "\n", (out / "experiment.json").string());
  const std::string script = std::string(FLOORBENCH_TOOLS_DIR) + "/report_homography.py";
  const std::string command = Python() + " " + Quoted(script) + " " + Quoted(out.string());
  if (std::system(command.c_str()) != 0) {
    throw InputError(out.string() + ": the evaluation is done, but drawing the report failed (" +
                     command + "; needs python3-matplotlib)");
  }
  std::printf("experiment homography: %.0f s; report in %s\n", seconds,
              fs::absolute(out / "report.md").string().c_str());
  return 0;
}

}  // namespace floorbench::cli
