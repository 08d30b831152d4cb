// Isosurfaces: every threshold crossing along the ray, found in ray order,
// placed by linear interpolation between the two samples around it, shaded
// and composited with its surface's colour and opacity. Several crossings
// between the same two samples are sorted by distance first (paper Fig. 10).
#include <algorithm>
#include <limits>

#include "render/core_function.h"
#include "render/cores/front_to_back.h"

namespace vol2 {

struct IsoCore {
  struct State {
    FrontToBack colour;
    float prev = 0;
    bool hasPrev = false;
  };
  static constexpr Compositing kCompositing = Compositing::Over;
  static constexpr bool kShaded = true;
  static constexpr bool kNeedsPrevious = true;
  static constexpr int kMaxCrossingsBetweenSamples = 8;

  static bool cellActive(const PreparedFrame& f, const TransferTables&, float lo, float hi) {
    for (const auto& iso : f.isos)
      if (iso.code >= lo && iso.code <= hi) return true;
    return false;
  }
  static bool worthVisiting(const State&, float) { return true; }
  static void previous(const PreparedFrame&, State& s, float v) { s.prev = v, s.hasPrev = true; }

  static bool sample(const PreparedFrame& f, State& s, const RayWalk& w, int k, float v,
                     const Corners&, glm::vec3, RenderStats& stats) {
    float prev = s.prev;
    bool had = s.hasPrev;
    s.prev = v, s.hasPrev = true;
    if (!had || prev == v) return true;
    struct Hit { float back; int iso; };  // back: fraction of a step behind sample k
    Hit hits[kMaxCrossingsBetweenSamples];
    int n = 0;
    for (int i = 0; i < int(f.isos.size()) && n < kMaxCrossingsBetweenSamples; ++i) {
      float t = f.isos[i].code;
      if ((prev < t) != (v < t)) hits[n++] = {(v - t) / (v - prev), i};
    }
    std::sort(hits, hits + n, [](const Hit& a, const Hit& b) { return a.back > b.back; });
    for (int h = 0; h < n; ++h) {
      const IsoLevel& iso = f.isos[hits[h].iso];
      float t = w.t0 + (float(k) - hits[h].back) * w.step;
      glm::vec3 p = glm::clamp(w.origin + t * w.direction, glm::vec3(0),
                               glm::vec3(f.field.layout().dims - 1));
      glm::vec2 light = f.shade(cornersAt(f.field.layout(), p), p, stats);
      const Material& m = f.options.material;
      glm::vec3 rgb = iso.color * (m.ambient + m.diffuse * light.x) + m.specular * light.y;
      s.colour.markSurface(std::uint32_t(hits[h].iso + 1));
      if (s.colour.depth == std::numeric_limits<float>::infinity()) s.colour.depth = t;
      if (!s.colour.add(f, glm::vec4(rgb * iso.opacity, iso.opacity), t)) return false;
    }
    return true;
  }

  static bool geometry(const PreparedFrame& f, State& s, const GeometryHit& h) { return s.colour.addHit(f, h); }
  static RaySegment finish(const PreparedFrame&, const State& s) { return s.colour.segment(); }
};

VOL2_REGISTER_CORE(IsoCore, "iso");

}  // namespace vol2
