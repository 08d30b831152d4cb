#include "vol2/geometry.h"

#include <cmath>

namespace vol2 {

void CutPlane::axes(glm::dvec3& u, glm::dvec3& v) const {
  glm::dvec3 n = glm::normalize(normal);
  // start from the world axis least aligned with the normal: a basis that
  // turns smoothly while the plane is dragged and is the same on every node
  glm::dvec3 a = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  u = glm::normalize(a - glm::dot(a, n) * n);
  v = glm::cross(n, u);
}

std::size_t Geometry::triangleCount() const {
  std::size_t n = 0;
  for (const auto& m : meshes) n += m.triangles.size();
  return n;
}

LineSet volumeOutline(const Volume& volume) {
  LineSet box;
  box.name = "box";
  const glm::dmat4 m = volume.indexToWorld();
  // a part of a volume (an MPI rank's slices) outlines the whole
  const double z0 = volume.whole ? -volume.whole->zBegin : 0;
  const glm::dvec3 hi = glm::dvec3(volume.wholeDims() - 1) + glm::dvec3(0, 0, z0);
  for (int c = 0; c < 8; ++c) {
    glm::dvec3 p((c & 1) ? hi.x : 0, (c & 2) ? hi.y : 0, (c & 4) ? hi.z : z0);
    box.points.push_back(glm::vec3(m * glm::dvec4(p, 1)));
  }
  // corners differing in one bit share an edge
  for (unsigned a = 0; a < 8; ++a)
    for (unsigned bit = 1; bit < 8; bit <<= 1)
      if (!(a & bit)) box.segments.push_back({a, a | bit});
  return box;
}

}  // namespace vol2
