// Maximum intensity projection: the largest value along the ray, shown in the
// transfer function's colour at that value (opacity is not used, so with the
// grey map a pixel's grey level is the normalized maximum).
#include <limits>

#include "render/core_function.h"

namespace vol2 {

struct MipCore {
  struct State {
    float max = -1;
    float depth = std::numeric_limits<float>::infinity();
  };
  static constexpr Compositing kCompositing = Compositing::Maximum;
  static constexpr bool kShaded = false;
  static constexpr bool kNeedsPrevious = false;

  static bool cellActive(const PreparedFrame&, const TransferTables&, float, float) { return true; }
  // the paper's per-cell maximum: a cell below the ray's maximum cannot change it
  static bool worthVisiting(const State& s, float cellHi) { return cellHi > s.max; }
  static void previous(const PreparedFrame&, State&, float) {}

  static bool sample(const PreparedFrame& f, State& s, const RayWalk& w, int k, float v,
                     const Corners&, glm::vec3, RenderStats&) {
    if (v > s.max) s.max = v, s.depth = w.distance(k);
    return s.max < float(f.field.maxCode());  // nothing can beat the top of the range
  }

  // A maximum has no depth to place geometry at: geometry only stops the ray
  // (what lies behind an opaque hit, or beyond a clipping plane, is not projected).
  static bool geometry(const PreparedFrame&, State&, const GeometryHit&) { return true; }
  static simd::RunFn simdRunOf(const simd::Kernels& k, bool wide) { return wide ? k.mip16 : k.mip8; }
  static simd::PacketFn packetRunOf(const simd::Kernels& k, bool wide) { return wide ? k.mipPacket16 : k.mipPacket8; }
  static bool stopped(const PreparedFrame& f, const State& s) { return !(s.max < float(f.field.maxCode())); }
  static simd::Accum toAccum(const State& s) { return {{0, 0, 0, 0}, s.depth, s.max, 1}; }
  static void fromAccum(State& s, const simd::Accum& a) { s.max = a.max, s.depth = a.depth; }

  static RaySegment finish(const PreparedFrame& f, const State& s) {
    if (s.max < 0) return {};
    RaySegment out;
    out.rgba = glm::vec4(f.colorLut[f.lutBin(s.max)], 1.0f);
    // a maximum the transfer function makes transparent hides nothing (lines)
    out.depth = f.lut[f.lutBin(s.max)].a > 0 ? s.depth : std::numeric_limits<float>::infinity();
    out.value = s.max;
    return out;
  }
};

VOL2_REGISTER_CORE(MipCore, "mip");

}  // namespace vol2
