// Direct volume rendering with shading (Levoy): the transfer function's
// colour lit by diffuse and specular directional lights at each sample.
#include "render/core_function.h"
#include "render/cores/front_to_back.h"

namespace vol2 {

struct DvrShadedCore {
  using State = FrontToBack;
  static constexpr Compositing kCompositing = Compositing::Over;
  static constexpr bool kShaded = true;
  static constexpr bool kNeedsPrevious = false;

  static bool cellActive(const PreparedFrame& f, const TransferTables& t, float lo, float hi) {
    return t.anyOpaque(f.lutBin(lo), f.lutBin(hi));
  }
  static bool worthVisiting(const State&, float) { return true; }
  static void previous(const PreparedFrame&, State&, float) {}

  static bool sample(const PreparedFrame& f, State& s, const RayWalk& w, int k, float v,
                     const Corners& c, glm::vec3 p, RenderStats& stats) {
    glm::vec4 e = f.lut[f.lutBin(v)];
    if (e.a == 0) return true;  // shade only what shows
    glm::vec2 light = f.shade(c, p, stats);
    const Material& m = f.options.material;
    glm::vec3 rgb = glm::vec3(e) * (m.ambient + m.diffuse * light.x) + m.specular * light.y * e.a;
    return s.add(f, glm::vec4(rgb, e.a), w.distance(k));
  }

  static bool geometry(const PreparedFrame& f, State& s, const GeometryHit& h) { return s.addHit(f, h); }
  static simd::RunFn simdRunOf(const simd::Kernels& k, bool wide) { return wide ? k.shaded16 : k.shaded8; }
  static simd::Accum toAccum(const State& s) { return s.toAccum(); }
  static void fromAccum(State& s, const simd::Accum& a) { s.fromAccum(a); }

  static RaySegment finish(const PreparedFrame&, const State& s) { return s.segment(); }
};

VOL2_REGISTER_CORE(DvrShadedCore, "dvr-shaded");

}  // namespace vol2
