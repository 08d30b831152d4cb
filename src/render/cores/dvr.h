#pragma once
// Direct volume rendering without shading: emission and absorption from the
// transfer function alone. (dvr-shaded is this with its samples lit.)
#include "render/core_function.h"
#include "render/cores/front_to_back.h"

namespace vol2 {

struct DvrCore {
  using State = FrontToBack;
  static constexpr Compositing kCompositing = Compositing::Over;
  static constexpr bool kShaded = false;
  static constexpr bool kNeedsPrevious = false;
  static constexpr bool kLeapsEmptyBlocks = true;  // its packets read TransferTables::cellEmpty

  static bool cellActive(const PreparedFrame& f, const TransferTables& t, float lo, float hi) {
    return t.anyOpaque(f.lutBin(lo), f.lutBin(hi));
  }
  static bool worthVisiting(const State&, float) { return true; }
  static void previous(const PreparedFrame&, State&, float) {}

  static bool sample(const PreparedFrame& f, State& s, const RayWalk& w, int k, float v,
                     const Corners&, glm::vec3, RenderStats&) {
    // no test for a transparent sample: adding zero is cheaper than a mispredicted branch
    return s.add(f, f.lut[f.lutBin(v)], w.distance(k));
  }

  static bool geometry(const PreparedFrame& f, State& s, const GeometryHit& h) { return s.addHit(f, h); }
  static simd::RunFn simdRunOf(const simd::Kernels& k, bool wide) { return wide ? k.dvr16 : k.dvr8; }
  static simd::PacketFn packetRunOf(const simd::Kernels& k, bool wide) { return wide ? k.dvrPacket16 : k.dvrPacket8; }
  static bool stopped(const PreparedFrame& f, const State& s) { return !(s.transmittance > f.transmittanceFloor); }
  static simd::Accum toAccum(const State& s) { return s.toAccum(); }
  static void fromAccum(State& s, const simd::Accum& a) { s.fromAccum(a); }

  static RaySegment finish(const PreparedFrame&, const State& s) { return s.segment(); }
};

}  // namespace vol2
