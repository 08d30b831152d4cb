// A second volume (a dose, say) sampled on the cut plane, for the plane's
// isocontours: the pipeline then carries a small grid, not a second volume.
#include <algorithm>
#include <cmath>
#include <limits>

#include "vol2/geometry.h"

namespace vol2 {

namespace {

// Physical value at an index-space point, trilinear; NaN outside the box.
double trilinearAt(const Volume& v, glm::dvec3 p) {
  const glm::dvec3 hi = glm::dvec3(v.dims - 1);
  if (!(p.x >= 0 && p.y >= 0 && p.z >= 0 && p.x <= hi.x && p.y <= hi.y && p.z <= hi.z))
    return std::numeric_limits<double>::quiet_NaN();
  glm::ivec3 i = glm::min(glm::ivec3(p), glm::max(v.dims - 2, glm::ivec3(0)));
  glm::dvec3 f = p - glm::dvec3(i);
  double sum = 0;
  for (int c = 0; c < 8; ++c) {
    glm::ivec3 q = glm::min(i + glm::ivec3(c & 1, (c >> 1) & 1, (c >> 2) & 1), v.dims - 1);
    double w = ((c & 1) ? f.x : 1 - f.x) * ((c & 2) ? f.y : 1 - f.y) * ((c & 4) ? f.z : 1 - f.z);
    if (w != 0) sum += w * v.value(v.index(q.x, q.y, q.z));
  }
  return sum;
}

}  // namespace

PlaneContours sampleContours(const Volume& field, const CutPlane& plane, const Volume& extent,
                             std::vector<float> levels) {
  PlaneContours out;
  out.levels = std::move(levels);
  glm::dvec3 u, v;
  plane.axes(u, v);
  // the box of `extent` in plane coordinates
  glm::dvec2 lo(std::numeric_limits<double>::infinity()), hi(-lo);
  const glm::dmat4 toWorld = extent.indexToWorld();
  const glm::dvec3 top = glm::dvec3(extent.wholeDims() - 1);
  for (int c = 0; c < 8; ++c) {
    glm::dvec3 corner = glm::dvec3(toWorld * glm::dvec4((c & 1) ? top.x : 0, (c & 2) ? top.y : 0,
                                                        (c & 4) ? top.z : 0, 1)) - plane.point;
    glm::dvec2 q(glm::dot(corner, u), glm::dot(corner, v));
    lo = glm::min(lo, q), hi = glm::max(hi, q);
  }
  const double spacing = std::min({field.spacing.x, field.spacing.y, field.spacing.z});
  const double step = std::max(spacing, std::max(hi.x - lo.x, hi.y - lo.y) / 1023.0);
  out.columns = std::max(2, int(std::ceil((hi.x - lo.x) / step)) + 1);
  out.rows = std::max(2, int(std::ceil((hi.y - lo.y) / step)) + 1);
  out.origin = glm::vec2(lo);
  out.step = glm::vec2(float(step));
  out.values.resize(std::size_t(out.columns) * out.rows);
  const glm::dmat4 toIndex = field.worldToIndex();
  for (int j = 0; j < out.rows; ++j)
    for (int i = 0; i < out.columns; ++i) {
      glm::dvec3 world = plane.point + (lo.x + i * step) * u + (lo.y + j * step) * v;
      out.values[std::size_t(j) * out.columns + i] =
          float(trilinearAt(field, glm::dvec3(toIndex * glm::dvec4(world, 1))));
    }
  return out;
}

}  // namespace vol2
