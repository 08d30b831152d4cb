#pragma once
// Ray caster core functions (paper §5): one per rendering mode, called in the
// innermost loop to interpret each sample. A core function is a struct with
//
//   struct State;                                  per-ray accumulator
//   static constexpr bool kNeedsPrevious;          sample before a skipped run?
//   static constexpr bool kShaded;                 needs the shading table?
//   static constexpr Compositing kCompositing;     how slabs' segments combine
//   static bool cellActive(frame, tables, lo, hi); may a macrocell with these
//                                                  codes contribute under the
//                                                  transfer tables being made?
//   static bool worthVisiting(state, hi);          ... and to this ray so far?
//   static void previous(frame, state, value);     the sample before a run
//   static bool sample(frame, state, walk, k, value, corners, p, stats);
//                                                  false: the ray is done
//   static bool geometry(frame, state, hit);       a triangle or the cut plane
//                                                  between samples; false: done
//   static RaySegment finish(frame, state);
//
// and, where the mode has a kernel in simd.h (optional):
//
//   static simd::RunFn simdRunOf(kernels, wide);   the kernel for 8/16-bit codes
//   static simd::Accum toAccum(state);             the state a run continues
//   static void fromAccum(state, accum);
//   static simd::PacketFn packetRunOf(kernels, wide);  (optional) rays as packets,
//   static bool stopped(frame, state);             with: has sample() or geometry()
//                                                  ended the ray?
//
// Adding a mode is writing one such struct in src/render/cores/ and
// registering it there with VOL2_REGISTER_CORE(Struct, "name").
#include <string>
#include <vector>

#include "render/packet_marcher.h"
#include "render/prepared_frame.h"
#include "render/ray_marcher.h"

namespace vol2 {

struct CoreEntry {
  std::string name;
  CastFunction cast8, cast16;
  simd::RunFn (*simdRun)(const simd::Kernels&, bool wide);  // null: scalar only
  simd::PacketFn (*packetRun)(const simd::Kernels&, bool wide);  // null: no packets
  PacketCastFunction castPacket;
  PacketWalksFunction castPacketWalks;
  bool (*cellActive)(const PreparedFrame&, const TransferTables&, float lo, float hi);
  bool shaded;
  Compositing compositing;
  bool leapsEmptyBlocks;  // its packets leap by TransferTables::cellEmpty (built only for such cores)
};

class CoreRegistry {
 public:
  static CoreRegistry& instance();
  void add(CoreEntry entry) { entries_.push_back(std::move(entry)); }
  const CoreEntry* find(const std::string& name) const;
  std::vector<std::string> names() const;

 private:
  std::vector<CoreEntry> entries_;
};

template <class Core>
struct CoreRegistrar {
  explicit CoreRegistrar(const char* name) {
    simd::RunFn (*simdRun)(const simd::Kernels&, bool) = nullptr;
    if constexpr (requires { Core::simdRunOf; }) simdRun = &Core::simdRunOf;
    simd::PacketFn (*packetRun)(const simd::Kernels&, bool) = nullptr;
    PacketCastFunction castPacket = nullptr;
    PacketWalksFunction castPacketWalks = nullptr;
    if constexpr (requires { Core::packetRunOf; })
      packetRun = &Core::packetRunOf, castPacket = &marchPacketAt<Core>, castPacketWalks = &marchPacketWalks<Core>;
    bool leaps = false;
    if constexpr (requires { Core::kLeapsEmptyBlocks; }) leaps = Core::kLeapsEmptyBlocks;
    CoreRegistry::instance().add({name, &marchRay<Core, std::uint8_t>, &marchRay<Core, std::uint16_t>, simdRun,
                                  packetRun, castPacket, castPacketWalks, &Core::cellActive, Core::kShaded,
                                  Core::kCompositing, leaps});
  }
};

#define VOL2_REGISTER_CORE(Core, name) \
  static const ::vol2::CoreRegistrar<Core> vol2_registrar_##Core{name}

}  // namespace vol2
