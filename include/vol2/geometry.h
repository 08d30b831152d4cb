#pragma once
// Reference geometry mixed into volume images (paper §5, Fig. 3, Plate 5),
// all in world coordinates:
//   - triangles, flat-shaded, opaque or translucent, composited with the
//     volume by the ray casters at their true depth (R4);
//   - antialiased lines, drawn by the resampler at display resolution,
//     Z-buffered against the depth of the first surface of each pixel and
//     against each other (R5);
//   - a cut plane, textured with the volume's values through a colour map,
//     that either is drawn in place in the volume or clips one side of it,
//     optionally with isocontours of a second volume (R6).
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "vol2/transfer_function.h"
#include "vol2/volume.h"

namespace vol2 {

struct TriangleMesh {
  std::string name;                   // for messages (the file it came from)
  std::vector<glm::vec3> vertices;
  std::vector<glm::uvec3> triangles;  // indices into `vertices`
  glm::vec3 color{0.9f, 0.9f, 0.9f};
  float opacity = 1;                  // 1: opaque

  template <class A> void fields(A& a) { a(name, vertices, triangles, color, opacity); }
  bool operator==(const TriangleMesh&) const = default;
};

struct LineSet {
  std::string name;
  std::vector<glm::vec3> points;
  std::vector<glm::uvec2> segments;  // indices into `points`
  glm::vec3 color{1.0f, 0.85f, 0.2f};
  float width = 1.5f;                // pixels at display resolution

  template <class A> void fields(A& a) { a(name, points, segments, color, width); }
};

// Isocontours drawn on the cut plane: lines where `values` (a second volume,
// e.g. a dose, sampled on the plane) crosses each of `levels`. The values
// come as a grid over the plane, so that the pipeline carries no second
// volume: point (i, j) of the grid lies at origin + i * uStep * u + j * vStep * v
// in the plane's own axes (CutPlane::axes).
struct PlaneContours {
  std::vector<float> levels;
  std::vector<glm::vec3> colors;  // one per level (missing: white)
  float width = 1.5f;             // pixels
  int columns = 0, rows = 0;
  glm::vec2 origin{0}, step{1};   // plane coordinates of grid point (0, 0); spacing
  std::vector<float> values;      // columns x rows, row-major

  bool empty() const { return levels.empty() || values.empty(); }
  template <class A> void fields(A& a) { a(levels, colors, width, columns, rows, origin, step, values); }
};

struct CutPlane {
  bool enabled = false;
  glm::dvec3 point{0};
  glm::dvec3 normal{0, 0, 1};  // need not be unit length
  // clip: remove the half-space the normal points into. textured: draw the
  // plane with the volume's values where it crosses the volume (with clip,
  // the cut face; without, a slice in place).
  bool clip = false;
  bool textured = true;
  float opacity = 1;
  TransferFunction colormap;  // value -> colour (its opacity is not used)
  PlaneContours contours;

  // An orthonormal basis (u, v) of the plane, the same for every node.
  void axes(glm::dvec3& u, glm::dvec3& v) const;
  template <class A> void fields(A& a) {
    a(enabled, point, normal, clip, textured, opacity, colormap.colors, colormap.opacity, contours);
  }
};

struct Geometry {
  std::vector<TriangleMesh> meshes;
  std::vector<LineSet> lines;
  CutPlane cut;

  bool empty() const { return meshes.empty() && lines.empty() && !cut.enabled; }
  std::size_t triangleCount() const;
  template <class A> void fields(A& a) { a(meshes, lines, cut); }
};

// Isocontours of `field` (a second volume, e.g. a dose) at `levels`, for the
// cut plane: its values sampled trilinearly on a grid over the part of the
// plane inside `extent`'s box (the rendered volume), about one point per
// voxel of `field` and at most 1024 per side; NaN outside `field`.
PlaneContours sampleContours(const Volume& field, const CutPlane& plane, const Volume& extent,
                             std::vector<float> levels);

// The outline (12 edges) of a volume's box of voxel centres, as placed in the
// world (an oblique volume gives an oblique box): `vol2 --box`.
LineSet volumeOutline(const Volume& volume);

}  // namespace vol2
