#pragma once
// A ray as the ray casters walk it: index space, samples at fixed world
// distances from the eye, and the geometry it hits on the way.
#include <cmath>

#include <glm/glm.hpp>

namespace vol2 {

struct RayHits;  // frame_geometry.h

// A ray in index space, sampled at world distances t_k = k * step from the eye.
struct RayWalk {
  glm::vec3 origin;     // index space
  glm::vec3 direction;  // index-space change per unit world distance
  float step;           // world distance between samples
  int first, last;      // sample indices inside the slab (first > last: misses)
  bool previousInside;  // the sample before `first` lies in the volume (another slab's)
  const RayHits* hits = nullptr;  // geometry this slab composites, by distance; null: none
  glm::vec3 at(int k) const { return origin + (float(k) * step) * direction; }
};

// The first sample index k with k*step >= t (the same float expression in
// every slab, so that neighbouring slabs agree on who owns a sample).
inline int firstSampleAtOrAfter(double t, float step) {
  int k = int(std::ceil(t / step));
  while (double(float(k) * step) < t) ++k;
  while (double(float(k - 1) * step) >= t) --k;
  return k;
}

}  // namespace vol2
