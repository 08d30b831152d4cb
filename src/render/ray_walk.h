#pragma once
// A ray as the ray casters walk it: index space, samples a fixed world
// distance apart from where it enters the volume, and the geometry it hits on
// the way.
#include <cmath>

#include <glm/glm.hpp>

namespace vol2 {

struct RayHits;  // frame_geometry.h

// No ray has this many samples: a distance further off either way (a cut
// plane seen almost edge on crosses a ray that far away, or at infinity) is
// before or after all of them.
constexpr int kFarSamples = 1 << 24;

// The first sample index k with k*step >= t (the same float expression in
// every slab, so that neighbouring slabs agree on who owns a sample); the
// loops make it exact whatever the rounding of t * invStep (1 / step). A t
// beyond kFarSamples steps gives +-kFarSamples (float(k) is exact below
// it, so each loop ends within a step or two; an int could not hold k).
inline int firstSampleAtOrAfter(double t, float step, double invStep) {
  const double at = t * invStep;
  if (!(at > -kFarSamples)) return std::isnan(at) ? kFarSamples : -kFarSamples;
  if (!(at < kFarSamples)) return kFarSamples;
  int k = int(std::ceil(at));
  while (double(float(k) * step) < t) ++k;
  while (double(float(k - 1) * step) >= t) --k;
  return k;
}

// A ray in index space, sampled at world distances t_k = t0 + k * step from
// the eye, where t0 is where it enters the box of voxel centres (0 with the
// eye inside). Every ray that crosses the box has a sample at its entry, as a
// finer step would, however short its way through: rays grazing an edge are
// not lost between two samples. Every slab computes the same t0 from the
// whole volume's box, so the slabs still agree on the samples.
struct RayWalk {
  glm::vec3 origin;     // the eye, index space
  glm::vec3 direction;  // index-space change per unit world distance
  float step;           // world distance between samples
  double invStep;       // 1 / step
  float t0;             // world distance of sample 0
  int first, last;      // sample indices inside the slab (first > last: misses)
  bool previousInside;  // the sample before `first` lies in the volume (another slab's)
  const RayHits* hits = nullptr;  // geometry this slab composites, by distance; null: none
  float distance(int k) const { return t0 + float(k) * step; }
  glm::vec3 at(int k) const { return origin + distance(k) * direction; }
  // the first sample at world distance t or beyond
  int sampleAtOrAfter(double t) const { return firstSampleAtOrAfter(t - double(t0), step, invStep); }
};

}  // namespace vol2
