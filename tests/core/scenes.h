// Analytic test frames shared by the core suites.
#pragma once

#include "core/analytic_scene.h"
#include "core/metrics.h"

namespace floorbench::test {

// Boxes on the floor, a pit and a far wall, placed so that a camera at the origin sees them.
inline AnalyticScene ClutteredRoom(bool wall = true) {
  AnalyticScene scene;
  scene.boxes = {{{-0.7, 0.0, 1.5}, {-0.35, 0.3, 1.8}},
                 {{0.25, 0.0, 2.1}, {0.7, 0.45, 2.5}},
                 {{-0.3, 0.0, 2.9}, {0.0, 0.12, 3.2}}};
  scene.pits = {{0.1, 0.5, 1.1, 1.4, 0.25}};
  scene.has_wall = wall;
  scene.wall_z_m = 3.6;
  return scene;
}

inline AnalyticScene FloorOnly() { return AnalyticScene{}; }

inline double Accuracy(const LabelImage& predicted, const LabelImage& truth) {
  return ScoreLabels(predicted, truth).Accuracy();
}

}  // namespace floorbench::test
