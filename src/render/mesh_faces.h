#pragma once
// The triangles of a frame's meshes as ray setup tests them, in world space:
// what does not change with the view, made once while the meshes stay (the
// renderer's field keeps the last, shared by its casters), so that a frame
// only lights each face and bins it on the screen.
#include <vector>

#include <glm/glm.hpp>

#include "render/keep_last.h"
#include "vol2/geometry.h"

namespace vol2 {

struct MeshFaces {
  struct Face {
    glm::vec3 a, e1, e2;  // a, b - a, c - a
    glm::vec3 normal;     // unit
    glm::vec3 colour;
    float opacity;        // in (0, 1]
  };
  // the triangles that draw, mesh after mesh in order: indices in range, not
  // degenerate, finite, of a mesh that is not transparent
  std::vector<Face> faces;

  static MeshFaces of(const std::vector<TriangleMesh>& meshes);
};

using MeshFacesCache = KeepLast<std::vector<TriangleMesh>, MeshFaces>;

}  // namespace vol2
