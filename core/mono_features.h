// Sparse features for the monocular detector: Harris corners spread over the image by a grid, and
// their correspondences in the next image by pyramidal Lucas-Kanade with a forward-backward check,
// or by ORB descriptor matching.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/fields.h"
#include "core/types.h"

namespace floorbench {

enum class FeatureMatcher { kLucasKanade, kOrb };

struct FeatureOptions {
  int max_corners = 500;       // over the whole image
  int grid_cols = 8;           // the image is split into grid_cols x grid_rows cells, each with
  int grid_rows = 6;           // its share of max_corners (grid bucketing)
  double quality = 0.01;       // least Harris response, relative to the cell's best
  double min_distance_px = 8;  // between two corners
  int block_size = 3;          // Harris window
  double harris_k = 0.04;
  FeatureMatcher matcher = FeatureMatcher::kLucasKanade;
  int lk_window_px = 9;   // Lucas-Kanade window side (15-21: steadier on noisy images)
  int lk_levels = 3;      // pyramid levels above the image
  int lk_iterations = 5;  // Lucas-Kanade iterations per level at most
  // Pyramid levels of the backward pass, capped at lk_levels. It starts at the corner, so fewer
  // levels still reach it, each a quarter of the pass cheaper, but they let more false tracks by.
  int lk_check_levels = 8;
  double max_fb_error_px = 0.5;  // forward-backward round trip, larger drops the track
  double orb_max_hamming = 64;   // ORB: a match's largest descriptor distance
  double orb_ratio = 0.8;        // ORB: Lowe's ratio test
  // CheckFields, and max_corners >= grid_cols x grid_rows: every cell a share of one at least.
  void Check() const;
};

template <typename V>
void Fields(V& v, FeatureOptions& o) {
  v.Int("max_corners", o.max_corners, Between(4, 100000), "Harris corners per image");
  v.Int("grid_cols", o.grid_cols, Between(1, 64), "grid bucketing: cells across");
  v.Int("grid_rows", o.grid_rows, Between(1, 64), "grid bucketing: cells down");
  v.Num("quality", o.quality, OpenBetween(0, 1), "Harris response relative to the cell's best");
  v.Num("min_distance_px", o.min_distance_px, AtLeast(0), "px between two corners");
  v.Int("block_size", o.block_size, Between(2, 31), "Harris window, px");
  v.Num("harris_k", o.harris_k, OpenBetween(0, 0.25), "Harris k");
  v.Enum("matcher", o.matcher,
         {{"lk", FeatureMatcher::kLucasKanade}, {"orb", FeatureMatcher::kOrb}},
         "correspondences: pyramidal Lucas-Kanade or ORB descriptor matching");
  v.Int("lk_window_px", o.lk_window_px, Between(5, 101), "Lucas-Kanade window side, px");
  v.Int("lk_levels", o.lk_levels, Between(0, 8), "Lucas-Kanade pyramid levels");
  v.Int("lk_iterations", o.lk_iterations, Between(1, 100), "Lucas-Kanade iterations per level");
  v.Int("lk_check_levels", o.lk_check_levels, Between(0, 8),
        "pyramid levels of the backward pass (capped at lk_levels)");
  v.Num("max_fb_error_px", o.max_fb_error_px, Above(0), "forward-backward check, px");
  v.Num("orb_max_hamming", o.orb_max_hamming, Between(1, 256), "ORB: largest descriptor distance");
  v.Num("orb_ratio", o.orb_ratio, AboveUpTo(0, 1), "ORB: ratio test");
}

// One correspondence: a corner in image 1 and where it is in image 2, in pixels.
struct FeatureTrack {
  cv::Point2f first, second;
};

struct FeatureSummary {
  Status status = Status::kOk;  // kTooFewPoints when no corner or no track survives
  std::string message;
  int features = 0;  // corners found in image 1
  std::vector<FeatureTrack> tracks;
  double features_ms = 0, tracking_ms = 0;
};

// An 8-bit grey copy (or view, for 8-bit grey) of a grey, BGR or BGRA, 8- or 16-bit image; 16 bits
// are scaled by 1/257, so 65535 becomes 255. Throws InputError for an empty image or another type.
cv::Mat1b ToGrey(const cv::Mat& image);

// Grid-bucketed Harris corners of a grey image, at most options.max_corners. Each cell offers the
// local maxima (3 x 3) of the Harris response that reach `quality` times the cell's best (its
// strongest 4 x share of them); they are taken strongest first over the whole image, each cell up
// to its share (max_corners / cells, the remainder to the first cells; a cell with fewer corners
// leaves its share unused), min_distance_px apart across cells too. Corners within
// max(6, block_size / 2 + 2) px of the edge are not taken. A small image gets a coarser grid, so
// that cells are at least 16 px wide and high (one cell at least); an image without room for one
// yields none. Sub-pixel positions: cv::cornerSubPix (7 x 7 window) where it stays within 1 px of
// the Harris maximum, as at true corners; elsewhere (blob-like texture, where it wanders off) the
// peak of the parabolas through the response.
// Thread-safe: each calling thread keeps its scratch images (about 4 MB at 640 x 480).
std::vector<cv::Point2f> DetectCorners(const cv::Mat1b& grey, const FeatureOptions& options);

// Corners of `first` and their correspondences in `second` (same size, else InputError).
// Lucas-Kanade: a track survives when both directions converge, the round trip returns within
// max_fb_error_px and the point lies inside image 2. Its corners skip cv::cornerSubPix (they keep
// the response peaks): Lucas-Kanade follows any point to sub-pixel accuracy. ORB: descriptors at
// the corners of both images, oriented by their intensity centroid, and the mutual best matches
// that pass the ratio test and orb_max_hamming. features_ms times the corners of image 1,
// tracking_ms everything after (for ORB, the corners of image 2 too). Thread-safe like
// DetectCorners; Lucas-Kanade keeps its two pyramids too (about 5 MB).
FeatureSummary TrackFeatures(const cv::Mat1b& first, const cv::Mat1b& second,
                             const FeatureOptions& options);

}  // namespace floorbench
