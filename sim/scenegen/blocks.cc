// The scene generator's geometry: every block as labelled parts in the world frame, floors cut
// around the openings of stairs and pits, scatter blocks placed from the seed.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <utility>
#include <variant>

#include "sim/scenegen/internal.h"

namespace floorbench::sim::scenegen {
namespace {

using Eigen::Vector3d;

Eigen::Isometry3d Pose(const Vector3d& position, double yaw_deg) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translate(position);
  pose.rotate(Eigen::AngleAxisd(yaw_deg * kRadPerDeg, Vector3d::UnitY()));
  return pose;
}

// The driving surface is at floor_y: a horizontal surface there is ground, one below it a
// drop-off, one above it an obstacle.
Label SurfaceLabel(double y, double floor_y) {
  if (std::abs(y - floor_y) <= kFloorToleranceM) return Label::kGround;
  return y < floor_y ? Label::kDropOff : Label::kObstacle;
}

// A solid object is an obstacle unless it lies wholly below the driving surface.
Label SolidLabel(double top_y, double floor_y) {
  return top_y < floor_y - kFloorToleranceM ? Label::kDropOff : Label::kObstacle;
}

// An axis-aligned rectangle of the floor (world x, z) at height y.
struct Rect {
  double x0, z0, x1, z1, y;
};

// The floor rectangle minus the openings: a grid on every opening edge, its free cells merged
// into strips along x, and strips of equal extent merged along z.
std::vector<Rect> FloorPieces(const Rect& floor, const std::vector<Rect>& openings) {
  std::vector<Rect> holes;
  std::vector<double> xs{floor.x0, floor.x1}, zs{floor.z0, floor.z1};
  for (const Rect& o : openings) {
    if (std::abs(o.y - floor.y) > kFloorToleranceM) continue;
    const Rect c{std::max(o.x0, floor.x0), std::max(o.z0, floor.z0), std::min(o.x1, floor.x1),
                 std::min(o.z1, floor.z1), floor.y};
    if (c.x0 >= c.x1 || c.z0 >= c.z1) continue;
    holes.push_back(c);
    xs.insert(xs.end(), {c.x0, c.x1});
    zs.insert(zs.end(), {c.z0, c.z1});
  }
  for (auto* v : {&xs, &zs}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
  }
  auto covered = [&](double x, double z) {
    return std::any_of(holes.begin(), holes.end(),
                       [&](const Rect& h) { return x > h.x0 && x < h.x1 && z > h.z0 && z < h.z1; });
  };
  std::vector<Rect> pieces;
  std::map<std::pair<double, double>, std::size_t> open;  // strips reaching the current band
  for (std::size_t j = 0; j + 1 < zs.size(); ++j) {
    std::map<std::pair<double, double>, std::size_t> next;
    const double zc = 0.5 * (zs[j] + zs[j + 1]);
    for (std::size_t i = 0; i + 1 < xs.size();) {
      if (covered(0.5 * (xs[i] + xs[i + 1]), zc)) {
        ++i;
        continue;
      }
      std::size_t k = i + 1;
      while (k + 1 < xs.size() && !covered(0.5 * (xs[k] + xs[k + 1]), zc)) ++k;
      const std::pair<double, double> span{xs[i], xs[k]};
      const auto it = open.find(span);
      if (it != open.end()) {
        pieces[it->second].z1 = zs[j + 1];
        next[span] = it->second;
      } else {
        next[span] = pieces.size();
        pieces.push_back({xs[i], zs[j], xs[k], zs[j + 1], floor.y});
      }
      i = k;
    }
    open = std::move(next);
  }
  return pieces;
}

class Builder {
 public:
  Builder(const SceneSpec& spec, std::uint64_t seed) : spec_(spec), seed_(seed) {
    for (const Block& block : spec.objects) {
      std::visit(
          [&](const auto& b) {
            Opening(b);
            Occupy(b);
          },
          block);
    }
  }

  std::vector<Part> Build(int* placed) {
    for (const Block& block : spec_.objects) std::visit([&](const auto& b) { Add(b); }, block);
    if (placed != nullptr) *placed = placed_;
    return std::move(parts_);
  }

 private:
  // --- Openings in the floor ---

  void Opening(const BlockBase&) {}

  void Opening(const StairsDownBlock& b) {
    const Eigen::Isometry3d pose = Pose(b.position, b.yaw_deg);
    const double length = b.steps * b.run_m;
    AddOpening(pose * Vector3d(-b.width_m / 2, 0, 0), pose * Vector3d(b.width_m / 2, 0, length),
               b.position.y());
  }

  void Opening(const PitBlock& b) { AddOpening(PitLow(b), PitHigh(b), b.position.y()); }

  void AddOpening(const Vector3d& a, const Vector3d& c, double y) {
    // Multiples of 90 degrees leave round-off: snap to 0.1 mm so edges meet the floor grid.
    auto snap = [](double v) { return std::round(v * 1e4) / 1e4; };
    openings_.push_back({snap(std::min(a.x(), c.x())), snap(std::min(a.z(), c.z())),
                         snap(std::max(a.x(), c.x())), snap(std::max(a.z(), c.z())), y});
  }

  static Vector3d PitLow(const PitBlock& b) {
    return b.position - Vector3d(b.size.x() / 2, 0, b.size.y() / 2);
  }
  static Vector3d PitHigh(const PitBlock& b) {
    return b.position + Vector3d(b.size.x() / 2, 0, b.size.y() / 2);
  }

  // --- Footprints on the floor, which scattered objects keep clear of ---

  struct Footprint {
    Eigen::Isometry3d local_from_world;
    double x0, z0, x1, z1;  // local
  };

  void AddFootprint(const Eigen::Isometry3d& pose, double x0, double z0, double x1, double z1) {
    footprints_.push_back({pose.inverse(), x0, z0, x1, z1});
  }
  void Centred(const Vector3d& position, double yaw_deg, double sx, double sz) {
    AddFootprint(Pose(position, yaw_deg), -sx / 2, -sz / 2, sx / 2, sz / 2);
  }

  void Occupy(const BlockBase&) {}  // floors, rooms, scatter
  void Occupy(const BoxBlock& b) { Centred(b.position, b.yaw_deg, b.size.x(), b.size.z()); }
  void Occupy(const CylinderBlock& b) { Centred(b.position, 0, 2 * b.radius_m, 2 * b.radius_m); }
  void Occupy(const TableBlock& b) {
    Centred(b.position, b.yaw_deg, b.top_size.x(), b.top_size.y());
  }
  void Occupy(const ChairBlock& b) {
    Centred(b.position, b.yaw_deg, b.seat_size.x(), b.seat_size.y());
  }
  void Occupy(const StairsDownBlock& b) {
    AddFootprint(Pose(b.position, b.yaw_deg), -b.width_m / 2, 0, b.width_m / 2, b.steps * b.run_m);
  }
  void Occupy(const PitBlock& b) { Centred(b.position, 0, b.size.x(), b.size.y()); }
  void Occupy(const RampBlock& b) {
    AddFootprint(Pose(b.position, b.yaw_deg), -b.width_m / 2, 0, b.width_m / 2, b.length_m);
  }
  void Occupy(const CorridorBlock& b) {
    const double w = b.width_m / 2, t = b.wall_thickness_m;
    AddFootprint(Pose(b.position, b.yaw_deg), w, 0, w + t, b.length_m);
    AddFootprint(Pose(b.position, b.yaw_deg), -w - t, 0, -w, b.length_m);
  }
  void Occupy(const WallBlock& b) {
    AddFootprint(Pose(b.position, b.yaw_deg), -b.width_m / 2, 0, b.width_m / 2, b.thickness_m);
  }
  void Occupy(const RugBlock& b) { Centred(b.position, b.yaw_deg, b.size.x(), b.size.y()); }
  void Occupy(const CheckerboardBlock& b) {
    Centred(b.position, b.yaw_deg, b.cols * b.square_m + 2 * b.margin_m,
            b.rows * b.square_m + 2 * b.margin_m);
  }

  // Distance on the floor from (x, z) to the nearest footprint (0 inside one).
  double Clearance(double x, double z) const {
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& f : footprints_) {
      const Vector3d p = f.local_from_world * Vector3d(x, 0, z);
      const double dx = std::max({f.x0 - p.x(), 0.0, p.x() - f.x1});
      const double dz = std::max({f.z0 - p.z(), 0.0, p.z() - f.z1});
      nearest = std::min(nearest, std::hypot(dx, dz));
    }
    return nearest;
  }

  // --- Parts ---

  Part& NewPart(const BlockBase& b, const char* type, const std::string& part, Label label,
                const PartLook& look) {
    Part p;
    p.name = b.name + "/" + part;
    p.object = b.name;
    p.type = type;
    p.label = label;
    p.look = look;
    parts_.push_back(std::move(p));
    return parts_.back();
  }

  static PartLook Look(const LookSpec& look, const BlockBase& b) {
    PartLook out;
    if (look.texture != "plain") out.texture.kind = look.texture;
    out.texture.color = look.color;
    out.color = look.color;
    if (b.material != "default") out.sensor = b.material;
    return out;
  }

  void AddFloor(const FloorBlock& b, const char* type) {
    const Rect floor{b.center.x() - b.size.x() / 2, b.center.y() - b.size.y() / 2,
                     b.center.x() + b.size.x() / 2, b.center.y() + b.size.y() / 2, b.y};
    MeshBuilder m(Eigen::Isometry3d::Identity(), b.look.texture_size_m);
    for (const Rect& r : FloorPieces(floor, openings_)) UpQuad(&m, r.x0, r.z0, r.x1, r.z1, b.y);
    NewPart(b, type, "floor", SurfaceLabel(b.y, spec_.floor_y), Look(b.look, b)).mesh = m.Take();
  }

  static void UpQuad(MeshBuilder* m, double x0, double z0, double x1, double z1, double y) {
    m->Quad({x0, y, z0}, {x0, y, z1}, {x1, y, z1}, {x1, y, z0});
  }

  void Add(const FloorBlock& b) { AddFloor(b, FloorBlock::kType); }

  void Add(const RoomBlock& b) {
    AddFloor(b, RoomBlock::kType);
    const double x0 = b.center.x() - b.size.x() / 2, x1 = b.center.x() + b.size.x() / 2;
    const double z0 = b.center.y() - b.size.y() / 2, z1 = b.center.y() + b.size.y() / 2;
    const double t = b.wall_thickness_m, y = b.y, top = b.y + b.wall_height_m;
    MeshBuilder m(Eigen::Isometry3d::Identity(), b.wall_look.texture_size_m);
    m.Box({x0 - t, y, z0 - t}, {x1 + t, top, z0}, false);
    m.Box({x0 - t, y, z1}, {x1 + t, top, z1 + t}, false);
    m.Box({x0 - t, y, z0}, {x0, top, z1}, false);
    m.Box({x1, y, z0}, {x1 + t, top, z1}, false);
    NewPart(b, RoomBlock::kType, "walls", SolidLabel(top, spec_.floor_y), Look(b.wall_look, b))
        .mesh = m.Take();
    if (!b.ceiling) return;
    MeshBuilder c(Eigen::Isometry3d::Identity(), b.wall_look.texture_size_m);
    c.Quad({x0, top, z0}, {x1, top, z0}, {x1, top, z1}, {x0, top, z1});  // facing down
    NewPart(b, RoomBlock::kType, "ceiling", SolidLabel(top, spec_.floor_y), Look(b.wall_look, b))
        .mesh = c.Take();
  }

  void AddBox(const BoxBlock& b, const char* type) {
    MeshBuilder m(Pose(b.position, b.yaw_deg), b.look.texture_size_m);
    const Vector3d half(b.size.x() / 2, 0, b.size.z() / 2);
    m.Box(-half, half + Vector3d(0, b.size.y(), 0));
    const double top = b.position.y() + b.size.y();
    NewPart(b, type, "body", SolidLabel(top, spec_.floor_y), Look(b.look, b)).mesh = m.Take();
  }

  void Add(const BoxBlock& b) { AddBox(b, BoxBlock::kType); }
  void Add(const PlatformBlock& b) { AddBox(b, PlatformBlock::kType); }

  void Add(const CylinderBlock& b) {
    MeshBuilder m(Pose(b.position, 0), b.look.texture_size_m);
    m.Cylinder(b.radius_m, b.height_m, kCylinderSegments);
    const double top = b.position.y() + b.height_m;
    NewPart(b, CylinderBlock::kType, "body", SolidLabel(top, spec_.floor_y), Look(b.look, b)).mesh =
        m.Take();
  }

  // The top face is its own part: at floor_y it is the driving surface (ground) and the rest of
  // the table, all below it, is a drop-off; elsewhere the whole table is an obstacle.
  void Add(const TableBlock& b) {
    const Eigen::Isometry3d pose = Pose(b.position, b.yaw_deg);
    const double hx = b.top_size.x() / 2, hz = b.top_size.y() / 2, h = b.height_m;
    const double t = b.top_thickness_m, l = b.leg_thickness_m, o = b.overhang_m;
    const double top_y = b.position.y() + h;
    const bool driven_on = SurfaceLabel(top_y, spec_.floor_y) == Label::kGround;
    MeshBuilder top(pose, b.look.texture_size_m);
    UpQuad(&top, -hx, -hz, hx, hz, h);
    NewPart(b, TableBlock::kType, "top",
            driven_on ? Label::kGround : SolidLabel(top_y, spec_.floor_y), Look(b.look, b))
        .mesh = top.Take();
    MeshBuilder body(pose, b.look.texture_size_m);
    body.Box({-hx, h - t, -hz}, {hx, h, hz}, true, false);
    for (const double sx : {-1.0, 1.0}) {
      for (const double sz : {-1.0, 1.0}) {
        const double cx = sx * (hx - o - l / 2), cz = sz * (hz - o - l / 2);
        body.Box({cx - l / 2, 0, cz - l / 2}, {cx + l / 2, h - t, cz + l / 2}, false);
      }
    }
    NewPart(b, TableBlock::kType, "body",
            driven_on ? Label::kDropOff : SolidLabel(top_y, spec_.floor_y), Look(b.look, b))
        .mesh = body.Take();
  }

  void Add(const ChairBlock& b) {
    MeshBuilder m(Pose(b.position, b.yaw_deg), b.look.texture_size_m);
    const double hx = b.seat_size.x() / 2, hz = b.seat_size.y() / 2, l = b.leg_thickness_m;
    const double seat = b.seat_height_m, under = seat - b.seat_thickness_m;
    const double top = seat + b.back_height_m;
    m.Box({-hx, under, -hz}, {hx, seat, hz});
    for (const double sx : {-1.0, 1.0}) {
      const double x0 = sx < 0 ? -hx : hx - l;
      m.Box({x0, 0, hz - l}, {x0 + l, under, hz}, false);  // front leg
      m.Box({x0, 0, -hz}, {x0 + l, top, -hz + l}, false);  // back leg and post
    }
    m.Box({-hx + l, seat + 0.4 * b.back_height_m, -hz}, {hx - l, top, -hz + l});
    NewPart(b, ChairBlock::kType, "body", SolidLabel(b.position.y() + top, spec_.floor_y),
            Look(b.look, b))
        .mesh = m.Take();
  }

  // Treads, risers, the stairwell's side walls and its end wall: all below the floor, drop-off.
  void Add(const StairsDownBlock& b) {
    MeshBuilder m(Pose(b.position, b.yaw_deg), b.look.texture_size_m);
    const double w = b.width_m / 2, rise = b.rise_m, run = b.run_m;
    for (int i = 0; i < b.steps; ++i) {
      const double z0 = i * run, z1 = (i + 1) * run, y0 = -i * rise, y1 = -(i + 1) * rise;
      m.Quad({-w, y1, z0}, {-w, y0, z0}, {w, y0, z0}, {w, y1, z0});  // riser, facing -z
      UpQuad(&m, -w, z0, w, z1, y1);                                 // tread
      m.Quad({-w, y1, z0}, {-w, 0, z0}, {-w, 0, z1}, {-w, y1, z1});  // left wall, facing +x
      m.Quad({w, y1, z0}, {w, y1, z1}, {w, 0, z1}, {w, 0, z0});      // right wall, facing -x
    }
    const double end = b.steps * run, bottom = -b.steps * rise;
    m.Quad({-w, bottom, end}, {-w, 0, end}, {w, 0, end}, {w, bottom, end});
    NewPart(b, StairsDownBlock::kType, "steps", Label::kDropOff, Look(b.look, b)).mesh = m.Take();
  }

  void AddPit(const PitBlock& b, const char* type) {
    MeshBuilder m(Eigen::Isometry3d::Identity(), b.look.texture_size_m);
    const Vector3d lo = PitLow(b), hi = PitHigh(b);
    const double x0 = lo.x(), x1 = hi.x(), z0 = lo.z(), z1 = hi.z();
    const double top = b.position.y(), bottom = top - b.depth_m;
    m.Quad({x0, bottom, z0}, {x0, top, z0}, {x0, top, z1}, {x0, bottom, z1});  // facing +x
    m.Quad({x1, bottom, z0}, {x1, bottom, z1}, {x1, top, z1}, {x1, top, z0});  // facing -x
    m.Quad({x0, bottom, z0}, {x1, bottom, z0}, {x1, top, z0}, {x0, top, z0});  // facing +z
    m.Quad({x0, bottom, z1}, {x0, top, z1}, {x1, top, z1}, {x1, bottom, z1});  // facing -z
    UpQuad(&m, x0, z0, x1, z1, bottom);
    NewPart(b, type, "pit", Label::kDropOff, Look(b.look, b)).mesh = m.Take();
  }

  void Add(const PitBlock& b) { AddPit(b, PitBlock::kType); }
  void Add(const HoleBlock& b) { AddPit(b, HoleBlock::kType); }

  void Add(const RampBlock& b) {
    const Eigen::Isometry3d pose = Pose(b.position, b.yaw_deg);
    const double w = b.width_m / 2, l = b.length_m, r = b.rise_m;
    MeshBuilder surface(pose, b.look.texture_size_m);
    surface.Quad({-w, 0, 0}, {-w, r, l}, {w, r, l}, {w, 0, 0});
    NewPart(b, RampBlock::kType, "surface", b.label, Look(b.look, b)).mesh = surface.Take();
    MeshBuilder sides(pose, b.look.texture_size_m);
    sides.Triangle({-w, 0, 0}, {-w, 0, l}, {-w, r, l});
    sides.Triangle({w, 0, 0}, {w, r, l}, {w, 0, l});
    sides.Quad({-w, 0, l}, {w, 0, l}, {w, r, l}, {-w, r, l});
    NewPart(b, RampBlock::kType, "sides", SolidLabel(b.position.y() + r, spec_.floor_y),
            Look(b.look, b))
        .mesh = sides.Take();
  }

  void Add(const CorridorBlock& b) {
    MeshBuilder m(Pose(b.position, b.yaw_deg), b.look.texture_size_m);
    const double w = b.width_m / 2, t = b.wall_thickness_m, h = b.wall_height_m;
    m.Box({w, 0, 0}, {w + t, h, b.length_m}, false);
    m.Box({-w - t, 0, 0}, {-w, h, b.length_m}, false);
    NewPart(b, CorridorBlock::kType, "walls", SolidLabel(b.position.y() + h, spec_.floor_y),
            Look(b.look, b))
        .mesh = m.Take();
  }

  void Add(const WallBlock& b) {
    MeshBuilder m(Pose(b.position, b.yaw_deg), b.look.texture_size_m);
    m.Box({-b.width_m / 2, 0, 0}, {b.width_m / 2, b.height_m, b.thickness_m}, false);
    NewPart(b, WallBlock::kType, "body", SolidLabel(b.position.y() + b.height_m, spec_.floor_y),
            Look(b.look, b))
        .mesh = m.Take();
  }

  void Add(const RugBlock& b) {
    MeshBuilder m(Pose(b.position, b.yaw_deg), b.look.texture_size_m);
    const Vector3d half(b.size.x() / 2, 0, b.size.y() / 2);
    m.Box(-half, half + Vector3d(0, b.thickness_m, 0), false);
    NewPart(b, RugBlock::kType, "rug", SurfaceLabel(b.position.y() + b.thickness_m, spec_.floor_y),
            Look(b.look, b))
        .mesh = m.Take();
  }

  // The squares' face maps exactly onto the board texture (u along local x, v along local z);
  // the white margin and the mat's edges are a plain part.
  void Add(const CheckerboardBlock& b) {
    const Eigen::Isometry3d pose = Pose(b.position, b.yaw_deg);
    const double hx = b.cols * b.square_m / 2, hz = b.rows * b.square_m / 2;
    const double t = b.thickness_m, mg = b.margin_m;
    const Label label = SurfaceLabel(b.position.y() + t, spec_.floor_y);
    const std::string sensor = b.material == "default" ? "" : b.material;
    PartLook board;
    board.texture.kind = "board";
    board.texture.rows = b.rows;
    board.texture.cols = b.cols;
    board.sensor = sensor;
    MeshBuilder squares(pose, 1.0);
    const Eigen::Vector2f uvs[4] = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
    squares.QuadWithUvs({-hx, t, -hz}, {-hx, t, hz}, {hx, t, hz}, {hx, t, -hz}, uvs);
    NewPart(b, CheckerboardBlock::kType, "squares", label, board).mesh = squares.Take();
    PartLook white;
    white.sensor = sensor;
    MeshBuilder frame(pose, 1.0);
    if (mg > 0) {
      UpQuad(&frame, -hx - mg, -hz - mg, hx + mg, -hz, t);
      UpQuad(&frame, -hx - mg, hz, hx + mg, hz + mg, t);
      UpQuad(&frame, -hx - mg, -hz, -hx, hz, t);
      UpQuad(&frame, hx, -hz, hx + mg, hz, t);
    }
    frame.Box({-hx - mg, 0, -hz - mg}, {hx + mg, t, hz + mg}, false, false);
    NewPart(b, CheckerboardBlock::kType, "margin", label, white).mesh = frame.Take();
  }

  // Boxes and cylinders at random in the area: up to 100 tries each, so a crowded area gets
  // fewer than asked (GeneratedScene::scattered says how many).
  void Add(const ScatterBlock& s) {
    static const Vector3d kPalette[4] = {
        {0.62, 0.47, 0.31}, {0.80, 0.78, 0.70}, {0.25, 0.42, 0.58}, {0.70, 0.30, 0.22}};
    Random rng(seed_, "scatter/" + s.name);
    int placed = 0;
    const double x0 = s.area[0], z0 = s.area[1], x1 = s.area[2], z1 = s.area[3];
    for (int i = 0; i < s.count; ++i) {
      for (int attempt = 0; attempt < 100; ++attempt) {
        const std::string& kind =
            s.kinds[static_cast<std::size_t>(rng.Int(static_cast<int>(s.kinds.size())))];
        const double a = rng.Uniform(s.size_min_m, s.size_max_m);
        const double c = rng.Uniform(s.size_min_m, s.size_max_m);
        const double height = rng.Uniform(s.height_min_m, s.height_max_m);
        const double yaw = std::round(rng.Uniform(0, 180));
        const double x = rng.Uniform(x0, x1), z = rng.Uniform(z0, z1);
        const double pick = rng.Uniform();
        const int color = rng.Int(4);
        const bool box = kind == "box";
        const double r = box ? 0.5 * std::hypot(a, c) : 0.5 * a;
        if (std::hypot(x, z) < s.keep_clear_m + r || Clearance(x, z) < r + s.min_gap_m) continue;
        BlockBase base;
        base.name = s.name + "/" + std::to_string(placed++);
        base.material = pick < s.absorbing_fraction                         ? "absorbing"
                        : pick < s.absorbing_fraction + s.specular_fraction ? "specular"
                                                                            : s.material;
        LookSpec look{s.texture, kPalette[color], DefaultTextureSize(s.texture)};
        if (base.material == "absorbing") look.color = {0.06, 0.06, 0.07};           // black cloth
        if (base.material == "specular") look = {"plain", {0.78, 0.79, 0.82}, 1.0};  // metal
        const Vector3d position(x, spec_.floor_y, z);
        if (box) {
          BoxBlock b;
          static_cast<BlockBase&>(b) = base;
          b.look = look;
          b.position = position;
          b.size = {a, height, c};
          b.yaw_deg = yaw;
          AddBox(b, ScatterBlock::kType);
          Occupy(b);
        } else {
          CylinderBlock b;
          static_cast<BlockBase&>(b) = base;
          b.look = look;
          b.position = position;
          b.radius_m = 0.5 * a;
          b.height_m = height;
          Add(b);
          parts_.back().type = ScatterBlock::kType;
          Occupy(b);
        }
        ++placed_;
        break;
      }
    }
  }

  const SceneSpec& spec_;
  std::uint64_t seed_;
  std::vector<Rect> openings_;
  std::vector<Footprint> footprints_;
  std::vector<Part> parts_;
  int placed_ = 0;
};

}  // namespace

// --- MeshBuilder ---------------------------------------------------------------------------

MeshBuilder::MeshBuilder(const Eigen::Isometry3d& world_from_local, double texture_size_m)
    : world_from_local_(world_from_local),
      texture_size_m_(texture_size_m > 0 ? texture_size_m : 1.0) {}

Eigen::Vector2f MeshBuilder::Uv(const Vector3d& p, const Vector3d& n) const {
  const double s = texture_size_m_;
  if (std::abs(n.y()) >= 0.7) return Eigen::Vector2d(-p.x() / s, -p.z() / s).cast<float>();
  // Seen from the front (looking along -n with y up), the viewer's right is (-n) x y.
  const Vector3d right = Vector3d(n.z(), 0, -n.x()).normalized();
  return Eigen::Vector2d(p.dot(right) / s, -p.y() / s).cast<float>();
}

std::uint32_t MeshBuilder::Vertex(const Vector3d& p, const Vector3d& n, const Eigen::Vector2f& uv) {
  mesh_.positions.push_back(p.cast<float>());
  mesh_.normals.push_back(n.cast<float>());
  mesh_.uvs.push_back(uv);
  return static_cast<std::uint32_t>(mesh_.positions.size() - 1);
}

void MeshBuilder::QuadWithUvs(const Vector3d& a, const Vector3d& b, const Vector3d& c,
                              const Vector3d& d, const Eigen::Vector2f uv[4]) {
  const Vector3d p[4] = {world_from_local_ * a, world_from_local_ * b, world_from_local_ * c,
                         world_from_local_ * d};
  const Vector3d n = (p[1] - p[0]).cross(p[2] - p[0]).normalized();
  std::uint32_t v[4];
  for (int i = 0; i < 4; ++i) v[i] = Vertex(p[i], n, uv[i]);
  mesh_.indices.insert(mesh_.indices.end(), {v[0], v[1], v[2], v[0], v[2], v[3]});
}

void MeshBuilder::Quad(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& d) {
  const Vector3d pa = world_from_local_ * a, pb = world_from_local_ * b;
  const Vector3d pc = world_from_local_ * c, pd = world_from_local_ * d;
  const Vector3d n = (pb - pa).cross(pc - pa).normalized();
  const Eigen::Vector2f uv[4] = {Uv(pa, n), Uv(pb, n), Uv(pc, n), Uv(pd, n)};
  QuadWithUvs(a, b, c, d, uv);
}

void MeshBuilder::Triangle(const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  const Vector3d p[3] = {world_from_local_ * a, world_from_local_ * b, world_from_local_ * c};
  const Vector3d n = (p[1] - p[0]).cross(p[2] - p[0]).normalized();
  for (const Vector3d& q : p) mesh_.indices.push_back(Vertex(q, n, Uv(q, n)));
}

void MeshBuilder::Box(const Vector3d& lo, const Vector3d& hi, bool bottom, bool top) {
  auto at = [&](int x, int y, int z) {
    return Vector3d(x ? hi.x() : lo.x(), y ? hi.y() : lo.y(), z ? hi.z() : lo.z());
  };
  Quad(at(0, 0, 0), at(0, 0, 1), at(0, 1, 1), at(0, 1, 0));  // -x
  Quad(at(1, 0, 0), at(1, 1, 0), at(1, 1, 1), at(1, 0, 1));  // +x
  if (bottom) Quad(at(0, 0, 0), at(1, 0, 0), at(1, 0, 1), at(0, 0, 1));
  if (top) Quad(at(0, 1, 0), at(0, 1, 1), at(1, 1, 1), at(1, 1, 0));
  Quad(at(0, 0, 0), at(0, 1, 0), at(1, 1, 0), at(1, 0, 0));  // -z
  Quad(at(0, 0, 1), at(1, 0, 1), at(1, 1, 1), at(0, 1, 1));  // +z
}

void MeshBuilder::Cylinder(double radius, double height, int segments) {
  const Eigen::Matrix3d rotation = world_from_local_.linear();
  const std::uint32_t first = static_cast<std::uint32_t>(mesh_.positions.size());
  for (int i = 0; i <= segments; ++i) {
    const double angle = 2 * std::numbers::pi * i / segments;
    const Vector3d radial(std::cos(angle), 0, std::sin(angle));
    const Vector3d n = rotation * radial;
    // u runs round the side at the texture's physical scale; the seam column is doubled.
    const float u = static_cast<float>(-angle * radius / texture_size_m_);
    for (const double y : {0.0, height}) {
      const Vector3d p = world_from_local_ * (radius * radial + Vector3d(0, y, 0));
      Vertex(p, n, {u, static_cast<float>(-p.y() / texture_size_m_)});
    }
  }
  for (int i = 0; i < segments; ++i) {
    const std::uint32_t b0 = first + 2 * i, t0 = b0 + 1, b1 = b0 + 2, t1 = b0 + 3;
    mesh_.indices.insert(mesh_.indices.end(), {b0, t0, t1, b0, t1, b1});
  }
  for (int i = 0; i < segments; ++i) {
    const double a0 = 2 * std::numbers::pi * i / segments;
    const double a1 = 2 * std::numbers::pi * (i + 1) / segments;
    const Vector3d p0(radius * std::cos(a0), 0, radius * std::sin(a0));
    const Vector3d p1(radius * std::cos(a1), 0, radius * std::sin(a1));
    const Vector3d up(0, height, 0);
    Triangle(up, p1 + up, p0 + up);      // top, facing +y
    Triangle(Vector3d::Zero(), p0, p1);  // bottom, facing -y
  }
}

std::vector<Part> BuildParts(const SceneSpec& spec, std::uint64_t seed, int* placed) {
  return Builder(spec, seed).Build(placed);
}

}  // namespace floorbench::sim::scenegen
