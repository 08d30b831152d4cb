#pragma once
// The kernels of simd.h, written once over the vector width: V is a set of
// lane operations, eight lanes in simd_avx2.cpp and sixteen in
// simd_avx512.cpp, the only two files that include this one (through
// simd_packet_kernels.h, which adds the packet kernels), each compiled
// for its instruction set with no floating-point contraction (every product
// and sum is rounded as in the scalar code, so each width gives the scalar
// image bit for bit). Everything here has internal linkage, so no
// instantiation for one instruction set can stand in for the other's.
//
// A ray's samples are taken V::kLanes at a time (a group): positions, the
// eight corner reads as four gathers of x pairs, the trilinear blend, all in
// lanes; the group is then composited sample by sample in one SSE register.
#include <immintrin.h>

#include <cstdint>

#include "render/normal_code.h"
#include "render/simd.h"

namespace vol2::simd {
namespace {

constexpr float kInf = __builtin_inff();

// A group's samples k..k+kLanes-1: their values, and the addresses of the
// four -x corners (the +x corner is the next address) and the fractions (for
// the shading table). The addresses are computed, not gathered from the
// offset tables: the same numbers.
template <class V>
struct Lanes {
  typename V::I at[4];  // -x corners of (y0,z0), (y1,z0), (y0,z1), (y1,z1)
  typename V::F fx, fy, fz;
  typename V::F value;
  typename V::I cell;  // the macrocell's index (with FrameData::cellActive)
  typename V::I cellAt[3];  // ... and its coordinates
};

template <class V>
inline typename V::F lerp(typename V::F a, typename V::F b, typename V::F f) {
  return V::add(a, V::mul(V::sub(b, a), f));
}

// trilerp() of trilinear.h in lanes
template <class V>
inline typename V::F trilerp(const typename V::F (&v)[8], typename V::F fx, typename V::F fy, typename V::F fz) {
  auto x00 = lerp<V>(v[0], v[1], fx), x10 = lerp<V>(v[2], v[3], fx);
  auto x01 = lerp<V>(v[4], v[5], fx), x11 = lerp<V>(v[6], v[7], fx);
  auto y0 = lerp<V>(x00, x10, fy), y1 = lerp<V>(x01, x11, fy);
  return lerp<V>(y0, y1, fz);
}

// The eight corners' 8- or 16-bit words (cornersAt()'s order: bit 0 = +x,
// bit 1 = +y, bit 2 = +z), each x pair read at once as 32 bits; with
// `lanes`, only the lanes whose bit is set need be read (V::gatherSome: the
// others' words are 0 or their voxels', and not to be looked at).
template <class V, bool Wide>
inline void gatherCorners(const void* base, const typename V::I (&at)[4], typename V::I (&v)[8],
                          unsigned lanes = ~0u) {
  const auto mask = V::seti(Wide ? 0xFFFF : 0xFF);
  for (int c = 0; c < 4; ++c) {
    auto pair = lanes == ~0u ? V::template gather<Wide ? 2 : 1>(base, at[c])
                             : V::template gatherSome<Wide ? 2 : 1>(base, at[c], lanes);
    v[2 * c] = V::andi(pair, mask);
    v[2 * c + 1] = V::andi(V::template srli<Wide ? 16 : 8>(pair), mask);
  }
}

// The corners' addresses, macrocell and fractions of the samples at
// index-space positions (px, py, pz), one per lane (any position: the
// layout's tables clamp it into the stored box); all of sampleAt but the reads.
template <class V>
inline void locate(const FrameData& F, typename V::F px, typename V::F py, typename V::F pz, Lanes<V>& L) {
  auto ix = V::truncate(px), iy = V::truncate(py), iz = V::truncate(pz);
  const auto one = V::seti(1), seven = V::seti(7);
  auto table = [&](int a, typename V::I i) {  // BrickLayout's offset table of axis a at i
    auto l = V::subi(V::mini(V::maxi(i, V::seti(F.first[a])), V::seti(F.last[a])), V::seti(F.first[a]));
    auto brick = V::mullo(V::template srli<3>(l), V::seti(F.brickStride[a]));
    return V::addi(brick, V::mullo(V::andi(l, seven), V::seti(F.voxelStride[a])));
  };
  auto x0 = table(0, ix);
  auto y0 = table(1, iy), y1 = table(1, V::addi(iy, one));
  auto z0 = table(2, iz), z1 = table(2, V::addi(iz, one));
  L.at[0] = V::addi(x0, V::addi(y0, z0)), L.at[1] = V::addi(x0, V::addi(y1, z0));
  L.at[2] = V::addi(x0, V::addi(y0, z1)), L.at[3] = V::addi(x0, V::addi(y1, z1));
  if (F.cellActive) {
    auto cellPart = [&](int a, typename V::I i) {
      auto c = L.cellAt[a] = V::mini(V::template srli<3>(i), V::seti(F.cellLast[a]));
      return a == 0 ? c : V::mullo(c, V::seti(F.cellStride[a]));
    };
    L.cell = V::addi(cellPart(0, ix), V::addi(cellPart(1, iy), cellPart(2, iz)));
  }
  L.fx = V::sub(px, V::toFloat(ix));
  L.fy = V::sub(py, V::toFloat(iy));
  L.fz = V::sub(pz, V::toFloat(iz));
}

// The located samples' values (of the lanes in `lanes`, as gatherCorners).
template <class V, bool Wide>
inline void readValues(const FrameData& F, Lanes<V>& L, unsigned lanes = ~0u) {
  typename V::I word[8];
  gatherCorners<V, Wide>(F.codes, L.at, word, lanes);
  typename V::F v[8];
  for (int c = 0; c < 8; ++c) v[c] = V::toFloat(word[c]);
  L.value = trilerp<V>(v, L.fx, L.fy, L.fz);
}

// The samples at index-space positions (px, py, pz), one per lane.
template <class V, bool Wide>
inline void sampleAt(const FrameData& F, typename V::F px, typename V::F py, typename V::F pz, Lanes<V>& L) {
  locate<V>(F, px, py, pz, L);
  readValues<V, Wide>(F, L);
}

// A group of a ray's samples, k.. one per lane. Lanes past `end` repeat the
// run's last sample (a position past the run may lie outside the volume).
template <class V, bool Wide>
inline void sampleLanes(const FrameData& F, const RayData& r, int k, int end, Lanes<V>& L) {
  auto index = V::mini(V::addi(V::seti(k), V::iota()), V::seti(end - 1));
  auto t = V::add(V::set(r.t0), V::mul(V::toFloat(index), V::set(r.step)));
  sampleAt<V, Wide>(F, V::add(V::set(r.ox), V::mul(t, V::set(r.dx))), V::add(V::set(r.oy), V::mul(t, V::set(r.dy))),
                    V::add(V::set(r.oz), V::mul(t, V::set(r.dz))), L);
}

template <class V>
inline typename V::I lutBins(const FrameData& F, typename V::F value) {
  return V::truncate(V::add(V::mul(value, V::set(F.lutScale)), V::set(0.5f)));
}

// Whether the cells of a group's first and last samples (of n) both fail
// `useful`: then it is worth handing the ray back to the cell walk, which
// passes over what it can. Only a hint (a stop that was not worth it costs a
// call), so two reads do, where a gather per group would cost more than the
// stops save.
template <class V, class Useful>
inline bool endsInUselessCells(typename V::I cell, int n, Useful useful) {
  alignas(64) int at[V::kLanes];
  V::storei(at, cell);
  return !useful(at[0]) && !useful(at[n - 1]);
}

// bit j set: lane j's bin lies in the transfer function's opaque range (it
// may show; a bin there with no opacity adds zeros). Compares, not a gather.
template <class V>
inline unsigned mayShowLanes(const FrameData& F, typename V::I bin) {
  return V::greateri(bin, V::seti(F.opaqueFirst - 1)) & V::greateri(V::seti(F.opaqueLast + 1), bin);
}

// FrontToBack::add's blend; `transmittance` is the same number in all four lanes.
inline void blend(__m128& acc, __m128& transmittance, __m128 sample) {
  acc = _mm_add_ps(acc, _mm_mul_ps(transmittance, sample));
  transmittance = _mm_mul_ps(transmittance, _mm_sub_ps(_mm_set1_ps(1.0f), _mm_shuffle_ps(sample, sample, 0xFF)));
}

// The diffuse and specular light at the lanes' samples: the shading table's
// entries for the eight corners' normals, interpolated (of the lanes in
// `lanes`, as gatherCorners).
template <class V>
inline void lightAt(const FrameData& F, const Lanes<V>& L, typename V::F& diffuse, typename V::F& specular,
                    unsigned lanes = ~0u) {
  typename V::I code[8];
  typename V::F d[8], s[8];
  gatherCorners<V, true>(F.normals, L.at, code, lanes);
  for (int c = 0; c < 8; ++c) {
    auto light = lanes == ~0u ? V::template gather<4>(F.shading, code[c])
                              : V::template gatherSome<4>(F.shading, code[c], lanes);
    d[c] = V::toFloat(V::andi(light, V::seti(0xFFFF)));
    s[c] = V::toFloat(V::template srli<16>(light));
  }
  const auto scale = V::set(F.shadingScale);
  diffuse = V::mul(trilerp<V>(d, L.fx, L.fy, L.fz), scale);
  specular = V::mul(trilerp<V>(s, L.fx, L.fy, L.fz), scale);
}

// dvr, and with Shaded dvr-shaded: the rgb lit by the shading table's
// diffuse and specular interpolated at the sample.
template <class V, bool Wide, bool Shaded>
int composite(const FrameData& F, const RayData& r, int k, int end, Accum& a, bool& done) {
  constexpr int kLanes = V::kLanes;
  __m128 acc = _mm_loadu_ps(a.rgba), transmittance = _mm_set1_ps(a.transmittance);
  const int first = k;
  alignas(64) int bins[kLanes];
  alignas(64) float diffuse[kLanes], specular[kLanes];
  // The next group is read before this one's lanes are looked at: its
  // gathers are under way while a mispredicted branch on this group's
  // opacity is undone, instead of starting after it.
  Lanes<V> next;
  sampleLanes<V, Wide>(F, r, k, end, next);
  for (; k < end; k += kLanes) {
    const Lanes<V> L = next;
    if (k + kLanes < end) sampleLanes<V, Wide>(F, r, k + kLanes, end, next);
    const int n = end - k < kLanes ? end - k : kLanes;
    const unsigned taken = (1u << n) - 1;
    if (F.cellActive && k > first && endsInUselessCells<V>(L.cell, n, [&](int c) { return F.cellActive[c] != 0; }))
      break;  // the caller skips from here
    auto bin = lutBins<V>(F, L.value);
    // a group with nothing that may show is passed over (premultiplied: no
    // opacity, no colour, adding it changes nothing) and only such a group is shaded
    if (!(mayShowLanes<V>(F, bin) & taken)) continue;
    V::storei(bins, bin);
    if constexpr (Shaded) {
      typename V::F d, s;
      lightAt<V>(F, L, d, s);
      V::store(diffuse, d), V::store(specular, s);
    }
    // Every lane up to n is composited, without a branch on its opacity
    // (one on data that arrives this late is mispredicted often and costs
    // more than the lanes it saves): a lane that does not show adds zero
    // and keeps the transmittance, bit for bit as skipping it would.
    auto sampleOf = [&](int j) {
      __m128 sample = _mm_loadu_ps(F.lut + 4 * bins[j]);
      if constexpr (Shaded) {
        const float ea = F.lut[4 * bins[j] + 3];
        // rgb = e.rgb * (ambient + diffuse * light.x) + specular * light.y * e.a
        __m128 lit = _mm_add_ps(_mm_mul_ps(sample, _mm_set1_ps(F.ambient + F.diffuse * diffuse[j])),
                                _mm_set1_ps(F.specular * specular[j] * ea));
        sample = _mm_blend_ps(lit, sample, 0x8);  // alpha stays e.a
      }
      return sample;
    };
    __m128 groupAcc = acc, groupTransmittance = transmittance;
    for (int j = 0; j < n; ++j) blend(groupAcc, groupTransmittance, sampleOf(j));
    // The transmittance only falls: if the ray neither became half opaque
    // (its depth) nor stopped by the group's end, no lane did. Otherwise the
    // group is blended again keeping each lane's result, and compares find
    // the lanes (once or twice a ray; a branch per lane would be mispredicted
    // at the one that matters).
    const float left = _mm_cvtss_f32(groupTransmittance);
    if (left > F.transmittanceFloor && (left > 0.5f || a.depth != kInf)) {
      acc = groupAcc, transmittance = groupTransmittance;
      continue;
    }
    alignas(64) float after[kLanes] = {};  // the transmittance after each lane (past n: unread by the masks)
    __m128 accAfter[kLanes];
    for (int j = 0; j < n; ++j) {
      blend(acc, transmittance, sampleOf(j));
      accAfter[j] = acc, after[j] = _mm_cvtss_f32(transmittance);
    }
    const auto lanes = V::load(after);
    // FrontToBack::add stops at the first lane not above the floor ...
    const unsigned stops = V::notGreater(lanes, V::set(F.transmittanceFloor)) & taken;
    const unsigned upToStop = stops ? (2u << __builtin_ctz(stops)) - 1 : taken;
    // ... and puts the depth at the first lane at or below one half, if before
    const unsigned halves = V::lessOrEqual(lanes, V::set(0.5f)) & upToStop;
    if (halves && a.depth == kInf) a.depth = r.t0 + float(k + __builtin_ctz(halves)) * r.step;
    if (stops) {
      const int j = __builtin_ctz(stops);
      _mm_storeu_ps(a.rgba, accAfter[j]);
      a.transmittance = after[j];
      done = true;
      return k + j + 1 - first;
    }
  }
  _mm_storeu_ps(a.rgba, acc);
  a.transmittance = _mm_cvtss_f32(transmittance);
  return (k < end ? k : end) - first;
}

// The scalar loop raises the maximum at each larger value: after a group it
// is the group's largest, at the first lane that holds it; and it stops at
// the first lane that reaches the top of the range, which is that lane too.
// Lanes past the run's end repeat its last sample, which changes neither.
template <class V, bool Wide>
int mip(const FrameData& F, const RayData& r, int k, int end, Accum& a, bool& done) {
  constexpr int kLanes = V::kLanes;
  const int first = k;
  Lanes<V> next;  // read ahead, as composite() does
  sampleLanes<V, Wide>(F, r, k, end, next);
  for (; k < end; k += kLanes) {
    const Lanes<V> L = next;
    if (k + kLanes < end) sampleLanes<V, Wide>(F, r, k + kLanes, end, next);
    const int n = end - k < kLanes ? end - k : kLanes;
    auto above = [&](int c) { return F.cellActive[c] && float(F.cellHi[c]) > a.max; };  // could raise the maximum
    if (F.cellActive && k > first && endsInUselessCells<V>(L.cell, n, above)) break;  // the caller skips from here
    const float groupMax = V::largest(L.value);
    if (!(groupMax > a.max)) continue;
    const int j = __builtin_ctz(V::equal(L.value, V::set(groupMax)));
    a.max = groupMax, a.depth = r.t0 + float(k + j) * r.step;
    if (!(a.max < F.maxCode)) {
      done = true;
      return k + j + 1 - first;
    }
  }
  return (k < end ? k : end) - first;
}

template <class V>
inline typename V::F dot(typename V::F x, typename V::F y, typename V::F z, const float* b) {
  return V::add(V::add(V::mul(x, V::set(b[0])), V::mul(y, V::set(b[1]))), V::mul(z, V::set(b[2])));
}

// c^e by squaring, as Lighting::at raises to a whole shininess
template <class V>
inline typename V::F power(typename V::F c, unsigned e) {
  auto r = V::set(1.0f);
  for (;; c = V::mul(c, c)) {
    if (e & 1) r = V::mul(r, c);
    if (!(e >>= 1)) return r;
  }
}

// simd.h's LightFn: Lighting::at for each normal, V::kLanes at a time.
template <class V>
void light(const LightingData& L, const float* x, const float* y, const float* z, int count, float* diffuse,
           float* specular) {
  const auto zero = V::set(0.0f);
  for (int i = 0; i < count; i += V::kLanes) {
    auto nx = V::loadu(x + i), ny = V::loadu(y + i), nz = V::loadu(z + i);
    const auto away = V::less(dot<V>(nx, ny, nz, L.view), zero);  // two-sided: light the face we see
    nx = V::select(away, V::negate(nx), nx), ny = V::select(away, V::negate(ny), ny);
    nz = V::select(away, V::negate(nz), nz);
    auto d = zero, s = zero;
    for (int l = 0; l < L.lightCount; ++l) {
      const float* light = L.lights + 7 * l;
      const auto intensity = V::set(light[6]);
      d = V::add(d, V::mul(intensity, V::max(dot<V>(nx, ny, nz, light), zero)));
      s = V::add(s, V::mul(intensity, power<V>(V::max(dot<V>(nx, ny, nz, light + 3), zero), L.shininess)));
    }
    V::storeu(diffuse + i, d), V::storeu(specular + i, s);
  }
}

// simd.h's NormalFn: normal_code::encode, V::kLanes normals at a time.
template <class V>
void normalCodes(const float* m, const float* gx, const float* gy, const float* gz, int count, int* codes) {
  using FV = typename V::F;
  const FV zero = V::set(0.0f), one = V::set(1.0f), half = V::set(0.5f), last = V::set(float(normal_code::kSide - 1));
  auto sign = [&](FV v) { return V::choose(V::greater(zero, v), V::set(-1.0f), one); };  // signNotZero
  auto cell = [&](FV a) {  // roundToCell (a >= 0): the whole part, and one more from a half up
    const auto whole = V::truncate(a);
    return V::addi(whole, V::choosei(V::notLess(V::sub(a, V::toFloat(whole)), half), V::seti(1), V::seti(0)));
  };
  for (int i = 0; i < count; i += V::kLanes) {
    const FV x = V::loadu(gx + i), y = V::loadu(gy + i), z = V::loadu(gz + i);
    const unsigned moves = ~(V::equal(x, zero) & V::equal(y, zero) & V::equal(z, zero));
    auto row = [&](int r) {  // -(M * g)[r], as glm's mat3 * vec3
      return V::negate(V::add(V::add(V::mul(V::set(m[r]), x), V::mul(V::set(m[3 + r]), y)), V::mul(V::set(m[6 + r]), z)));
    };
    const FV nx = row(0), ny = row(1), nz = row(2);
    const FV l1 = V::add(V::add(V::abs(nx), V::abs(ny)), V::abs(nz));
    FV u = V::div(nx, l1), v = V::div(ny, l1);
    const unsigned below = V::greater(zero, nz);  // the lower half folds over
    const FV fu = V::mul(V::sub(one, V::abs(v)), sign(u)), fv = V::mul(V::sub(one, V::abs(u)), sign(v));
    u = V::choose(below, fu, u), v = V::choose(below, fv, v);
    const auto cu = cell(V::mul(V::add(V::mul(u, half), half), last));
    const auto cv = cell(V::mul(V::add(V::mul(v, half), half), last));
    const auto code = V::addi(V::mullo(cu, V::seti(normal_code::kSide)), cv);
    V::storeui(codes + i, V::choosei(moves & V::greater(l1, zero), code, V::seti(normal_code::kZero)));
  }
}

}  // namespace
}  // namespace vol2::simd
