// Direct volume rendering with shading (Levoy): the transfer function's
// colour lit by diffuse and specular directional lights at each sample; all
// else as dvr.
#include "render/cores/dvr.h"

namespace vol2 {

struct DvrShadedCore : DvrCore {
  static constexpr bool kShaded = true;

  static bool sample(const PreparedFrame& f, State& s, const RayWalk& w, int k, float v,
                     const Corners& c, glm::vec3 p, RenderStats& stats) {
    glm::vec4 e = f.lut[f.lutBin(v)];
    if (e.a == 0) return true;  // shade only what shows
    glm::vec2 light = f.shade(c, p, stats);
    const Material& m = f.options.material;
    glm::vec3 rgb = glm::vec3(e) * (m.ambient + m.diffuse * light.x) + m.specular * light.y * e.a;
    return s.add(f, glm::vec4(rgb, e.a), w.distance(k));
  }

  static simd::RunFn simdRunOf(const simd::Kernels& k, bool wide) { return wide ? k.shaded16 : k.shaded8; }
  static simd::PacketFn packetRunOf(const simd::Kernels& k, bool wide) { return wide ? k.shadedPacket16 : k.shadedPacket8; }
};

VOL2_REGISTER_CORE(DvrShadedCore, "dvr-shaded");

}  // namespace vol2
