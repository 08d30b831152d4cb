#pragma once
// Front-to-back "over" compositing of premultiplied samples along one ray,
// shared by the core functions that accumulate colour.
#include <cstdint>
#include <limits>

#include <glm/glm.hpp>

#include "render/prepared_frame.h"

namespace vol2 {

struct FrontToBack {
  glm::vec4 acc{0};
  // 1 - acc.a, kept as a product of its own: it only falls, so the SIMD
  // kernel composites a group of samples without a test between them and
  // checks the depth and the termination once, at the end of the group
  float transmittance = 1;
  float depth = std::numeric_limits<float>::infinity();
  std::uint32_t surfaces = 0;  // the surfaces crossed, 4 bits each, oldest lowest
  int crossings = 0;

  void markSurface(std::uint32_t code) {
    if (crossings < 8) surfaces |= code << (4 * crossings);
    ++crossings;
  }

  // Add a premultiplied sample at world distance t; false once opaque enough
  // to stop (early ray termination).
  bool add(const PreparedFrame& f, glm::vec4 sample, float t) {
    acc += transmittance * sample;
    transmittance *= 1.0f - sample.a;
    // the depth of a translucent ray is where it becomes half opaque
    if (transmittance <= 0.5f && depth == std::numeric_limits<float>::infinity()) depth = t;
    return transmittance > f.transmittanceFloor;
  }
  simd::Accum toAccum() const { return {{acc.r, acc.g, acc.b, acc.a}, depth, 0, transmittance}; }
  void fromAccum(const simd::Accum& a) {
    acc = glm::vec4(a.rgba[0], a.rgba[1], a.rgba[2], a.rgba[3]);
    depth = a.depth;
    transmittance = a.transmittance;
  }
  RaySegment segment() const {
    RaySegment out;
    out.rgba = acc;
    out.depth = depth;
    out.surfaces = surfaces;
    return out;
  }
  // Geometry (triangles, the cut plane) at its place along the ray.
  bool addHit(const PreparedFrame& f, const GeometryHit& h) {
    markSurface(h.code);
    return add(f, h.rgba, h.t);
  }
};

// The default for core functions whose cells are judged per frame only.
inline bool alwaysWorthVisiting(float /*cellHi*/) { return true; }

}  // namespace vol2
