// Small meshes for simulator tests and benchmarks.
#pragma once

#include <Eigen/Core>

#include "sim/scene.h"

namespace floorbench::test {

// A quad a-b-c-d as two triangles with one label.
inline sim::Mesh Quad(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
                      const Eigen::Vector3f& d, Label label) {
  sim::Mesh mesh;
  mesh.vertices = {a, b, c, d};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  mesh.labels = {label, label};
  return mesh;
}

// A level ground square at y = 0 from -half to +half in x and z.
inline sim::Mesh Floor(float half) {
  return Quad({-half, 0, -half}, {half, 0, -half}, {half, 0, half}, {-half, 0, half},
              Label::kGround);
}

// Appends an axis-aligned box (12 triangles) with one label to `mesh`.
inline void AppendBox(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, Label label,
                      sim::Mesh* mesh) {
  const int base = static_cast<int>(mesh->vertices.size());
  for (int i = 0; i < 8; ++i) {
    mesh->vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(),
                                i & 4 ? hi.z() : lo.z());
  }
  const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1},
                           {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  for (const auto& f : faces) {
    mesh->triangles.emplace_back(base + f[0], base + f[1], base + f[2]);
    mesh->triangles.emplace_back(base + f[0], base + f[2], base + f[3]);
    mesh->labels.push_back(label);
    mesh->labels.push_back(label);
  }
}

inline sim::Mesh Box(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, Label label) {
  sim::Mesh mesh;
  AppendBox(lo, hi, label, &mesh);
  return mesh;
}

}  // namespace floorbench::test
