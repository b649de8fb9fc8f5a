// The monocular detector's cost per 640x480 pair with about 500 features, stage by stage
// (corners, tracking, search, dense mask) and whole, for each search, on one core; and the samples
// each search draws at 30 % and 60 % outliers (counter "iterations").
#include <benchmark/benchmark.h>

#include <algorithm>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "core/mono_detector.h"
#include "tests/bench/bench_common.h"

namespace floorbench {
namespace {

constexpr double kHeight = 0.6, kPitch = 25;
const CameraIntrinsics kK = [] {
  CameraIntrinsics k;
  k.fx = k.fy = 525;
  return k;
}();

Eigen::Isometry3d Pose(double x, double z, double yaw_deg) {
  CameraPose pose = CameraPose::FromRig(kHeight, kPitch, 0);
  pose.x_m = x;
  pose.z_m = z;
  pose.yaw_deg = yaw_deg;
  return pose.WorldFromCamera();
}

const Eigen::Isometry3d kFirst = Pose(0, 0, 0), kSecond = Pose(-0.005, 0.03, 1.0);

// Random grey rectangles: corners everywhere, like a tiled and cluttered floor.
cv::Mat1b Texture(unsigned seed) {
  cv::Mat1b image(kK.height, kK.width, static_cast<std::uint8_t>(128));
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> x(0, kK.width), y(0, kK.height), side(6, 40), grey(20, 235);
  for (int i = 0; i < 2500; ++i) {
    cv::rectangle(image, cv::Rect(x(rng), y(rng), side(rng), side(rng)), grey(rng), cv::FILLED);
  }
  cv::GaussianBlur(image, image, cv::Size(3, 3), 0.8);
  return image;
}

cv::Mat ToCv(const Eigen::Matrix3d& h) {
  cv::Mat m(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m.at<double>(r, c) = h(r, c);
  }
  return m;
}

// Image 2: the floor moved by its homography, the upper third a wall 2.5 m ahead (its own).
struct Pair {
  cv::Mat1b first, second;
  LevelRotation r1 = LevelRotation::FromAngles(kPitch, 0, kHeight);
};

const Pair& ThePair() {
  static const Pair pair = [] {
    Pair p;
    p.first = Texture(1);
    const Eigen::Matrix3d floor = TruePair(kFirst, kSecond, 0, kK).homography;
    const Eigen::Matrix3d k = kK.Matrix();
    const Eigen::Isometry3d second_from_first = kSecond.inverse() * kFirst;
    const Eigen::Vector3d n = kFirst.linear().transpose() * Eigen::Vector3d(0, 0, 1);
    const double distance = 2.5;
    const Eigen::Matrix3d wall =
        k *
        (second_from_first.linear() + second_from_first.translation() * n.transpose() / distance) *
        k.inverse();
    cv::Mat1b on_floor, on_wall;
    cv::warpPerspective(p.first, on_floor, ToCv(floor), p.first.size(), cv::INTER_LINEAR,
                        cv::BORDER_REFLECT);
    cv::warpPerspective(p.first, on_wall, ToCv(wall), p.first.size(), cv::INTER_LINEAR,
                        cv::BORDER_REFLECT);
    p.second = on_floor.clone();
    on_wall.rowRange(0, kK.height / 3).copyTo(p.second.rowRange(0, kK.height / 3));
    return p;
  }();
  return pair;
}

MonoDetectorOptions Options(HomographyMethod method, bool mask) {
  MonoDetectorOptions o;
  o.search.method = method;
  o.dense_mask = mask;
  return o;
}

void BM_Corners(benchmark::State& state) {
  const Pair& p = ThePair();
  const FeatureOptions o;
  std::size_t n = 0;
  for (auto _ : state) n = DetectCorners(p.first, o).size();
  state.counters["corners"] = static_cast<double>(n);
}

void BM_CornersAndTracks(benchmark::State& state) {
  const Pair& p = ThePair();
  FeatureOptions o;
  o.matcher = state.range(0) == 0 ? FeatureMatcher::kLucasKanade : FeatureMatcher::kOrb;
  std::size_t n = 0;
  for (auto _ : state) n = TrackFeatures(p.first, p.second, o).tracks.size();
  state.SetLabel(state.range(0) == 0 ? "lk" : "orb");
  state.counters["tracks"] = static_cast<double>(n);
}

void BM_Search(benchmark::State& state) {
  const Pair& p = ThePair();
  const std::vector<FeatureTrack> tracks = TrackFeatures(p.first, p.second, {}).tracks;
  HomographySearchOptions o;
  o.method = static_cast<HomographyMethod>(state.range(0));
  HomographySearchResult r;
  for (auto _ : state) r = SearchGroundHomography(tracks, kK, p.r1, o);
  state.SetLabel(std::string(HomographyMethodName(o.method)) + " " +
                 std::string(MonoStatusName(r.status)));
  state.counters["iterations"] = r.iterations;
  state.counters["inliers"] = r.inliers;
}

void BM_Mask(benchmark::State& state) {
  const Pair& p = ThePair();
  const Eigen::Matrix3d floor = TruePair(kFirst, kSecond, 0, kK).homography;
  const GroundMaskOptions o;
  const cv::Mat1b below = BelowHorizonMask(kK, p.r1, kK.width, kK.height, o.horizon_margin);
  for (auto _ : state)
    benchmark::DoNotOptimize(ComputeGroundMask(p.first, p.second, floor, below, o));
}

// The whole pair, without (range 1 = 0) and with the dense mask.
void TimePipeline(benchmark::State& state, const MonoDetectorOptions& o, const std::string& label) {
  const Pair& p = ThePair();
  MonoGroundResult r;
  for (auto _ : state) r = DetectGroundMono(p.first, p.second, kK, p.r1, o);
  state.SetLabel(label + " " + std::string(MonoStatusName(r.mono_status)));
  state.counters["tracks"] = static_cast<double>(r.tracks.size());
  state.counters["inliers"] = r.search.inliers;
  state.counters["features_ms"] = r.features_ms;
  state.counters["tracking_ms"] = r.tracking_ms;
  state.counters["search_ms"] = r.search_ms;
}

void BM_Pipeline(benchmark::State& state) {
  const auto method = static_cast<HomographyMethod>(state.range(0));
  TimePipeline(state, Options(method, state.range(1) != 0),
               std::string(HomographyMethodName(method)) + (state.range(1) ? " +mask" : ""));
}

// The 2-point pipeline with the backward pass of the tracks' check on the image alone.
void BM_PipelineImageLevelCheck(benchmark::State& state) {
  MonoDetectorOptions o = Options(HomographyMethod::kTwoPoint, false);
  o.features.lk_check_levels = 0;
  TimePipeline(state, o, "2pt, lk_check_levels=0");
}

// Synthetic tracks (no images): floor points and a share of clutter off every plane.
std::vector<FeatureTrack> SyntheticTracks(double outlier_share, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 0.3);
  std::uniform_real_distribution<double> x(-1.5, 1.5), z(1.0, 4.0), y(0.15, 1.0), u(0, 1);
  const Eigen::Isometry3d first = kFirst, second = Pose(-0.02, 0.12, 2.0);
  std::vector<FeatureTrack> tracks;
  while (static_cast<int>(tracks.size()) < n) {
    const bool outlier = u(rng) < outlier_share;
    const Eigen::Vector3d p(x(rng), outlier ? y(rng) : 0.0, z(rng));
    const Eigen::Vector3d a = first.inverse() * p, b = second.inverse() * p;
    if (a.z() < 0.2 || b.z() < 0.2) continue;
    const Eigen::Vector2d x1 = kK.Project(a), x2 = kK.Project(b);
    if (x1.x() < 0 || x1.y() < 0 || x1.x() >= kK.width || x1.y() >= kK.height) continue;
    tracks.push_back({cv::Point2f(x1.x() + noise(rng), x1.y() + noise(rng)),
                      cv::Point2f(x2.x() + noise(rng), x2.y() + noise(rng))});
  }
  return tracks;
}

void BM_SearchAtOutliers(benchmark::State& state) {
  const double share = state.range(1) / 100.0;
  const std::vector<FeatureTrack> tracks = SyntheticTracks(share, 500, 7);
  HomographySearchOptions o;
  o.method = static_cast<HomographyMethod>(state.range(0));
  const LevelRotation r1 = LevelRotation::FromAngles(kPitch, 0, kHeight);
  HomographySearchResult r;
  for (auto _ : state) r = SearchGroundHomography(tracks, kK, r1, o);
  state.SetLabel(std::string(HomographyMethodName(o.method)) + " " +
                 std::to_string(state.range(1)) + "% outliers");
  state.counters["iterations"] = r.iterations;
  state.counters["inliers"] = r.inliers;
}

constexpr int kPaper = static_cast<int>(HomographyMethod::kPaper);
constexpr int kTwoPoint = static_cast<int>(HomographyMethod::kTwoPoint);
constexpr int kUnconstrained = static_cast<int>(HomographyMethod::kUnconstrained);
constexpr int kUsac = static_cast<int>(HomographyMethod::kUsac);

BENCHMARK(BM_Corners)->Apply(bench::Configure);
BENCHMARK(BM_CornersAndTracks)->Arg(0)->Arg(1)->Apply(bench::Configure);
BENCHMARK(BM_Search)
    ->Arg(kTwoPoint)
    ->Arg(kPaper)
    ->Arg(kUnconstrained)
    ->Arg(kUsac)
    ->Apply(bench::Configure);
BENCHMARK(BM_Mask)->Apply(bench::Configure);
BENCHMARK(BM_Pipeline)
    ->ArgsProduct({{kTwoPoint, kPaper, kUnconstrained, kUsac}, {0, 1}})
    ->Apply(bench::Configure);
BENCHMARK(BM_PipelineImageLevelCheck)->Apply(bench::Configure);
BENCHMARK(BM_SearchAtOutliers)
    ->ArgsProduct({{kTwoPoint, kPaper, kUnconstrained, kUsac}, {30, 60}})
    ->Apply(bench::Configure);

}  // namespace
}  // namespace floorbench

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core, as the targets are stated
  return floorbench::bench::Main(argc, argv);
}
