#include "sim/floor_relief.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <tuple>
#include <unordered_map>

#include "core/types.h"
#include "sim/scene.h"

namespace floorbench::sim {
namespace {

constexpr int kModes = 64;
constexpr double kLevelCos = 0.5;  // ground within 60 degrees of level is displaced
// Ground beyond an edge (looked for this far past it) within this height continues it.
constexpr double kCoverToleranceM = 0.02, kCoverOffsetM = 0.005;
// Grid lines sit off round coordinates, and off each other's diagonals, so modelled edges and
// symmetric camera rays do not fall on them.
constexpr double kGridPhaseX = 0.2071067811865476, kGridPhaseZ = 0.6180339887498949;
constexpr double kMinFieldRms = 0.5;   // a ground smaller than a wavelength: at most 2x
constexpr double kIndexBucketM = 0.5;  // the ground index's cells on the floor

double Uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// A tessellation vertex: position and texture coordinates.
struct Vertex {
  double x = 0, y = 0, z = 0, s = 0, t = 0;
  double At(int axis) const { return axis == 0 ? x : z; }
};

Vertex Lerp(const Vertex& a, const Vertex& b, double t) {
  return {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.z + t * (b.z - a.z),
          a.s + t * (b.s - a.s), a.t + t * (b.t - a.t)};
}

// What a clipped polygon's edge lies on: one of the triangle's edges (edge >= 0) or the grid line
// `line` across `axis` (0: x = const, 2: z = const).
struct Carrier {
  int edge = -1;
  int axis = -1;
  std::int64_t line = 0;
};

struct PolyPoint {
  Vertex p;
  Carrier next;  // the edge from this point to the next one
};

bool Before(const Vertex& a, const Vertex& b) {
  if (a.x != b.x) return a.x < b.x;
  if (a.z != b.z) return a.z < b.z;
  return a.y < b.y;
}

// One ground triangle being cut into grid cells. Every point it makes is computed from what
// defines it alone (a triangle edge's endpoints in a canonical order, or two grid lines), so a
// neighbour sharing an edge makes the same points bit for bit: the tessellation is watertight.
class TriangleCutter {
 public:
  // `extras[e]`: points lying on edge e (other triangles' corners: T-junctions), from corner e
  // towards corner e + 1; they become vertices, so the neighbour's corner is met exactly.
  TriangleCutter(const std::array<Vertex, 3>& corners,
                 const std::array<std::vector<Vertex>, 3>& extras, double cell)
      : c_(corners), extras_(extras), cell_(cell) {
    for (int e = 0; e < 3; ++e) {
      const Vertex& a = c_[static_cast<std::size_t>(e)];
      const Vertex& b = c_[static_cast<std::size_t>((e + 1) % 3)];
      lo_[static_cast<std::size_t>(e)] = Before(a, b) ? e : (e + 1) % 3;
      hi_[static_cast<std::size_t>(e)] = Before(a, b) ? (e + 1) % 3 : e;
    }
    det_ = (c_[1].x - c_[0].x) * (c_[2].z - c_[0].z) - (c_[2].x - c_[0].x) * (c_[1].z - c_[0].z);
  }

  static double Phase(int axis) { return axis == 0 ? kGridPhaseX : kGridPhaseZ; }
  double Line(int axis, std::int64_t i) const {
    return (static_cast<double>(i) + Phase(axis)) * cell_;
  }
  std::int64_t FirstLineAtOrAbove(int axis, double v) const {
    return static_cast<std::int64_t>(std::ceil(v / cell_ - Phase(axis)));
  }
  std::int64_t LastLineAtOrBelow(int axis, double v) const {
    return static_cast<std::int64_t>(std::floor(v / cell_ - Phase(axis)));
  }

  // The cells' polygons, each convex, in the triangle's winding.
  template <typename Emit>
  void Cut(const Emit& emit) const {
    std::vector<PolyPoint> triangle;
    for (int e = 0; e < 3; ++e) {
      const Carrier along_edge{e, -1, 0};
      triangle.push_back({c_[static_cast<std::size_t>(e)], along_edge});
      for (const Vertex& x : extras_[static_cast<std::size_t>(e)]) {
        triangle.push_back({x, along_edge});
      }
    }
    auto [x0, x1] = Range(triangle, 0);
    const std::int64_t first = FirstLineAtOrAbove(0, x0), last = LastLineAtOrBelow(0, x1);
    for (std::int64_t i = first - 1; i <= last; ++i) {
      std::vector<PolyPoint> strip = triangle;
      if (i >= first) strip = Clip(strip, 0, i, true);
      if (i + 1 <= last) strip = Clip(strip, 0, i + 1, false);
      if (strip.size() < 3) continue;
      auto [z0, z1] = Range(strip, 2);
      const std::int64_t zfirst = FirstLineAtOrAbove(2, z0), zlast = LastLineAtOrBelow(2, z1);
      for (std::int64_t j = zfirst - 1; j <= zlast; ++j) {
        std::vector<PolyPoint> cell = strip;
        if (j >= zfirst) cell = Clip(cell, 2, j, true);
        if (j + 1 <= zlast) cell = Clip(cell, 2, j + 1, false);
        if (cell.size() >= 3) emit(cell);
      }
    }
  }

 private:
  static std::pair<double, double> Range(const std::vector<PolyPoint>& poly, int axis) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const PolyPoint& q : poly) {
      lo = std::min(lo, q.p.At(axis));
      hi = std::max(hi, q.p.At(axis));
    }
    return {lo, hi};
  }

  // Where `carrier` crosses grid line `line` across `axis`.
  Vertex Cross(const Carrier& carrier, int axis, std::int64_t line) const {
    const double g = Line(axis, line);
    if (carrier.edge >= 0) {
      const Vertex& a = c_[static_cast<std::size_t>(lo_[static_cast<std::size_t>(carrier.edge)])];
      const Vertex& b = c_[static_cast<std::size_t>(hi_[static_cast<std::size_t>(carrier.edge)])];
      Vertex p = Lerp(a, b, (g - a.At(axis)) / (b.At(axis) - a.At(axis)));
      (axis == 0 ? p.x : p.z) = g;
      return p;
    }
    // Two grid lines: a grid node inside the triangle, on its plane.
    const double x = axis == 0 ? g : Line(carrier.axis, carrier.line);
    const double z = axis == 2 ? g : Line(carrier.axis, carrier.line);
    const double w1 =
        ((x - c_[0].x) * (c_[2].z - c_[0].z) - (c_[2].x - c_[0].x) * (z - c_[0].z)) / det_;
    const double w2 =
        ((c_[1].x - c_[0].x) * (z - c_[0].z) - (x - c_[0].x) * (c_[1].z - c_[0].z)) / det_;
    const double w0 = 1 - w1 - w2;
    return {x, w0 * c_[0].y + w1 * c_[1].y + w2 * c_[2].y, z,
            w0 * c_[0].s + w1 * c_[1].s + w2 * c_[2].s, w0 * c_[0].t + w1 * c_[1].t + w2 * c_[2].t};
  }

  // Sutherland-Hodgman against one grid line; points on the line count as inside either way.
  std::vector<PolyPoint> Clip(const std::vector<PolyPoint>& poly, int axis, std::int64_t line,
                              bool keep_above) const {
    const double g = Line(axis, line);
    auto side = [&](const Vertex& p) {
      const double v = p.At(axis);
      const int s = v > g ? 1 : (v < g ? -1 : 0);
      return keep_above ? s : -s;
    };
    const Carrier along{-1, axis, line};
    std::vector<PolyPoint> out;
    out.reserve(poly.size() + 2);
    for (std::size_t k = 0; k < poly.size(); ++k) {
      const PolyPoint& p = poly[k];
      const PolyPoint& q = poly[(k + 1) % poly.size()];
      const int sp = side(p.p), sq = side(q.p);
      if (sp >= 0) {
        if (sq >= 0) {
          out.push_back(p);
        } else if (sp == 0) {
          out.push_back({p.p, along});
        } else {
          out.push_back(p);
          out.push_back({Cross(p.next, axis, line), along});
        }
      } else if (sq > 0) {
        out.push_back({Cross(p.next, axis, line), p.next});
      }
    }
    return out;
  }

  std::array<Vertex, 3> c_;
  const std::array<std::vector<Vertex>, 3>& extras_;
  std::array<int, 3> lo_{}, hi_{};
  double cell_;
  double det_ = 0;
};

// Keys of exact float values: the same bits are the same key (FNV-1a over the bits).
template <std::size_t N>
struct FloatsKey {
  std::array<float, N> v;
  bool operator==(const FloatsKey& o) const {
    return std::memcmp(v.data(), o.v.data(), sizeof(v)) == 0;
  }
};
template <std::size_t N>
struct FloatsKeyHash {
  std::size_t operator()(const FloatsKey<N>& k) const {
    std::size_t h = 1469598103934665603ull;
    for (float f : k.v) {
      std::uint32_t bits;
      std::memcpy(&bits, &f, sizeof bits);
      h = (h ^ bits) * 1099511628211ull;
    }
    return h;
  }
};
using VertexKey = FloatsKey<5>;  // position and UV
using VertexKeyHash = FloatsKeyHash<5>;
using EdgeKey = FloatsKey<6>;  // the endpoints, lower first
using EdgeKeyHash = FloatsKeyHash<6>;

// A level ground triangle of the scene, by mesh and index.
struct GroundTriangle {
  std::size_t mesh, triangle;
  std::array<Eigen::Vector3d, 3> p;
};

std::int64_t Bucket(double v, double size) {
  return static_cast<std::int64_t>(std::floor(v / size));
}
std::int64_t BucketKey(std::int64_t bx, std::int64_t bz) { return bx * 2654435761ll ^ bz; }

// Ground triangles by their place on the floor (x, z), for "is there ground here".
class GroundIndex {
 public:
  explicit GroundIndex(const std::vector<GroundTriangle>& ground) : ground_(ground) {
    for (std::size_t g = 0; g < ground.size(); ++g) {
      const auto& p = ground[g].p;
      const double x0 = std::min({p[0].x(), p[1].x(), p[2].x()});
      const double x1 = std::max({p[0].x(), p[1].x(), p[2].x()});
      const double z0 = std::min({p[0].z(), p[1].z(), p[2].z()});
      const double z1 = std::max({p[0].z(), p[1].z(), p[2].z()});
      for (std::int64_t bx = Bucket(x0, kIndexBucketM); bx <= Bucket(x1, kIndexBucketM); ++bx) {
        for (std::int64_t bz = Bucket(z0, kIndexBucketM); bz <= Bucket(z1, kIndexBucketM); ++bz) {
          buckets_[BucketKey(bx, bz)].push_back(g);
        }
      }
    }
  }

  // Whether a ground triangle other than `self` covers (x, z) within kCoverToleranceM of y.
  bool Covered(double x, double y, double z, std::size_t self) const {
    const auto it = buckets_.find(BucketKey(Bucket(x, kIndexBucketM), Bucket(z, kIndexBucketM)));
    if (it == buckets_.end()) return false;
    for (std::size_t g : it->second) {
      if (g == self) continue;
      const auto& p = ground_[g].p;
      const double det = (p[1].x() - p[0].x()) * (p[2].z() - p[0].z()) -
                         (p[2].x() - p[0].x()) * (p[1].z() - p[0].z());
      if (det == 0) continue;
      const double w1 =
          ((x - p[0].x()) * (p[2].z() - p[0].z()) - (p[2].x() - p[0].x()) * (z - p[0].z())) / det;
      const double w2 =
          ((p[1].x() - p[0].x()) * (z - p[0].z()) - (x - p[0].x()) * (p[1].z() - p[0].z())) / det;
      const double w0 = 1 - w1 - w2;
      constexpr double kEps = -1e-9;
      if (w0 < kEps || w1 < kEps || w2 < kEps) continue;
      const double h = w0 * p[0].y() + w1 * p[1].y() + w2 * p[2].y();
      if (std::abs(h - y) <= kCoverToleranceM) return true;
    }
    return false;
  }

 private:
  const std::vector<GroundTriangle>& ground_;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> buckets_;
};

// The ground's corners by their place on the floor, for the T-junctions: a corner of one
// triangle lying inside another's edge.
class CornerIndex {
 public:
  explicit CornerIndex(const std::vector<GroundTriangle>& ground) {
    for (const GroundTriangle& g : ground) {
      for (const Eigen::Vector3d& p : g.p) {
        buckets_[BucketKey(Bucket(p.x(), kBucketM), Bucket(p.z(), kBucketM))].push_back(p);
      }
    }
  }

  // Corners strictly inside segment a-b (within 10 um of it), ordered from a to b.
  std::vector<std::pair<double, Eigen::Vector3d>> Inside(const Eigen::Vector3d& a,
                                                         const Eigen::Vector3d& b) const {
    std::vector<std::pair<double, Eigen::Vector3d>> found;
    const Eigen::Vector3d ab = b - a;
    const double length2 = ab.squaredNorm();
    if (!(length2 > 0)) return found;
    for (std::int64_t bx = Bucket(std::min(a.x(), b.x()) - kNearM, kBucketM);
         bx <= Bucket(std::max(a.x(), b.x()) + kNearM, kBucketM); ++bx) {
      for (std::int64_t bz = Bucket(std::min(a.z(), b.z()) - kNearM, kBucketM);
           bz <= Bucket(std::max(a.z(), b.z()) + kNearM, kBucketM); ++bz) {
        const auto it = buckets_.find(BucketKey(bx, bz));
        if (it == buckets_.end()) continue;
        for (const Eigen::Vector3d& p : it->second) {
          const double t = (p - a).dot(ab) / length2;
          if (t <= 0 || t >= 1 || p == a || p == b) continue;
          if ((a + t * ab - p).norm() > kNearM) continue;
          if (std::none_of(found.begin(), found.end(),
                           [&](const auto& f) { return f.second == p; })) {
            found.emplace_back(t, p);
          }
        }
      }
    }
    std::sort(found.begin(), found.end(),
              [](const auto& l, const auto& r) { return l.first < r.first; });
    return found;
  }

 private:
  static constexpr double kBucketM = 0.25, kNearM = 1e-5;
  std::unordered_map<std::int64_t, std::vector<Eigen::Vector3d>> buckets_;
};

// Distance on the floor to the nearest open edge, up to `reach`.
class OpenEdges {
 public:
  explicit OpenEdges(double reach) : reach_(reach), bucket_(std::max(reach, 0.05)) {}

  void Add(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    const std::size_t id = edges_.size();
    edges_.push_back({a, b});
    const Eigen::Vector2d lo = a.cwiseMin(b) - Eigen::Vector2d::Constant(reach_);
    const Eigen::Vector2d hi = a.cwiseMax(b) + Eigen::Vector2d::Constant(reach_);
    for (std::int64_t bx = Bucket(lo.x(), bucket_); bx <= Bucket(hi.x(), bucket_); ++bx) {
      for (std::int64_t bz = Bucket(lo.y(), bucket_); bz <= Bucket(hi.y(), bucket_); ++bz) {
        buckets_[BucketKey(bx, bz)].push_back(id);
      }
    }
  }
  std::size_t size() const { return edges_.size(); }

  // 1 far from open edges, 0 on one, a smoothstep between.
  double Weight(double x, double z) const {
    if (reach_ <= 0) return 1.0;
    const auto it = buckets_.find(BucketKey(Bucket(x, bucket_), Bucket(z, bucket_)));
    if (it == buckets_.end()) return 1.0;
    const Eigen::Vector2d p(x, z);
    double nearest = reach_;
    for (std::size_t id : it->second) {
      const auto& [a, b] = edges_[id];
      const Eigen::Vector2d ab = b - a;
      const double length2 = ab.squaredNorm();
      const double t = length2 > 0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
      nearest = std::min(nearest, (a + t * ab - p).norm());
    }
    const double u = nearest / reach_;
    return u * u * (3 - 2 * u);
  }

 private:
  double reach_, bucket_;
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> edges_;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> buckets_;
};

EdgeKey KeyOf(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const bool a_first = std::tie(a.x(), a.z(), a.y()) < std::tie(b.x(), b.z(), b.y());
  const Eigen::Vector3f& lo = a_first ? a : b;
  const Eigen::Vector3f& hi = a_first ? b : a;
  return {{lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()}};
}

// Ground edges with no ground beyond them (walls, pits, steps, a ground's outline): where the
// relief fades, so the floor meets what stands there as it was modelled.
OpenEdges FindOpenEdges(const Scene& scene, const std::vector<GroundTriangle>& ground, double reach,
                        double cell) {
  struct Use {
    int count = 0;
    std::size_t ground = 0;
    int edge = 0;
  };
  std::unordered_map<EdgeKey, Use, EdgeKeyHash> uses;
  for (std::size_t g = 0; g < ground.size(); ++g) {
    const Mesh& mesh = scene.meshes[ground[g].mesh];
    const Eigen::Vector3i& t = mesh.triangles[ground[g].triangle];
    for (int e = 0; e < 3; ++e) {
      const EdgeKey key = KeyOf(mesh.vertices[static_cast<std::size_t>(t[e])],
                                mesh.vertices[static_cast<std::size_t>(t[(e + 1) % 3])]);
      Use& use = uses[key];
      if (use.count++ == 0) use = {1, g, e};
    }
  }
  const GroundIndex index(ground);
  OpenEdges open(reach);
  for (const auto& entry : uses) {
    const Use& use = entry.second;  // not a structured binding: clang 14 cannot capture one
    if (use.count != 1) continue;
    const auto& p = ground[use.ground].p;
    const Eigen::Vector3d& a = p[static_cast<std::size_t>(use.edge)];
    const Eigen::Vector3d& b = p[static_cast<std::size_t>((use.edge + 1) % 3)];
    const Eigen::Vector3d& c = p[static_cast<std::size_t>((use.edge + 2) % 3)];
    Eigen::Vector2d outward(-(b.z() - a.z()), b.x() - a.x());
    if (outward.norm() == 0) continue;
    outward.normalize();
    if (outward.dot(Eigen::Vector2d(c.x() - a.x(), c.z() - a.z())) > 0) outward = -outward;
    // Samples every half cell, each change from covered to not found to 1e-9 of the edge: the
    // uncovered runs are open (a floor edge half along a pit), to their very corners.
    auto covered = [&](double t) {
      const Eigen::Vector3d q = a + t * (b - a);
      return index.Covered(q.x() + kCoverOffsetM * outward.x(), q.y(),
                           q.z() + kCoverOffsetM * outward.y(), use.ground);
    };
    auto change = [&](double lo, double hi, bool lo_covered) {
      for (int i = 0; i < 30; ++i) {
        const double mid = 0.5 * (lo + hi);
        (covered(mid) == lo_covered ? lo : hi) = mid;
      }
      return 0.5 * (lo + hi);
    };
    const double length = std::hypot(b.x() - a.x(), b.z() - a.z());
    const int n = std::max(3, static_cast<int>(std::ceil(length / (0.5 * cell))));
    double run = -1;  // where the current uncovered run starts
    bool before = true;
    double t_before = 0;
    for (int k = 0; k <= n + 1; ++k) {
      const double t = k == 0 ? 0.0 : (k > n ? 1.0 : (k - 0.5) / n);
      const bool now = k <= n ? covered(std::clamp(t, 1e-6, 1 - 1e-6)) : true;
      if (k == 0) {
        if (!now) run = 0;
      } else if (before && !now) {
        run = change(t_before, t, true);
      } else if (!before && now) {
        const double end_t = k > n ? 1.0 : change(t_before, t, false);
        const Eigen::Vector3d from = a + run * (b - a), to = a + end_t * (b - a);
        open.Add({from.x(), from.z()}, {to.x(), to.z()});
        run = -1;
      }
      before = now;
      t_before = t;
    }
  }
  return open;
}

}  // namespace

void FloorReliefOptions::Check() const {
  if (!(rms_m >= 0 && rms_m <= 0.1)) throw OptionError("rms_m", "must be in [0, 0.1] m");
  if (!(wavelength_m >= 0.05 && wavelength_m <= 100)) {
    throw OptionError("wavelength_m", "must be in [0.05, 100] m");
  }
  if (!(cell_m >= 0.005 && cell_m <= 1)) throw OptionError("cell_m", "must be in [0.005, 1] m");
  if (!(cell_m <= wavelength_m / 4)) {
    throw OptionError("cell_m", "must be at most wavelength_m / 4, to resolve the relief");
  }
  if (!(edge_taper_m >= 0 && edge_taper_m <= 5)) {
    throw OptionError("edge_taper_m", "must be in [0, 5] m");
  }
  if (max_triangles < 1) throw OptionError("max_triangles", "must be at least 1");
}

ReliefField::ReliefField(double wavelength_m, std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  const double k0 = 2 * std::numbers::pi / wavelength_m;
  for (int i = 0; i < kModes; ++i) {
    const double direction = 2 * std::numbers::pi * Uniform(rng);
    const double k = k0 * (0.5 + Uniform(rng));  // wavelengths 2/3 to 2 times wavelength_m
    const double phase = 2 * std::numbers::pi * Uniform(rng);
    modes_.push_back({k * std::cos(direction), k * std::sin(direction), phase});
  }
}

double ReliefField::operator()(double x, double z) const {
  double h = 0;
  for (const auto& [kx, kz, phase] : modes_) h += std::cos(kx * x + kz * z + phase);
  return h * std::sqrt(2.0 / static_cast<double>(modes_.size()));
}

FloorReliefStats ApplyFloorRelief(Scene* scene, const FloorReliefOptions& options,
                                  const std::string& where) {
  CheckAt(options, where + ": floor_relief");
  FloorReliefStats stats;
  if (!options.enabled()) return stats;
  // The level ground, and how many triangles its tessellation makes at most.
  std::vector<GroundTriangle> ground;
  double estimate = 0, area = 0;
  const double cell = options.cell_m;
  for (std::size_t m = 0; m < scene->meshes.size(); ++m) {
    const Mesh& mesh = scene->meshes[m];
    if (mesh.labels.size() != mesh.triangles.size()) continue;  // the ray caster refuses it
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      if (mesh.labels[t] != Label::kGround) continue;
      GroundTriangle g{m, t, {}};
      for (int k = 0; k < 3; ++k) {
        g.p[static_cast<std::size_t>(k)] =
            mesh.vertices[static_cast<std::size_t>(mesh.triangles[t][k])].cast<double>();
      }
      const Eigen::Vector3d n = (g.p[1] - g.p[0]).cross(g.p[2] - g.p[0]);
      if (!(std::abs(n.y()) >= kLevelCos * n.norm()) || n.norm() == 0) {
        ++stats.steep;
        continue;
      }
      double perimeter = 0;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d d =
            g.p[static_cast<std::size_t>((k + 1) % 3)] - g.p[static_cast<std::size_t>(k)];
        perimeter += std::hypot(d.x(), d.z());
      }
      area += std::abs(n.y()) / 2;
      estimate += std::abs(n.y()) / 2 / (cell * cell) * 2 + perimeter / cell * 3 + 1;
      ground.push_back(g);
    }
  }
  stats.ground_triangles = ground.size();
  if (ground.empty()) return stats;
  if (estimate > static_cast<double>(options.max_triangles)) {
    char problem[256];
    std::snprintf(problem, sizeof problem,
                  ": floor_relief: %.0f m^2 of ground at cell_m %g makes about %.0f triangles, "
                  "above the limit of %zu (raise cell_m)",
                  area, cell, estimate, options.max_triangles);
    throw InputError(where + problem);
  }
  const OpenEdges open = FindOpenEdges(*scene, ground, options.edge_taper_m, cell);
  const CornerIndex corner_index(ground);
  stats.open_edges = open.size();

  // Each mesh's ground triangles become their cells' triangles, on vertices of their own: a
  // mesh's vertices from first_new[m] on are the tessellation's.
  std::vector<std::size_t> first_new(scene->meshes.size(), 0);
  std::vector<bool> has_ground(scene->meshes.size(), false);
  for (const GroundTriangle& g : ground) has_ground[g.mesh] = true;
  const ReliefField field(options.wavelength_m, options.seed);
  double sum_a = 0, sum_h = 0, sum_hh = 0;
  std::vector<std::vector<double>> heights(scene->meshes.size());
  std::size_t g_next = 0;
  for (std::size_t m = 0; m < scene->meshes.size(); ++m) {
    if (!has_ground[m]) continue;
    Mesh& mesh = scene->meshes[m];
    const bool uv = !mesh.uvs.empty();
    std::vector<Eigen::Vector3i> triangles;
    std::vector<Label> labels;
    std::unordered_map<VertexKey, int, VertexKeyHash> index;
    first_new[m] = mesh.vertices.size();
    auto vertex = [&](const Vertex& p) {
      const VertexKey key{{static_cast<float>(p.x), static_cast<float>(p.y),
                           static_cast<float>(p.z), uv ? static_cast<float>(p.s) : 0.f,
                           uv ? static_cast<float>(p.t) : 0.f}};
      const auto [it, added] = index.emplace(key, static_cast<int>(mesh.vertices.size()));
      if (added) {
        mesh.vertices.emplace_back(key.v[0], key.v[1], key.v[2]);
        if (uv) mesh.uvs.emplace_back(key.v[3], key.v[4]);
      }
      return it->second;
    };
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
      const bool level =
          g_next < ground.size() && ground[g_next].mesh == m && ground[g_next].triangle == t;
      if (!level) {
        triangles.push_back(mesh.triangles[t]);
        labels.push_back(mesh.labels[t]);
        continue;
      }
      ++g_next;
      std::array<Vertex, 3> corners;
      for (int k = 0; k < 3; ++k) {
        const auto i = static_cast<std::size_t>(mesh.triangles[t][k]);
        const Eigen::Vector3f& p = mesh.vertices[i];
        corners[static_cast<std::size_t>(k)] = {p.x(), p.y(), p.z(), uv ? mesh.uvs[i].x() : 0.0,
                                                uv ? mesh.uvs[i].y() : 0.0};
      }
      std::array<std::vector<Vertex>, 3> extras;
      for (int e = 0; e < 3; ++e) {
        const Vertex& a = corners[static_cast<std::size_t>(e)];
        const Vertex& b = corners[static_cast<std::size_t>((e + 1) % 3)];
        const auto& p = ground[g_next - 1].p;
        for (const auto& [t, q] : corner_index.Inside(p[static_cast<std::size_t>(e)],
                                                      p[static_cast<std::size_t>((e + 1) % 3)])) {
          Vertex x = Lerp(a, b, t);  // UVs of this triangle, the position the corner's own
          x.x = q.x(), x.y = q.y(), x.z = q.z();
          extras[static_cast<std::size_t>(e)].push_back(x);
        }
      }
      const TriangleCutter cutter(corners, extras, cell);
      cutter.Cut([&](const std::vector<PolyPoint>& polygon) {
        std::vector<int> ids;
        ids.reserve(polygon.size());
        for (const PolyPoint& q : polygon) {
          const int id = vertex(q.p);
          if (ids.empty() || ids.back() != id) ids.push_back(id);
        }
        while (ids.size() > 1 && ids.front() == ids.back()) ids.pop_back();
        const std::size_t n = ids.size();
        if (n < 3) return;
        auto at = [&](std::size_t k) -> const Eigen::Vector3f& {
          return mesh.vertices[static_cast<std::size_t>(ids[k % n])];
        };
        auto area2 = [](const Eigen::Vector3f& a, const Eigen::Vector3f& b,
                        const Eigen::Vector3f& c) {
          return (static_cast<double>(b.x()) - a.x()) * (c.z() - a.z()) -
                 (static_cast<double>(c.x()) - a.x()) * (b.z() - a.z());
        };
        // A vertex exactly on the line of its neighbours lies inside a side of the cell.
        std::vector<bool> corner(n);
        for (std::size_t k = 0; k < n; ++k) corner[k] = area2(at(k + n - 1), at(k), at(k + 1)) != 0;
        auto emit = [&](int a, int b, int c) {
          const double twice = area2(mesh.vertices[static_cast<std::size_t>(a)],
                                     mesh.vertices[static_cast<std::size_t>(b)],
                                     mesh.vertices[static_cast<std::size_t>(c)]);
          if (twice == 0) return;  // covers nothing
          triangles.emplace_back(a, b, c);
          labels.push_back(mesh.labels[t]);
          ++stats.triangles;
        };
        // A fan from a corner whose sides hold no other vertex has no flat triangle, so every
        // vertex on a side is a triangle's (no T-junction inside the tessellation).
        for (std::size_t apex = 0; apex < n; ++apex) {
          if (!corner[apex] || !corner[(apex + 1) % n] || !corner[(apex + n - 1) % n]) continue;
          for (std::size_t k = 1; k + 1 < n; ++k) {
            emit(ids[apex], ids[(apex + k) % n], ids[(apex + k + 1) % n]);
          }
          return;
        }
        // Else a fan from the cell's centroid (on the triangle's plane, as every vertex is).
        Vertex centre;
        for (const PolyPoint& q : polygon) {
          centre.x += q.p.x / polygon.size(), centre.y += q.p.y / polygon.size();
          centre.z += q.p.z / polygon.size(), centre.s += q.p.s / polygon.size();
          centre.t += q.p.t / polygon.size();
        }
        const int middle = vertex(centre);
        for (std::size_t k = 0; k < n; ++k) emit(middle, ids[k], ids[(k + 1) % n]);
      });
    }
    // The field at every new vertex, and its area-weighted moments over the new triangles.
    std::vector<double>& h = heights[m];
    h.resize(mesh.vertices.size() - first_new[m]);
    for (std::size_t i = 0; i < h.size(); ++i) {
      const Eigen::Vector3f& p = mesh.vertices[first_new[m] + i];
      h[i] = field(p.x(), p.z());
    }
    for (const Eigen::Vector3i& tri : triangles) {
      if (static_cast<std::size_t>(tri[0]) < first_new[m]) continue;  // not tessellated
      const Eigen::Vector3f& a = mesh.vertices[static_cast<std::size_t>(tri[0])];
      const Eigen::Vector3f& b = mesh.vertices[static_cast<std::size_t>(tri[1])];
      const Eigen::Vector3f& c = mesh.vertices[static_cast<std::size_t>(tri[2])];
      const double w = std::abs((static_cast<double>(b.x()) - a.x()) * (c.z() - a.z()) -
                                (static_cast<double>(c.x()) - a.x()) * (b.z() - a.z())) /
                       2;
      double mean = 0, square = 0;
      for (int k = 0; k < 3; ++k) {
        const double v = h[static_cast<std::size_t>(tri[k]) - first_new[m]];
        mean += v / 3;
        square += v * v / 3;
      }
      sum_a += w;
      sum_h += w * mean;
      sum_hh += w * square;
    }
    mesh.triangles = std::move(triangles);
    mesh.labels = std::move(labels);
  }
  if (!(sum_a > 0)) return stats;
  const double mean = sum_h / sum_a;
  const double field_rms = std::sqrt(std::max(0.0, sum_hh / sum_a - mean * mean));
  stats.scale = options.rms_m / std::max(field_rms, kMinFieldRms);
  // Displace: y += (h - mean) scale, faded towards open edges.
  double sum_dd = 0, area_d = 0;
  for (std::size_t m = 0; m < scene->meshes.size(); ++m) {
    if (!has_ground[m]) continue;
    Mesh& mesh = scene->meshes[m];
    const std::vector<double>& h = heights[m];
    std::vector<double> d(h.size());
    for (std::size_t i = 0; i < h.size(); ++i) {
      Eigen::Vector3f& p = mesh.vertices[first_new[m] + i];
      d[i] = (h[i] - mean) * stats.scale * open.Weight(p.x(), p.z());
      p.y() = static_cast<float>(static_cast<double>(p.y()) + d[i]);
      stats.max_abs_m = std::max(stats.max_abs_m, std::abs(d[i]));
    }
    for (const Eigen::Vector3i& tri : mesh.triangles) {
      if (static_cast<std::size_t>(tri[0]) < first_new[m]) continue;
      const Eigen::Vector3f& a = mesh.vertices[static_cast<std::size_t>(tri[0])];
      const Eigen::Vector3f& b = mesh.vertices[static_cast<std::size_t>(tri[1])];
      const Eigen::Vector3f& c = mesh.vertices[static_cast<std::size_t>(tri[2])];
      const double w = std::abs((static_cast<double>(b.x()) - a.x()) * (c.z() - a.z()) -
                                (static_cast<double>(c.x()) - a.x()) * (b.z() - a.z())) /
                       2;
      double square = 0;
      for (int k = 0; k < 3; ++k) {
        const double v = d[static_cast<std::size_t>(tri[k]) - first_new[m]];
        square += v * v / 3;
      }
      sum_dd += w * square;
      area_d += w;
    }
  }
  stats.rms_m = area_d > 0 ? std::sqrt(sum_dd / area_d) : 0;
  return stats;
}

}  // namespace floorbench::sim
