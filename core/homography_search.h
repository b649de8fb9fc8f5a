// The search for the ground's homography among feature tracks of an image pair:
//   paper          Zhou & Li §4.2 as written: a random feature and its four nearest non-collinear
//                  neighbours give Ĥ; fitted to eq. 9; inliers re-estimate and re-fit until the
//                  set stops growing; the model with most inliers wins.
//   2pt            eq. 9's 2-point minimal solver in an adaptive RANSAC with local optimisation,
//                  then a robust (Huber) refinement of (θ, x0/d, z0/d) with Ceres over the
//                  symmetric transfer error.
//   unconstrained  the dominant homography, cv::findHomography with RANSAC;
//   usac           the same with USAC MAGSAC++: the baselines that fall for virtual planes.
// All but the baselines only consider points below the horizon and models with translation.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/camera.h"
#include "core/fields.h"
#include "core/ground_homography.h"
#include "core/mono_features.h"

namespace floorbench {

enum class HomographyMethod { kPaper, kTwoPoint, kUnconstrained, kUsac };
std::string_view HomographyMethodName(HomographyMethod method);  // paper, 2pt, unconstrained, usac

// Expected outcomes of the monocular detector, each with its own message.
enum class MonoStatus {
  kOk,
  kTooFewFeatures,     // image 1 has too few corners (untextured, dark, tiny)
  kTooFewTracks,       // too few correspondences survive tracking
  kNoGroundInView,     // R1 puts the whole image above the horizon
  kNearHorizon,        // too few tracks below the horizon to carry the translation
  kNoMotion,           // the images barely differ: nothing moved
  kPureRotation,       // rotation without translation: floor and obstacles move alike
  kDegenerateSamples,  // every sample was collinear or coincident
  kNoGroundFound,      // no model with enough inliers
};
std::string_view MonoStatusName(MonoStatus status);  // "ok", "too_few_tracks", ...

struct HomographySearchOptions {
  HomographyMethod method = HomographyMethod::kTwoPoint;
  double inlier_px = 1.5;     // symmetric transfer error of an inlier
  double confidence = 0.99;   // adaptive stopping of the RANSAC searches
  int max_iterations = 2000;  // samples at most
  std::uint32_t seed = 1;
  int min_tracks = 12;       // fewer tracks: too_few_tracks
  int min_inliers = 10;      // a ground model needs this many
  double min_flow_px = 0.5;  // median track length below this: no_motion
  // Below this |t|/d a model is no motion to tell ground by; the translation gate.
  double min_translation = 0.02;
  // Baselines: this share of tracks fitting a rotation alone means pure_rotation. The constrained
  // searches say pure_rotation when the rotation alone explains as many floor tracks as the winner.
  double rotation_share = 0.8;
  double horizon_margin = 0.02;  // level-ray v below which a point is not sampled nor ground
  // paper
  double max_form_deviation = 0.15;  // how far a homography may be from eq. 9 and still fit
  int max_refits = 20;               // re-estimate/re-fit rounds per sample
  // 2pt
  int lo_iterations = 4;  // local optimisation: least-squares re-fits on a new best's inliers
  bool refine = true;     // Ceres refinement of the winner
  double huber_px = 1.0;  // the refinement's robust loss scale
  int refine_iterations = 10;
  void Check() const;
};

template <typename V>
void Fields(V& v, HomographySearchOptions& o) {
  v.Enum(
      "method", o.method,
      {{"2pt", HomographyMethod::kTwoPoint},
       {"paper", HomographyMethod::kPaper},
       {"unconstrained", HomographyMethod::kUnconstrained},
       {"usac", HomographyMethod::kUsac}},
      "search: 2-point constrained RANSAC, the paper's, or the unconstrained dominant homography");
  v.Num("inlier_px", o.inlier_px, Above(0), "symmetric transfer error of an inlier, px");
  v.Num("confidence", o.confidence, OpenBetween(0, 1), "RANSAC confidence");
  v.Int("max_iterations", o.max_iterations, Between(1, 1000000), "samples at most");
  v.Seed("seed", o.seed, "random seed of the sampling");
  v.Int("min_tracks", o.min_tracks, Between(4, 100000), "fewer tracks: too_few_tracks");
  v.Int("min_inliers", o.min_inliers, Between(2, 100000), "inliers a ground model needs");
  v.Num("min_flow_px", o.min_flow_px, AtLeast(0), "median track length below which: no_motion");
  v.Num("min_translation", o.min_translation, AtLeast(0),
        "translation gate: |t|/d below which a model cannot tell ground");
  v.Num("rotation_share", o.rotation_share, AboveUpTo(0, 1),
        "baselines: share of tracks fitting a rotation alone that means pure_rotation");
  v.Num("horizon_margin", o.horizon_margin, AtLeast(0),
        "level-ray v below which a point is neither sampled nor ground");
  v.Num("max_form_deviation", o.max_form_deviation, Above(0),
        "paper: largest distance of a homography from eq. 9's form");
  v.Int("max_refits", o.max_refits, Between(1, 1000), "paper: re-fit rounds per sample");
  v.Int("lo_iterations", o.lo_iterations, Between(0, 100), "2pt: local optimisation rounds");
  v.Bool("refine", o.refine, "2pt: Ceres refinement of the winner");
  v.Num("huber_px", o.huber_px, Above(0), "2pt: robust loss scale, px");
  v.Int("refine_iterations", o.refine_iterations, Between(1, 1000), "2pt: Ceres iterations");
}

struct HomographySearchResult {
  MonoStatus status = MonoStatus::kOk;
  std::string message;
  HomographyMethod method = HomographyMethod::kTwoPoint;
  // The winner in eq. 9's terms; for the baselines the nearest eq. 9 motion of their homography.
  GroundMotion motion;
  Eigen::Matrix3d homography = Eigen::Matrix3d::Identity();  // pixel, image 1 -> image 2
  double form_deviation = 0;  // the winner's distance from eq. 9 (0 for 2pt)
  std::vector<char> inlier;   // per track: 1 = on the winning model (ground)
  int inliers = 0;
  int iterations = 0;     // samples drawn (the baselines: RANSAC's count for their inlier ratio)
  int below_horizon = 0;  // tracks that could be ground
  double milliseconds = 0;
  bool ok() const { return status == MonoStatus::kOk; }
};

HomographySearchResult SearchGroundHomography(const std::vector<FeatureTrack>& tracks,
                                              const CameraIntrinsics& k, const LevelRotation& r1,
                                              const HomographySearchOptions& options);

// Samples a RANSAC needs to draw one all-inlier sample of `sample_size` with `confidence`, at this
// outlier ratio: log(1 - confidence) / log(1 - (1 - outliers)^sample_size), rounded up.
int RansacIterations(double outlier_ratio, int sample_size, double confidence);

}  // namespace floorbench
