#pragma once
// The packet kernels of simd.h (PacketFn), over the vector width V as in
// simd_kernels.h, and the table of every kernel for one instruction set.
// Lane j is ray j: each iteration takes one sample of every ray still going,
// so a ray's blend is one lane of a vector operation instead of a chain of
// scalar ones, and a ray's first sample costs no more than its others (no
// group to fill, nothing read ahead past its end). The float operations per
// ray are those of the ray's own loop, in its order: the same image bit for bit.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>

#include "render/simd_kernels.h"

namespace vol2::simd {
namespace {

// A packet's rays in lanes (lane j walks ray j), and the positions of their
// current samples.
template <class V>
struct PacketWalk {
  using FV = typename V::F;
  using IV = typename V::I;

  const PacketRays& P;
  FV ox, oy, oz, dx, dy, dz, t0, step;
  // reciprocals of the direction and the step, for leaps: a product where a
  // quotient would cost as much as the rest of an iteration
  FV perDx, perDy, perDz, perStep;
  IV k, last;
  unsigned going = 0;  // lanes whose ray has samples left
  IV skipped = V::seti(0);

  explicit PacketWalk(const PacketRays& P)
      : P(P), ox(V::loadu(P.ox)), oy(V::loadu(P.oy)), oz(V::loadu(P.oz)), dx(V::loadu(P.dx)), dy(V::loadu(P.dy)),
        dz(V::loadu(P.dz)), t0(V::loadu(P.t0)), step(V::set(P.step)), perDx(V::div(V::set(1.0f), dx)),
        perDy(V::div(V::set(1.0f), dy)), perDz(V::div(V::set(1.0f), dz)), perStep(V::set(1.0f / P.step)),
        k(V::loadui(P.first)), last(V::loadui(P.last)), going(V::greateri(V::addi(last, V::seti(1)), k)) {}

  // RayWalk::distance and RayWalk::at of each lane's sample k
  FV distance() const { return V::add(t0, V::mul(V::toFloat(k), step)); }
  // locate() at each lane's sample at distance t (its voxels are read apart, as LookFirst decides)
  void locateAt(const FrameData& F, FV t, Lanes<V>& L) const {
    locate<V>(F, V::add(ox, V::mul(t, dx)), V::add(oy, V::mul(t, dy)), V::add(oz, V::mul(t, dz)), L);
  }
  // On to each lane's next sample; lanes past their last stop. The lanes in
  // `useless` (their sample's cell cannot contribute, nor any cell less than
  // `reach` cells from it) go on at the first sample at or past the exit of
  // that block of cells instead, less a hundredth of a step: the samples
  // passed over lie that far inside it, beyond any rounding of their
  // positions or of the reciprocals the leap is worked out by (a sample
  // taken inside it adds nothing).
  void next(unsigned useless, const Lanes<V>& L, IV reach) {
    IV after = V::addi(k, V::seti(1));
    if (useless) {
      auto exitOf = [&](int a, FV o, FV d, FV perD) {  // t of the block's face ahead along axis a
        const unsigned up = V::greater(d, V::set(0.0f)), still = V::equal(d, V::set(0.0f));
        const IV high = V::template slli<3>(V::addi(L.cellAt[a], reach));                    // cell + reach
        const IV low = V::template slli<3>(V::addi(V::subi(L.cellAt[a], reach), V::seti(1)));  // cell - reach + 1
        const FV plane = V::choose(up, V::toFloat(high), V::toFloat(low));
        return V::choose(still, V::set(kInf), V::mul(V::sub(plane, o), perD));
      };
      const FV exit = V::min(exitOf(0, ox, dx, perDx), V::min(exitOf(1, oy, dy, perDy), exitOf(2, oz, dz, perDz)));
      const FV exitK = V::min(V::sub(V::mul(V::sub(exit, t0), perStep), V::set(0.01f)), V::set(float(1 << 30)));
      const IV leap = V::mini(V::maxi(after, V::ceil(exitK)), V::addi(last, V::seti(1)));
      skipped = V::addi(skipped, V::choosei(useless, V::subi(leap, after), V::seti(0)));
      after = V::choosei(useless, leap, after);
    }
    going &= V::greateri(V::addi(last, V::seti(1)), after);
    k = after;
  }
  std::uint64_t skippedTotal() const {
    alignas(64) int n[V::kLanes];
    V::storei(n, skipped);
    std::uint64_t sum = 0;
    for (int j = 0; j < V::kLanes; ++j) sum += std::uint64_t(n[j]);
    return sum;
  }
};

// A volume larger than the caches waits on memory at every brick a ray
// enters, and the gathers' addresses come too late for the hardware to
// fetch ahead. So every few iterations it works out, for two opposite corner
// lanes of the packet (between them they cross the bricks its rays read),
// the brick the lane's ray reaches some samples on, and asks for all of its
// cache lines (and its normals', when shading: Normals) the first time.
// Hints only: the image does not depend on them.
template <bool Wide, bool Normals>
struct BrickPrefetch {
  // A brick's side is 8 samples at a one-voxel step, so each brick a lane's
  // ray stays in for kEvery samples or more is asked for before the lane
  // reaches it. The checks cost a cache-resident volume (every iteration
  // ~7%), and what a miss costs grows with the bytes a sample reads: a shaded
  // sample (codes and normals) pays for a check every fourth iteration; an
  // unshaded one is quicker checking every eighth, 16 samples on (measured:
  // dvr and mip up to 6% quicker than every fourth, or even, on every bench
  // volume, 512^3 included; dvr-shaded up to 3% slower on ml512).
  static constexpr unsigned kEvery = Normals ? 4 : 8;
  static constexpr int kAhead = Normals ? 12 : 16;

  template <class V>
  void ahead(const FrameData& F, const PacketWalk<V>& w) {
    if (tick++ % kEvery != 0) return;
    alignas(64) int at[V::kLanes];
    V::storei(at, w.k);
    lane(F, w.P, 0, 0, at[0]);
    lane(F, w.P, 1, w.P.count - 1, at[w.P.count - 1]);  // the packet's last ray
  }

 private:
  // the address part of the brick holding voxel index i along axis a (sampleAt's table, to the brick)
  static int brickPart(const FrameData& F, int a, int i) {
    const int l = (i < F.first[a] ? F.first[a] : i > F.last[a] ? F.last[a] : i) - F.first[a];
    return (l >> 3) * F.brickStride[a];
  }
  void lane(const FrameData& F, const PacketRays& P, int corner, int j, int k) {  // ray j
    const float t = P.t0[j] + float(k + kAhead) * P.step;
    const int brick = brickPart(F, 0, index(P.ox[j] + t * P.dx[j])) + brickPart(F, 1, index(P.oy[j] + t * P.dy[j])) +
                      brickPart(F, 2, index(P.oz[j] + t * P.dz[j]));
    if (brick == last[corner]) return;
    last[corner] = brick;
    const int slots = F.brickStride[0];  // a brick's slots, aprons included
    fetch(static_cast<const char*>(F.codes) + std::size_t(brick) * (Wide ? 2 : 1), slots * (Wide ? 2 : 1));
    if constexpr (Normals) fetch(reinterpret_cast<const char*>(F.normals + brick), slots * 2);
  }
  static void fetch(const char* p, int bytes) {
    for (int b = 0; b < bytes; b += 64) __builtin_prefetch(p + b);
  }
  // a position's voxel index (a lane past its ray's end may lie far outside: kept in int's range)
  static int index(float p) { return int(p < -1.0f ? -1.0f : p > 1e9f ? 1e9f : p); }

  unsigned tick = 0;
  int last[2] = {-1, -1};  // the brick each corner lane last asked for
};

// Whether a packet kernel looks at the lanes' cells before reading their
// voxels. A lane whose cell cannot contribute need not be read at all (a
// gather costs by the lanes it reads; on a volume larger than the caches
// each lane read is a likely miss), but waiting for the cells' gather before
// the voxels' puts two gathers' latencies in a row, which costs more than it
// saves where few lanes are useless (dense data). So the cells are looked at
// first only in the iteration after one that had useless lanes: in empty
// space, at the edges of what shows, and where a mip maximum is high.
// Either way the same lanes contribute: the image does not depend on it.
template <class V>
struct LookFirst {
  bool early = false;        // this iteration reads the cells first
  std::uint64_t unread = 0;  // samples passed over unread (counted as skipped)

  // At an iteration's start: the lanes to read of `going`. `cells()` reads
  // the lanes' cells, `useless()` then gives the going lanes among them that
  // cannot contribute.
  template <class Cells, class Useless>
  unsigned read(unsigned going, Cells&& cells, Useless&& useless) {
    if (!early) return going;
    cells();
    const unsigned r = going & ~useless();
    unread += unsigned(std::popcount(going ^ r));
    return r;
  }
  // At its end: the lanes to leap from (the cells read now where they were
  // not read first), which decide the next iteration's order.
  template <class Cells, class Useless>
  unsigned leap(Cells&& cells, Useless&& useless) {
    if (!early) cells();
    const unsigned lanes = useless();
    early = lanes != 0;
    return lanes;
  }
};

// Each lane's cell's distance to the nearest active one (FrameData::cellEmpty; 0: active).
template <class V>
inline typename V::I emptyDistance(const FrameData& F, const Lanes<V>& L) {
  return V::andi(V::template gather<1>(F.cellEmpty, L.cell), V::seti(0xFF));
}

// dvr (FrontToBack::add per lane), and with Shaded dvr-shaded.
// With Skip (FrameData::cellEmpty), lanes in inactive cells leap over the empty block around them.
// Flattened, as mipPacket: the kernels' variants are past what GCC inlines
// on its own, and a helper left outlined would take a sample's state through
// memory.
template <class V, bool Wide, bool Shaded, bool Skip>
[[gnu::flatten]] void compositePacket(const FrameData& F, const PacketRays& P, PacketAccum& out) {
  using FV = typename V::F;
  PacketWalk<V> w(P);
  const FV one = V::set(1.0f), half = V::set(0.5f), floor = V::set(F.transmittanceFloor),
           inf = V::set(kInf);
  FV r = V::loadu(out.r), g = V::loadu(out.g), b = V::loadu(out.b), a = V::loadu(out.a),
     transmittance = V::loadu(out.transmittance), depth = V::loadu(out.depth);
  std::uint64_t samples = 0, done = 0;
  Lanes<V> L;
  // With Skip: the lanes' cells' emptyDistance, read before their voxels or
  // after as LookFirst decides; lanes in inactive cells leap over the empty
  // blocks around them.
  typename V::I reach = V::seti(0);
  LookFirst<V> look;
  auto cells = [&] { reach = emptyDistance<V>(F, L); };
  auto inactive = [&] { return ~V::equali(reach, V::seti(0)) & w.going; };
  auto next = [&] {
    const unsigned leaping = Skip ? look.leap(cells, inactive) : 0u;  // reads reach first: its own statement
    w.next(leaping, L, reach);
  };
  BrickPrefetch<Wide, Shaded> prefetch;
  for (; w.going; next()) {
    prefetch.ahead(F, w);
    const FV t = w.distance();
    w.locateAt(F, t, L);
    const unsigned read = look.read(w.going, cells, inactive);
    samples += unsigned(std::popcount(read));
    readValues<V, Wide>(F, L, read);
    const auto bin = lutBins<V>(F, L.value);
    // lanes whose sample cannot show add zero and keep the transmittance: left as they are
    const unsigned show = mayShowLanes<V>(F, bin) & read;
    if (!show) continue;
    // each lane's rgba (4 floats) read at once and turned into four vectors,
    // cheaper than four gathers; bin 0 for the lanes that do not show (a lane
    // past its ray's end may sample far outside the volume: its bin is no bin)
    FV e[4];
    V::rows4(F.lut, V::choosei(show, V::template slli<2>(bin), V::seti(0)), e);
    FV er = e[0], eg = e[1], eb = e[2], ea = e[3];
    if constexpr (Shaded) {  // as composite()'s sampleOf
      FV diffuse, specular;
      lightAt<V>(F, L, diffuse, specular, show);
      const FV m = V::add(V::set(F.ambient), V::mul(V::set(F.diffuse), diffuse));
      const FV s = V::mul(V::mul(V::set(F.specular), specular), ea);
      er = V::add(V::mul(er, m), s), eg = V::add(V::mul(eg, m), s), eb = V::add(V::mul(eb, m), s);
    }
    r = V::choose(show, V::add(r, V::mul(transmittance, er)), r);
    g = V::choose(show, V::add(g, V::mul(transmittance, eg)), g);
    b = V::choose(show, V::add(b, V::mul(transmittance, eb)), b);
    a = V::choose(show, V::add(a, V::mul(transmittance, ea)), a);
    transmittance = V::choose(show, V::mul(transmittance, V::sub(one, ea)), transmittance);
    const unsigned halves = V::lessOrEqual(transmittance, half) & V::equal(depth, inf) & show;
    depth = V::choose(halves, t, depth);
    const unsigned stops = V::notGreater(transmittance, floor) & show;
    done += unsigned(std::popcount(stops)), w.going &= ~stops;
  }
  V::storeu(out.r, r), V::storeu(out.g, g), V::storeu(out.b, b), V::storeu(out.a, a);
  V::storeu(out.transmittance, transmittance), V::storeu(out.depth, depth);
  out.samples = samples, out.skipped = w.skippedTotal() + look.unread, out.done = done;
}

// The maximum guess (PacketAccum::maximumGuess) a packet leaves its
// neighbour: where its rays' maxima came out within kSmooth of each other,
// kBelow of their lowest; else none. A dense volume's rays mostly end near
// their neighbours' maxima, but climb there sample by sample, reading every
// cell that holds anything above the maximum so far.
inline float maximumGuessFrom(const float* maxima, int n) {
  constexpr float kSmooth = 0.97f, kBelow = 0.99f;
  float lowest = maxima[0], highest = maxima[0];
  for (int j = 1; j < n; ++j) lowest = std::min(lowest, maxima[j]), highest = std::max(highest, maxima[j]);
  return lowest >= kSmooth * highest ? kBelow * lowest : -1.0f;
}

// mip (MipCore::sample per lane): the maximum and where it first occurs; a
// ray stops once its maximum reaches the top of the range.
// With Skip (FrameData::cellHi), lanes in cells that cannot raise their
// maximum leap to the cell's end (and, as LookFirst tells, are not read);
// the first pass also passes over the cells whose highest code is below
// the maximum guess. A ray whose maximum came out at least the guess has the
// maximum and depth of every sample's (a cell passed over holds only values
// below it); the others are walked again from just below the maximum they
// found (a sample's value, so a lower bound), reading only the cells that
// reach it: the same image bit for bit, however good the guess.
template <class V, bool Wide, bool Skip>
[[gnu::flatten]] void mipPacket(const FrameData& F, const PacketRays& P, PacketAccum& out) {
  using FV = typename V::F;
  const FV top = V::set(F.maxCode);
  const FV start = V::loadu(out.max), startDepth = V::loadu(out.depth);
  FV max = start, depth = startDepth, hi = top;
  std::uint64_t samples = 0, done = 0, skipped = 0, passedAgain = 0;
  Lanes<V> L;
  LookFirst<V> look;
  // each lane's samples (with Skip), to count a lane walked again once
  typename V::I taken = V::seti(0);
  // the lanes in `lanes` walked, passing over cells whose highest code is at most `floor` or their maximum
  auto walk = [&](unsigned lanes, float floor) {
    PacketWalk<V> w(P);
    w.going &= lanes;
    const FV atMost = V::set(floor);
    auto cells = [&] { hi = V::toFloat(V::andi(V::template gather<2>(F.cellHi, L.cell), V::seti(0xFFFF))); };
    auto below = [&] { return V::notGreater(hi, V::max(max, atMost)) & w.going; };  // cells that cannot raise it
    auto next = [&] { w.next(Skip ? look.leap(cells, below) : 0u, L, V::seti(1)); };
    BrickPrefetch<Wide, false> prefetch;
    for (; w.going; next()) {
      prefetch.ahead(F, w);
      const FV t = w.distance();
      w.locateAt(F, t, L);
      const unsigned read = look.read(w.going, cells, below);
      samples += unsigned(std::popcount(read));
      if constexpr (Skip) taken = V::countLanes(taken, read);
      readValues<V, Wide>(F, L, read);
      const unsigned raise = V::greater(L.value, max) & read;
      max = V::choose(raise, L.value, max), depth = V::choose(raise, t, depth);
      const unsigned stops = V::notLess(max, top) & w.going;
      done += unsigned(std::popcount(stops)), w.going &= ~stops;
    }
    skipped += w.skippedTotal();
  };
  // (lanes past the packet's rays hold rays with no samples: walked, they take none)
  if constexpr (!Skip) {
    walk(~0u, -1.0f);
  } else {
    // at most the top: a ray that reaches it stops, and has its maximum and depth then
    const float g = std::min(out.maximumGuess, F.maxCode);
    walk(~0u, std::ceil(g) - 1);  // codes are whole numbers: at most ceil(g) - 1 is below g
    if (const unsigned fellShort = V::greater(V::set(g), max)) {  // maxima below the guess
      // From strictly below the maximum found (more than its rounding, 0
      // included: its first sample is found again), but not below where the
      // ray started: a value between cannot be the ray's maximum.
      const FV under = V::sub(max, V::mul(V::add(V::abs(max), V::set(1.0f)), V::set(1.0f / (1 << 20))));
      max = V::choose(fellShort, V::max(under, start), max);
      depth = V::choose(fellShort, startDepth, depth);
      // their first walk not counted: each position sampled or passed over once, as in one ray's walk
      alignas(64) int takenBy[V::kLanes];
      V::storei(takenBy, taken);
      for (unsigned m = fellShort; m; m &= m - 1) {
        const int j = std::countr_zero(m), positions = std::max(0, P.last[j] - P.first[j] + 1);
        samples -= std::uint64_t(takenBy[j]), passedAgain += std::uint64_t(positions - takenBy[j]);
      }
      walk(fellShort, -1.0f);
    }
    alignas(64) float maxima[V::kLanes];
    V::store(maxima, max);
    out.maximumGuess = maximumGuessFrom(maxima, P.count);
  }
  V::storeu(out.max, max), V::storeu(out.depth, depth);
  out.samples = samples, out.skipped = skipped + look.unread - passedAgain, out.done = done;
}

// The packet kernels as PacketFn, skipping where the frame judges cells.
template <class V, bool Wide, bool Shaded>
void compositePacketOf(const FrameData& F, const PacketRays& P, PacketAccum& out) {
  if (F.cellActive) compositePacket<V, Wide, Shaded, true>(F, P, out);
  else compositePacket<V, Wide, Shaded, false>(F, P, out);
}
template <class V, bool Wide>
void mipPacketOf(const FrameData& F, const PacketRays& P, PacketAccum& out) {
  if (F.cellActive) mipPacket<V, Wide, true>(F, P, out);
  else mipPacket<V, Wide, false>(F, P, out);
}

template <class V>
constexpr Kernels kernelsOf() {
  return {&composite<V, false, false>,
          &composite<V, true, false>,
          &composite<V, false, true>,
          &composite<V, true, true>,
          &mip<V, false>,
          &mip<V, true>,
          &light<V>,
          V::kLanes,
          &compositePacketOf<V, false, false>,
          &compositePacketOf<V, true, false>,
          &compositePacketOf<V, false, true>,
          &compositePacketOf<V, true, true>,
          &mipPacketOf<V, false>,
          &mipPacketOf<V, true>,
          nullptr,
          &normalCodes<V>};
}

}  // namespace
}  // namespace vol2::simd
