#include "core/mono_features.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace floorbench {
namespace {

using Clock = std::chrono::steady_clock;

// Cells narrower than this hold too few Harris maxima to be worth a share of the corners.
constexpr int kMinCellPx = 16;
// cornerSubPix's half window: 7 x 7 pixels. Larger windows gain nothing on a true corner and
// cost more on texture, where refinement runs all its iterations.
constexpr int kSubPixHalfWindowPx = 3;
// Corners this close to the edge have windows (Harris, refinement, tracking) cut by the border.
constexpr int kBorderPx = 6;
static_assert(kBorderPx > kSubPixHalfWindowPx);
// A cell's strongest maxima considered, per corner of its share.
constexpr size_t kCandidatesPerShare = 4;
// How far cornerSubPix may move a corner from its Harris maximum, px.
constexpr float kMaxSubPixMove = 1.0f;
// ORB's oriented BRIEF pattern covers a 31 x 31 patch; its angle comes from the patch's centroid.
constexpr int kOrbPatch = 31;

// The corners accepted so far in buckets of side min_distance / sqrt(2), at least 1 px: a bucket
// holds one corner at most (candidates are whole pixels), and a new one checks the 5 x 5 buckets
// around its own. The buckets live in `storage`, reused from call to call.
class SpacingGrid {
 public:
  SpacingGrid(cv::Size size, double min_distance, std::vector<cv::Point2f>* storage)
      : min_distance2_(min_distance * min_distance),
        bucket_(std::max(1.0, min_distance / std::sqrt(2.0))),
        reach_(static_cast<int>(std::ceil(min_distance / bucket_))),
        cols_(static_cast<int>(size.width / bucket_) + 1),
        rows_(static_cast<int>(size.height / bucket_) + 1),
        corner_(*storage) {
    corner_.assign(cols_ * rows_, kEmpty);
  }

  bool TryAdd(const cv::Point2f& p) {
    const int bx = static_cast<int>(p.x / bucket_), by = static_cast<int>(p.y / bucket_);
    for (int y = std::max(0, by - reach_); y <= std::min(rows_ - 1, by + reach_); ++y) {
      for (int x = std::max(0, bx - reach_); x <= std::min(cols_ - 1, bx + reach_); ++x) {
        const cv::Point2f d = p - corner_[y * cols_ + x];  // far from an empty bucket's
        if (d.dot(d) < min_distance2_) return false;
      }
    }
    corner_[by * cols_ + bx] = p;
    return true;
  }

 private:
  static constexpr float kFar = -1e6f;
  inline static const cv::Point2f kEmpty{kFar, kFar};
  double min_distance2_, bucket_;
  int reach_, cols_, rows_;
  std::vector<cv::Point2f>& corner_;
};

struct Candidate {
  float response;
  int cell;
  cv::Point2f point;
};

// Images reused by every call on a thread. Fresh pages cost a fault each, and this machine's
// faults are dear: cv::cornerHarris's own 7 MB of buffers at 640 x 480 made it ten times slower in
// a loop than the arithmetic.
struct HarrisScratch {
  cv::Mat1s dx, dy;
  cv::Mat1f response, dilated;
  // dx², dx dy, dy² of the window's rows (a ring of block_size rows each), their column sums
  // padded by the window, and the window sums of one row.
  std::vector<std::int32_t> products[3], column[3], window[3];
  std::vector<Candidate> candidates;
  std::vector<int> columns;  // of a row's candidates
  std::vector<cv::Point2f> spacing;
};

HarrisScratch& Scratch() {
  static thread_local HarrisScratch scratch;
  return scratch;
}

// One row's dx², dx dy, dy² replace a ring slot's (zero at first), the column sums change by the
// difference. Restrict parameters, not locals: GCC vectorises only with those.
void RollRow(const short* __restrict gx, const short* __restrict gy, int cols,
             std::int32_t* __restrict xx, std::int32_t* __restrict xy, std::int32_t* __restrict yy,
             std::int32_t* __restrict sum_xx, std::int32_t* __restrict sum_xy,
             std::int32_t* __restrict sum_yy) {
  for (int x = 0; x < cols; ++x) {
    const std::int32_t u = gx[x], v = gy[x];
    const std::int32_t uu = u * u, uv = u * v, vv = v * v;
    sum_xx[x] += uu - xx[x];
    sum_xy[x] += uv - xy[x];
    sum_yy[x] += vv - yy[x];
    xx[x] = uu;
    xy[x] = uv;
    yy[x] = vv;
  }
}

// sum[x] = padded[x] + ... + padded[x + block - 1].
void WindowSums(const std::int32_t* __restrict padded, int cols, int block,
                std::int32_t* __restrict sum) {
  std::copy(padded, padded + cols, sum);
  for (int j = 1; j < block; ++j) {
    for (int x = 0; x < cols; ++x) sum[x] += padded[x + j];
  }
}

// The Harris response det(M) - k trace(M)² of the structure tensor M summed over block_size²
// pixels, from 3 x 3 Sobel derivatives: what cv::cornerHarris computes (up to a constant scale,
// borders reflected alike). The sums are of whole numbers, so they are kept in integers and rolled
// from row to row exactly (|dx| <= 1020, so 31² of them fit in 32 bits); the buffers are kept.
void HarrisResponse(const cv::Mat1b& grey, const FeatureOptions& o, HarrisScratch* s) {
  cv::Sobel(grey, s->dx, CV_16S, 1, 0, 3);
  cv::Sobel(grey, s->dy, CV_16S, 0, 1, 3);
  s->response.create(grey.size());
  const int cols = grey.cols, rows = grey.rows, block = o.block_size, before = block / 2;
  for (int i = 0; i < 3; ++i) {
    s->products[i].assign(static_cast<size_t>(block) * cols, 0);
    s->column[i].assign(cols + block - 1, 0);
    s->window[i].resize(cols);
  }
  std::int32_t* const column[3] = {s->column[0].data() + before, s->column[1].data() + before,
                                   s->column[2].data() + before};
  // Window row j (reflected into the image) lives in ring slot j mod block.
  auto roll = [&](int j) {
    const int offset = ((j % block + block) % block) * cols;
    const int row = cv::borderInterpolate(j, rows, cv::BORDER_REFLECT_101);
    RollRow(s->dx[row], s->dy[row], cols, s->products[0].data() + offset,
            s->products[1].data() + offset, s->products[2].data() + offset, column[0], column[1],
            column[2]);
  };
  for (int j = -before; j < block - before; ++j) roll(j);
  const float k = static_cast<float>(o.harris_k);
  for (int y = 0; y < rows; ++y) {
    if (y > 0) roll(y - before + block - 1);  // into the slot of the row that leaves
    for (int i = 0; i < 3; ++i) {
      std::int32_t* col = column[i];
      for (int x = -before; x < 0; ++x)
        col[x] = col[cv::borderInterpolate(x, cols, cv::BORDER_REFLECT_101)];
      for (int x = cols; x < block - 1 - before + cols; ++x) {
        col[x] = col[cv::borderInterpolate(x, cols, cv::BORDER_REFLECT_101)];
      }
      WindowSums(s->column[i].data(), cols, block, s->window[i].data());
    }
    const std::int32_t* __restrict a = s->window[0].data();
    const std::int32_t* __restrict b = s->window[1].data();
    const std::int32_t* __restrict c = s->window[2].data();
    float* __restrict r = s->response[y];
    for (int x = 0; x < cols; ++x) {
      const float xx = static_cast<float>(a[x]), xy = static_cast<float>(b[x]),
                  yy = static_cast<float>(c[x]);
      r[x] = xx * yy - xy * xy - k * (xx + yy) * (xx + yy);
    }
  }
}

bool Stronger(const Candidate& a, const Candidate& b) { return a.response > b.response; }

// The largest response in `cell` (0 at least), in eight independent lanes that the compiler
// vectorises: cv::minMaxLoc took 0.8 ms over the 48 cells of 640 x 480.
float CellBest(const cv::Mat1f& response, const cv::Rect& cell) {
  constexpr int kLanes = 8;
  float lane[kLanes] = {};
  float best = 0;
  for (int y = cell.y; y < cell.y + cell.height; ++y) {
    const float* r = response[y] + cell.x;
    int x = 0;
    for (; x + kLanes <= cell.width; x += kLanes) {
      for (int k = 0; k < kLanes; ++k) lane[k] = r[x + k] > lane[k] ? r[x + k] : lane[k];
    }
    for (; x < cell.width; ++x) best = r[x] > best ? r[x] : best;
  }
  for (int k = 0; k < kLanes; ++k) best = lane[k] > best ? lane[k] : best;
  return best;
}

constexpr int kChunk = 16;

// Whether one of the n <= kChunk pixels from r reaches the threshold and its 3 x 3 maximum d. It
// reads kChunk pixels: past a cell's row end lie the border's pixels, or the next row's.
bool AnyMaximum(const float* __restrict r, const float* __restrict d, int n, float threshold) {
  int count = 0;
  for (int k = 0; k < kChunk; ++k) count += (k < n) & (r[k] >= threshold) & (r[k] >= d[k]);
  return count > 0;
}

// Appends the local maxima of the response in `cell` that reach quality times the cell's best,
// the strongest `keep` of them: min_distance rejects few of a cell's best, and sorting fewer is
// what keeps the selection cheap.
void AppendCellCandidates(const cv::Mat1f& response, const cv::Mat1f& dilated, const cv::Rect& cell,
                          int index, double quality, size_t keep, std::vector<int>* columns,
                          std::vector<Candidate>* out) {
  const float best = CellBest(response, cell);
  if (!(best > 0)) return;
  const float threshold = static_cast<float>(quality * best);
  const size_t begin = out->size();
  columns->resize(cell.width);
  int* xs = columns->data();
  for (int y = cell.y; y < cell.y + cell.height; ++y) {
    const float* r = response[y];
    const float* d = dilated[y];
    int n = 0;
    const int end = cell.x + cell.width;
    int x = cell.x;
    // Most chunks hold no maximum: a vectorised test skips them.
    for (; x < end; x += kChunk) {
      const int chunk_end = std::min(end, x + kChunk);
      if (!AnyMaximum(r + x, d + x, chunk_end - x, threshold)) continue;
      for (int k = x; k < chunk_end; ++k) {  // branch-free: maxima are random
        xs[n] = k;
        n += (r[k] >= threshold) & (r[k] >= d[k]);
      }
    }
    for (int i = 0; i < n; ++i) out->push_back({r[xs[i]], index, cv::Point2f(xs[i], y)});
  }
  if (out->size() - begin > keep) {
    std::nth_element(out->begin() + begin, out->begin() + begin + keep, out->end(), Stronger);
    out->resize(begin + keep);
  }
}

// The peak of the parabolas through the response at a pixel maximum and its 4 neighbours.
cv::Point2f ResponsePeak(const cv::Mat1f& r, const cv::Point2f& p) {
  const int x = static_cast<int>(p.x), y = static_cast<int>(p.y);
  auto offset = [](float minus, float centre, float plus) {
    const float curvature = minus - 2 * centre + plus;
    return curvature < 0 ? std::clamp(0.5f * (minus - plus) / curvature, -0.5f, 0.5f) : 0.f;
  };
  return {x + offset(r(y, x - 1), r(y, x), r(y, x + 1)),
          y + offset(r(y - 1, x), r(y, x), r(y + 1, x))};
}

// cornerSubPix finds a true corner (an X or L junction) within a pixel of the Harris maximum; on
// blob-like texture it wanders off by pixels, and there the response's own peak is kept instead,
// so that a corner stays in its cell and apart from the others.
void RefineCorners(const cv::Mat1b& grey, const cv::Mat1f& response,
                   std::vector<cv::Point2f>* corners) {
  if (corners->empty()) return;
  std::vector<cv::Point2f> refined = *corners;
  cv::cornerSubPix(grey, refined, cv::Size(kSubPixHalfWindowPx, kSubPixHalfWindowPx),
                   cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 10, 0.01));
  for (size_t i = 0; i < refined.size(); ++i) {
    const cv::Point2f move = refined[i] - (*corners)[i];
    (*corners)[i] = move.dot(move) <= kMaxSubPixMove * kMaxSubPixMove
                        ? refined[i]
                        : ResponsePeak(response, (*corners)[i]);
  }
}

// The grid actually used: at most grid_cols x grid_rows, with cells of at least kMinCellPx.
cv::Size EffectiveGrid(cv::Size usable, const FeatureOptions& o) {
  return {std::clamp(usable.width / kMinCellPx, 1, o.grid_cols),
          std::clamp(usable.height / kMinCellPx, 1, o.grid_rows)};
}

// DetectCorners; without `subpixel` the corners are the peaks of the response, which is all that
// Lucas-Kanade needs: it tracks whatever point it is given to sub-pixel accuracy.
std::vector<cv::Point2f> HarrisCorners(const cv::Mat1b& grey, const FeatureOptions& options,
                                       bool subpixel) {
  std::vector<cv::Point2f> corners;
  const int border = std::max(kBorderPx, options.block_size / 2 + 2);
  const cv::Rect usable(border, border, grey.cols - 2 * border, grey.rows - 2 * border);
  if (usable.width < 1 || usable.height < 1) return corners;
  HarrisScratch& scratch = Scratch();
  HarrisResponse(grey, options, &scratch);
  const cv::Mat1f& response = scratch.response;
  cv::Mat1f& dilated = scratch.dilated;
  cv::dilate(response, dilated, cv::Mat());
  const cv::Size grid = EffectiveGrid(usable.size(), options);
  const int cells = grid.width * grid.height;
  std::vector<Candidate>& candidates = scratch.candidates;
  candidates.clear();
  for (int i = 0; i < cells; ++i) {
    const int gx = i % grid.width, gy = i / grid.width;
    const int x0 = usable.x + usable.width * gx / grid.width;
    const int x1 = usable.x + usable.width * (gx + 1) / grid.width;
    const int y0 = usable.y + usable.height * gy / grid.height;
    const int y1 = usable.y + usable.height * (gy + 1) / grid.height;
    AppendCellCandidates(response, dilated, cv::Rect(x0, y0, x1 - x0, y1 - y0), i, options.quality,
                         kCandidatesPerShare * (options.max_corners / cells + 1), &scratch.columns,
                         &candidates);
  }
  // Strongest first over the whole image, so that a weak maximum beside a strong corner in the
  // next cell cannot take the corner's place through min_distance.
  std::sort(candidates.begin(), candidates.end(), Stronger);
  std::vector<int> taken(cells, 0);
  SpacingGrid spacing(grey.size(), options.min_distance_px, &scratch.spacing);
  corners.reserve(options.max_corners);
  for (const Candidate& c : candidates) {
    if (static_cast<int>(corners.size()) == options.max_corners) break;
    // max_corners split evenly, the remainder to the first cells.
    const int share = options.max_corners / cells + (c.cell < options.max_corners % cells);
    if (taken[c.cell] < share && spacing.TryAdd(c.point)) {
      corners.push_back(c.point);
      ++taken[c.cell];
    }
  }
  if (subpixel) {
    RefineCorners(grey, response, &corners);
  } else {
    for (cv::Point2f& c : corners) c = ResponsePeak(response, c);
  }
  return corners;
}

// Intensity-centroid orientation (Rublee et al.) over the disc of ORB's patch, in degrees.
float CentroidAngle(const cv::Mat1b& grey, const cv::Point2f& p) {
  const int half = kOrbPatch / 2, cx = cvRound(p.x), cy = cvRound(p.y);
  double m01 = 0, m10 = 0;
  for (int dy = -half; dy <= half; ++dy) {
    const int y = std::clamp(cy + dy, 0, grey.rows - 1);
    const int reach = static_cast<int>(std::sqrt(double(half * half - dy * dy)));
    const std::uint8_t* row = grey[y];
    for (int dx = -reach; dx <= reach; ++dx) {
      const int v = row[std::clamp(cx + dx, 0, grey.cols - 1)];
      m10 += dx * v;
      m01 += dy * v;
    }
  }
  float angle = static_cast<float>(std::atan2(m01, m10) * 180.0 / CV_PI);
  return angle < 0 ? angle + 360.f : angle;
}

// ORB descriptors at the given corners; `kept` receives the index of each described corner (ORB
// drops the ones too close to the border).
cv::Mat OrbDescriptors(const cv::Mat1b& grey, const std::vector<cv::Point2f>& corners,
                       std::vector<int>* kept) {
  std::vector<cv::KeyPoint> keypoints;
  keypoints.reserve(corners.size());
  for (size_t i = 0; i < corners.size(); ++i) {
    keypoints.emplace_back(corners[i], float(kOrbPatch), CentroidAngle(grey, corners[i]), 0.f, 0,
                           static_cast<int>(i));
  }
  // One level and an edge of half a patch: the keypoints are the given corners, not ORB's own.
  cv::Ptr<cv::ORB> orb = cv::ORB::create(static_cast<int>(corners.size()) + 1, 1.2f, 1,
                                         kOrbPatch / 2 + 1, 0, 2, cv::ORB::HARRIS_SCORE, kOrbPatch);
  cv::Mat descriptors;
  orb->compute(grey, keypoints, descriptors);
  kept->clear();
  for (const cv::KeyPoint& k : keypoints) kept->push_back(k.class_id);
  return descriptors;
}

std::vector<FeatureTrack> TrackLucasKanade(const cv::Mat1b& first, const cv::Mat1b& second,
                                           const std::vector<cv::Point2f>& corners,
                                           const FeatureOptions& o) {
  const cv::Size window(o.lk_window_px, o.lk_window_px);
  // Both pyramids serve the forward and the backward pass; they are reused from call to call on a
  // thread (see HarrisScratch). Image 2's derivatives are needed by the backward pass alone, which
  // computes them on the few levels it uses.
  static thread_local std::vector<cv::Mat> pyramid1, pyramid2;
  const int levels1 = cv::buildOpticalFlowPyramid(first, pyramid1, window, o.lk_levels, true);
  const int levels2 = cv::buildOpticalFlowPyramid(second, pyramid2, window, o.lk_levels,
                                                  o.lk_check_levels >= o.lk_levels);
  const int levels = std::min(levels1, levels2);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, o.lk_iterations,
                                  0.01);
  std::vector<cv::Point2f> forward, backward = corners;
  std::vector<std::uint8_t> status_forward, status_backward;
  std::vector<float> error;
  cv::calcOpticalFlowPyrLK(pyramid1, pyramid2, corners, forward, status_forward, error, window,
                           levels, criteria);
  cv::calcOpticalFlowPyrLK(pyramid2, pyramid1, forward, backward, status_backward, error, window,
                           std::min(levels, o.lk_check_levels), criteria,
                           cv::OPTFLOW_USE_INITIAL_FLOW);
  std::vector<FeatureTrack> tracks;
  const double max_fb2 = o.max_fb_error_px * o.max_fb_error_px;
  const float max_x = float(second.cols - 1), max_y = float(second.rows - 1);
  for (size_t i = 0; i < corners.size(); ++i) {
    if (!status_forward[i] || !status_backward[i]) continue;
    const cv::Point2f q = forward[i], round_trip = backward[i] - corners[i];
    if (!(q.x >= 0 && q.y >= 0 && q.x <= max_x && q.y <= max_y)) continue;
    if (!(round_trip.dot(round_trip) <= max_fb2)) continue;
    tracks.push_back({corners[i], q});
  }
  return tracks;
}

std::vector<FeatureTrack> MatchOrb(const cv::Mat1b& first, const cv::Mat1b& second,
                                   const std::vector<cv::Point2f>& corners1,
                                   const FeatureOptions& o) {
  const std::vector<cv::Point2f> corners2 = HarrisCorners(second, o, true);
  std::vector<int> kept1, kept2;
  const cv::Mat d1 = OrbDescriptors(first, corners1, &kept1);
  const cv::Mat d2 = OrbDescriptors(second, corners2, &kept2);
  std::vector<FeatureTrack> tracks;
  if (d1.empty() || d2.empty()) return tracks;
  cv::BFMatcher matcher(cv::NORM_HAMMING);
  std::vector<std::vector<cv::DMatch>> forward, backward;
  matcher.knnMatch(d1, d2, forward, 2);
  matcher.knnMatch(d2, d1, backward, 1);
  for (const std::vector<cv::DMatch>& m : forward) {
    if (m.empty() || m[0].distance > o.orb_max_hamming) continue;
    if (m.size() > 1 && !(m[0].distance < o.orb_ratio * m[1].distance)) continue;
    const std::vector<cv::DMatch>& back = backward[m[0].trainIdx];
    if (back.empty() || back[0].trainIdx != m[0].queryIdx) continue;  // mutual best only
    tracks.push_back({corners1[kept1[m[0].queryIdx]], corners2[kept2[m[0].trainIdx]]});
  }
  return tracks;
}

}  // namespace

void FeatureOptions::Check() const {
  CheckFields(*this);
  if (max_corners < grid_cols * grid_rows) {
    throw OptionError("max_corners", "must be at least grid_cols x grid_rows (" +
                                         std::to_string(grid_cols * grid_rows) +
                                         "), one corner per cell, not " +
                                         std::to_string(max_corners));
  }
}

cv::Mat1b ToGrey(const cv::Mat& image) {
  if (image.empty()) throw InputError("ToGrey: empty image");
  const int depth = image.depth(), channels = image.channels();
  if ((depth != CV_8U && depth != CV_16U) || (channels != 1 && channels != 3 && channels != 4)) {
    throw InputError("ToGrey: unsupported image type " + cv::typeToString(image.type()) +
                     " (need 8- or 16-bit grey, BGR or BGRA)");
  }
  cv::Mat eight = image;
  // 65535 / 257 = 255: the full 16-bit range onto the full 8-bit one.
  if (depth == CV_16U) image.convertTo(eight, CV_8U, 1.0 / 257.0);
  if (channels == 1) return eight;
  cv::Mat1b grey;
  cv::cvtColor(eight, grey, channels == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  return grey;
}

std::vector<cv::Point2f> DetectCorners(const cv::Mat1b& grey, const FeatureOptions& options) {
  options.Check();
  return HarrisCorners(grey, options, true);
}

FeatureSummary TrackFeatures(const cv::Mat1b& first, const cv::Mat1b& second,
                             const FeatureOptions& options) {
  options.Check();
  if (first.empty() || second.empty()) throw InputError("TrackFeatures: empty image");
  if (first.size() != second.size()) {
    throw InputError("TrackFeatures: images differ in size: " + std::to_string(first.cols) + "x" +
                     std::to_string(first.rows) + " and " + std::to_string(second.cols) + "x" +
                     std::to_string(second.rows));
  }
  FeatureSummary summary;
  const Clock::time_point start = Clock::now();
  const bool lk = options.matcher == FeatureMatcher::kLucasKanade;
  const std::vector<cv::Point2f> corners = HarrisCorners(first, options, !lk);
  summary.features = static_cast<int>(corners.size());
  summary.features_ms = MillisecondsSince(start);
  if (corners.empty()) {
    summary.status = Status::kTooFewPoints;
    summary.message = "no Harris corner in image 1";
    return summary;
  }
  const Clock::time_point tracking = Clock::now();
  summary.tracks = lk ? TrackLucasKanade(first, second, corners, options)
                      : MatchOrb(first, second, corners, options);
  summary.tracking_ms = MillisecondsSince(tracking);
  if (summary.tracks.empty()) {
    summary.status = Status::kTooFewPoints;
    summary.message = lk ? "no track of " + std::to_string(corners.size()) +
                               " corners passed the forward-backward check"
                         : "no ORB match of " + std::to_string(corners.size()) +
                               " corners passed the ratio, distance and mutual tests";
  }
  return summary;
}

}  // namespace floorbench
