#include "render/mesh_faces.h"

#include <algorithm>
#include <cmath>

namespace vol2 {

MeshFaces MeshFaces::of(const std::vector<TriangleMesh>& meshes) {
  MeshFaces out;
  std::size_t count = 0;
  for (const TriangleMesh& m : meshes) count += m.triangles.size();
  out.faces.reserve(count);
  for (const TriangleMesh& mesh : meshes) {
    const float opacity = std::clamp(mesh.opacity, 0.0f, 1.0f);
    if (!(opacity > 0)) continue;
    const std::size_t n = mesh.vertices.size();
    for (const glm::uvec3& t : mesh.triangles) {
      if (t.x >= n || t.y >= n || t.z >= n) continue;
      const glm::vec3 a = mesh.vertices[t.x], e1 = mesh.vertices[t.y] - a, e2 = mesh.vertices[t.z] - a;
      const glm::vec3 normal = glm::cross(e1, e2);
      const float area = glm::length(normal);
      if (!(area > 0) || !std::isfinite(area)) continue;  // degenerate or not finite: draws nothing
      out.faces.push_back({a, e1, e2, normal / area, mesh.color, opacity});
    }
  }
  return out;
}

}  // namespace vol2
