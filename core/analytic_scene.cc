#include "core/analytic_scene.h"

#include <cmath>
#include <limits>
#include <random>

namespace floorbench {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Slab test: entry and exit ray parameters of an axis-aligned box, or false if missed.
bool Slabs(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
           const Eigen::Vector3d& hi, double* t_in, double* t_out) {
  double t0 = -kInf, t1 = kInf;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-15) {
      if (o[i] < lo[i] || o[i] > hi[i]) return false;
      continue;
    }
    double a = (lo[i] - o[i]) / d[i], b = (hi[i] - o[i]) / d[i];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  *t_in = t0;
  *t_out = t1;
  return t1 >= t0;
}

struct Hit {
  double t = kInf;
  Label label = Label::kInvalid;
};

Hit CastRay(const AnalyticScene& scene, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  Hit hit;
  auto offer = [&](double t, Label label) {
    if (t > 1e-9 && t < hit.t) hit = {t, label};
  };
  if (d.y() < 0) {  // the floor, unless the ray falls into a pit
    const double t = -o.y() / d.y();
    const Eigen::Vector3d p = o + t * d;
    bool in_pit = false;
    for (const AnalyticPit& pit : scene.pits) {
      if (p.x() < pit.x0 || p.x() > pit.x1 || p.z() < pit.z0 || p.z() > pit.z1) continue;
      in_pit = true;
      double t_in, t_out;
      const Eigen::Vector3d lo(pit.x0, -pit.depth_m, pit.z0), hi(pit.x1, 0.0, pit.z1);
      if (Slabs(o, d, lo, hi, &t_in, &t_out)) offer(t_out, Label::kDropOff);
    }
    if (!in_pit) offer(t, Label::kGround);
  }
  for (const AnalyticBox& box : scene.boxes) {
    double t_in, t_out;
    if (Slabs(o, d, box.min, box.max, &t_in, &t_out)) offer(t_in, Label::kObstacle);
  }
  if (scene.has_wall && std::abs(d.z()) > 1e-15) {
    const double t = (scene.wall_z_m - o.z()) / d.z();
    if (o.y() + t * d.y() >= -1e-9) offer(t, Label::kObstacle);
  }
  return hit;
}

}  // namespace

AnalyticFrame RenderAnalytic(const AnalyticScene& scene, const CameraPose& pose,
                             const CameraIntrinsics& k) {
  AnalyticFrame frame;
  frame.depth = DepthImage(k.height, k.width, 0.f);
  frame.labels = LabelImage(k.height, k.width, ToByte(Label::kInvalid));
  const Eigen::Isometry3d world_from_camera = pose.WorldFromCamera();
  const Eigen::Vector3d origin = world_from_camera.translation();
  for (int v = 0; v < k.height; ++v) {
    for (int u = 0; u < k.width; ++u) {
      // A camera ray with z = 1 makes the ray parameter equal to the z-depth.
      const Eigen::Vector3d dir = world_from_camera.linear() * k.Ray(u, v);
      const Hit hit = CastRay(scene, origin, dir);
      if (hit.label == Label::kInvalid) continue;
      frame.labels(v, u) = ToByte(hit.label);
      if (hit.t >= scene.min_range_m && hit.t <= scene.max_range_m) {
        frame.depth(v, u) = static_cast<float>(hit.t);
      }
    }
  }
  for (const cv::Rect& patch : scene.invalid_patches) {
    const cv::Rect clipped = patch & cv::Rect(0, 0, k.width, k.height);
    frame.depth(clipped).setTo(0.f);
  }
  return frame;
}

void AddKinectNoise(const KinectNoiseOptions& options, const CameraIntrinsics& k,
                    DepthImage* depth) {
  std::mt19937 rng(options.seed);
  std::normal_distribution<double> noise(0.0, options.sigma_disparity_px);
  const double fb = k.fx * options.sensor.baseline_m;
  for (int v = 0; v < depth->rows; ++v) {
    for (int u = 0; u < depth->cols; ++u) {
      float& z = (*depth)(v, u);
      if (!(z > 0.f)) continue;
      double d = fb / z + (options.sigma_disparity_px > 0 ? noise(rng) : 0.0);
      if (options.quantize) {
        d = std::round(d * options.sensor.disparity_subpixel) / options.sensor.disparity_subpixel;
      }
      z = d > 0 ? static_cast<float>(fb / d) : 0.f;
    }
  }
}

AnalyticScene DemoScene() {
  AnalyticScene scene;
  scene.boxes = {
      {{-0.9, 0.0, 1.6}, {-0.5, 0.35, 2.0}},  // small box, left
      {{0.3, 0.0, 2.2}, {0.9, 0.6, 2.7}},     // larger box, right
      {{-0.2, 0.0, 3.0}, {0.1, 0.15, 3.3}},   // low box, far
  };
  scene.pits = {{-0.3, 0.2, 1.2, 1.6, 0.3}};
  scene.has_wall = true;
  scene.wall_z_m = 4.2;
  scene.invalid_patches = {{40, 400, 60, 40}, {500, 300, 30, 50}};
  return scene;
}

}  // namespace floorbench
