#include "sim/scene.h"

namespace floorbench::sim {

std::size_t Scene::TriangleCount() const {
  std::size_t count = 0;
  for (const Mesh& mesh : meshes) count += mesh.triangles.size();
  return count;
}

}  // namespace floorbench::sim
