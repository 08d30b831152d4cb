// The AVX2 kernels of simd.h. This file alone is compiled with -mavx2 (and
// no floating-point contraction, so that every product and sum is rounded as
// in the scalar code); everything in it has internal linkage, so no AVX2 code
// can stand in for an inline function of the rest of the program.
#include <immintrin.h>

#include <cstdint>

#include "render/simd.h"

namespace vol2::simd {
namespace {

constexpr float kInf = __builtin_inff();

// Eight consecutive samples k..k+7: their values, and the addresses of the
// four -x corners (the +x corner is the next address) and the fractions (for
// the shading table). The addresses are computed, not gathered from the
// offset tables: the same numbers.
struct Lanes {
  __m256i at[4];  // -x corners of (y0,z0), (y1,z0), (y0,z1), (y1,z1)
  __m256 fx, fy, fz;
  __m256 value;
  __m256i cell;  // the macrocell's index (with FrameData::cellActive)
};

inline __m256 lerp(__m256 a, __m256 b, __m256 f) { return _mm256_add_ps(a, _mm256_mul_ps(_mm256_sub_ps(b, a), f)); }

// trilerp() of trilinear.h in eight lanes
inline __m256 trilerp(const __m256 (&v)[8], __m256 fx, __m256 fy, __m256 fz) {
  __m256 x00 = lerp(v[0], v[1], fx), x10 = lerp(v[2], v[3], fx);
  __m256 x01 = lerp(v[4], v[5], fx), x11 = lerp(v[6], v[7], fx);
  __m256 y0 = lerp(x00, x10, fy), y1 = lerp(x01, x11, fy);
  return lerp(y0, y1, fz);
}

// The eight corners' 8- or 16-bit words (cornersAt()'s order: bit 0 = +x,
// bit 1 = +y, bit 2 = +z), each x pair read at once as 32 bits.
template <bool Wide>
inline void gatherCorners(const void* base, const __m256i (&at)[4], __m256i (&v)[8]) {
  const __m256i mask = _mm256_set1_epi32(Wide ? 0xFFFF : 0xFF);
  for (int c = 0; c < 4; ++c) {
    __m256i pair = _mm256_i32gather_epi32(static_cast<const int*>(base), at[c], Wide ? 2 : 1);
    v[2 * c] = _mm256_and_si256(pair, mask);
    v[2 * c + 1] = _mm256_and_si256(_mm256_srli_epi32(pair, Wide ? 16 : 8), mask);
  }
}

// Lanes past `end` repeat the run's last sample (a position past the run may
// lie outside the volume).
template <bool Wide>
inline void sampleLanes(const FrameData& F, const RayData& r, int k, int end, Lanes& L) {
  const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  __m256i index = _mm256_min_epi32(_mm256_add_epi32(_mm256_set1_epi32(k), iota), _mm256_set1_epi32(end - 1));
  __m256 t = _mm256_add_ps(_mm256_set1_ps(r.t0), _mm256_mul_ps(_mm256_cvtepi32_ps(index), _mm256_set1_ps(r.step)));
  __m256 px = _mm256_add_ps(_mm256_set1_ps(r.ox), _mm256_mul_ps(t, _mm256_set1_ps(r.dx)));
  __m256 py = _mm256_add_ps(_mm256_set1_ps(r.oy), _mm256_mul_ps(t, _mm256_set1_ps(r.dy)));
  __m256 pz = _mm256_add_ps(_mm256_set1_ps(r.oz), _mm256_mul_ps(t, _mm256_set1_ps(r.dz)));
  __m256i ix = _mm256_cvttps_epi32(px), iy = _mm256_cvttps_epi32(py), iz = _mm256_cvttps_epi32(pz);
  const __m256i one = _mm256_set1_epi32(1), seven = _mm256_set1_epi32(7);
  auto table = [&](int a, __m256i i) {  // BrickLayout's offset table of axis a at i
    __m256i l = _mm256_sub_epi32(
        _mm256_min_epi32(_mm256_max_epi32(i, _mm256_set1_epi32(F.first[a])), _mm256_set1_epi32(F.last[a])),
        _mm256_set1_epi32(F.first[a]));
    __m256i brick = _mm256_mullo_epi32(_mm256_srli_epi32(l, 3), _mm256_set1_epi32(F.brickStride[a]));
    return _mm256_add_epi32(brick, _mm256_mullo_epi32(_mm256_and_si256(l, seven), _mm256_set1_epi32(F.voxelStride[a])));
  };
  __m256i x0 = table(0, ix);
  __m256i y0 = table(1, iy), y1 = table(1, _mm256_add_epi32(iy, one));
  __m256i z0 = table(2, iz), z1 = table(2, _mm256_add_epi32(iz, one));
  L.at[0] = _mm256_add_epi32(x0, _mm256_add_epi32(y0, z0)), L.at[1] = _mm256_add_epi32(x0, _mm256_add_epi32(y1, z0));
  L.at[2] = _mm256_add_epi32(x0, _mm256_add_epi32(y0, z1)), L.at[3] = _mm256_add_epi32(x0, _mm256_add_epi32(y1, z1));
  if (F.cellActive) {
    auto cellPart = [&](int a, __m256i i) {
      __m256i c = _mm256_min_epi32(_mm256_srli_epi32(i, 3), _mm256_set1_epi32(F.cellLast[a]));
      return a == 0 ? c : _mm256_mullo_epi32(c, _mm256_set1_epi32(F.cellStride[a]));
    };
    L.cell = _mm256_add_epi32(cellPart(0, ix), _mm256_add_epi32(cellPart(1, iy), cellPart(2, iz)));
  }
  L.fx = _mm256_sub_ps(px, _mm256_cvtepi32_ps(ix));
  L.fy = _mm256_sub_ps(py, _mm256_cvtepi32_ps(iy));
  L.fz = _mm256_sub_ps(pz, _mm256_cvtepi32_ps(iz));
  __m256i word[8];
  gatherCorners<Wide>(F.codes, L.at, word);
  __m256 v[8];
  for (int c = 0; c < 8; ++c) v[c] = _mm256_cvtepi32_ps(word[c]);
  L.value = trilerp(v, L.fx, L.fy, L.fz);
}

inline __m256i lutBins(const FrameData& F, __m256 value) {
  return _mm256_cvttps_epi32(_mm256_add_ps(_mm256_mul_ps(value, _mm256_set1_ps(F.lutScale)), _mm256_set1_ps(0.5f)));
}

// Whether the cells of a group's first and last samples (of n) both fail
// `useful`: then it is worth handing the ray back to the cell walk, which
// passes over what it can. Only a hint (a stop that was not worth it costs a
// call), so two reads do, where a gather per group would cost more than the
// stops save.
template <class Useful>
inline bool endsInUselessCells(__m256i cell, int n, Useful useful) {
  alignas(32) int at[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(at), cell);
  return !useful(at[0]) && !useful(at[n - 1]);
}

// bit j set: lane j's bin lies in the transfer function's opaque range (it
// may show; a bin there with no opacity adds zeros). Compares, not a gather.
inline int mayShowLanes(const FrameData& F, __m256i bin) {
  const __m256i in = _mm256_and_si256(_mm256_cmpgt_epi32(bin, _mm256_set1_epi32(F.opaqueFirst - 1)),
                                      _mm256_cmpgt_epi32(_mm256_set1_epi32(F.opaqueLast + 1), bin));
  return _mm256_movemask_ps(_mm256_castsi256_ps(in));
}

// FrontToBack::add's blend; `transmittance` is the same number in all four lanes.
inline void blend(__m128& acc, __m128& transmittance, __m128 sample) {
  acc = _mm_add_ps(acc, _mm_mul_ps(transmittance, sample));
  transmittance = _mm_mul_ps(transmittance, _mm_sub_ps(_mm_set1_ps(1.0f), _mm_shuffle_ps(sample, sample, 0xFF)));
}


// dvr, and with Shaded dvr-shaded: the rgb lit by the shading table's
// diffuse and specular interpolated at the sample.
template <bool Wide, bool Shaded>
int composite(const FrameData& F, const RayData& r, int k, int end, Accum& a, bool& done) {
  __m128 acc = _mm_loadu_ps(a.rgba), transmittance = _mm_set1_ps(a.transmittance);
  const int first = k;
  alignas(32) int bins[8];
  alignas(32) float diffuse[8], specular[8];
  // The next eight samples are read before this eight's lanes are looked
  // at: their gathers are under way while a mispredicted branch on this
  // eight's opacity is undone, instead of starting after it.
  Lanes next;
  sampleLanes<Wide>(F, r, k, end, next);
  for (; k < end; k += 8) {
    const Lanes L = next;
    if (k + 8 < end) sampleLanes<Wide>(F, r, k + 8, end, next);
    const int n = end - k < 8 ? end - k : 8;
    if (F.cellActive && k > first && endsInUselessCells(L.cell, n, [&](int c) { return F.cellActive[c] != 0; }))
      break;  // the caller skips from here
    __m256i bin = lutBins(F, L.value);
    // a group with nothing that may show is passed over (premultiplied: no
    // opacity, no colour, adding it changes nothing) and only such a group is shaded
    if (!(mayShowLanes(F, bin) & ((1 << n) - 1))) continue;
    _mm256_store_si256(reinterpret_cast<__m256i*>(bins), bin);
    if constexpr (Shaded) {
      __m256i code[8];
      __m256 d[8], s[8];
      gatherCorners<true>(F.normals, L.at, code);
      for (int c = 0; c < 8; ++c) {
        __m256i light = _mm256_i32gather_epi32(reinterpret_cast<const int*>(F.shading), code[c], 4);
        d[c] = _mm256_cvtepi32_ps(_mm256_and_si256(light, _mm256_set1_epi32(0xFFFF)));
        s[c] = _mm256_cvtepi32_ps(_mm256_srli_epi32(light, 16));
      }
      const __m256 scale = _mm256_set1_ps(F.shadingScale);
      _mm256_store_ps(diffuse, _mm256_mul_ps(trilerp(d, L.fx, L.fy, L.fz), scale));
      _mm256_store_ps(specular, _mm256_mul_ps(trilerp(s, L.fx, L.fy, L.fz), scale));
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
    alignas(32) float after[8];  // the transmittance after each lane
    __m128 accAfter[8];
    for (int j = 0; j < n; ++j) {
      blend(acc, transmittance, sampleOf(j));
      accAfter[j] = acc, after[j] = _mm_cvtss_f32(transmittance);
    }
    const __m256 lanes = _mm256_load_ps(after);
    const unsigned taken = (1u << n) - 1;
    // FrontToBack::add stops at the first lane not above the floor ...
    const unsigned stops = unsigned(_mm256_movemask_ps(
                               _mm256_cmp_ps(lanes, _mm256_set1_ps(F.transmittanceFloor), _CMP_NGT_UQ))) & taken;
    const unsigned upToStop = stops ? (2u << __builtin_ctz(stops)) - 1 : taken;
    // ... and puts the depth at the first lane at or below one half, if before
    const unsigned halves =
        unsigned(_mm256_movemask_ps(_mm256_cmp_ps(lanes, _mm256_set1_ps(0.5f), _CMP_LE_OQ))) & upToStop;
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

// The largest of eight values, in every lane.
inline __m256 laneMax(__m256 v) {
  v = _mm256_max_ps(v, _mm256_permute2f128_ps(v, v, 1));
  v = _mm256_max_ps(v, _mm256_shuffle_ps(v, v, _MM_SHUFFLE(1, 0, 3, 2)));
  return _mm256_max_ps(v, _mm256_shuffle_ps(v, v, _MM_SHUFFLE(2, 3, 0, 1)));
}

// The scalar loop raises the maximum at each larger value: after a group it
// is the group's largest, at the first lane that holds it; and it stops at
// the first lane that reaches the top of the range, which is that lane too.
// Lanes past the run's end repeat its last sample, which changes neither.
template <bool Wide>
int mip(const FrameData& F, const RayData& r, int k, int end, Accum& a, bool& done) {
  const int first = k;
  Lanes next;  // read ahead, as composite() does
  sampleLanes<Wide>(F, r, k, end, next);
  for (; k < end; k += 8) {
    const Lanes L = next;
    if (k + 8 < end) sampleLanes<Wide>(F, r, k + 8, end, next);
    const int n = end - k < 8 ? end - k : 8;
    auto above = [&](int c) { return F.cellActive[c] && float(F.cellHi[c]) > a.max; };  // could raise the maximum
    if (F.cellActive && k > first && endsInUselessCells(L.cell, n, above)) break;  // the caller skips from here
    const __m256 top = laneMax(L.value);
    const float groupMax = _mm256_cvtss_f32(top);
    if (!(groupMax > a.max)) continue;
    const int j = __builtin_ctz(unsigned(_mm256_movemask_ps(_mm256_cmp_ps(L.value, top, _CMP_EQ_OQ))));
    a.max = groupMax, a.depth = r.t0 + float(k + j) * r.step;
    if (!(a.max < F.maxCode)) {
      done = true;
      return k + j + 1 - first;
    }
  }
  return (k < end ? k : end) - first;
}

const Kernels kAvx2{&composite<false, false>, &composite<true, false>, &composite<false, true>,
                    &composite<true, true>,  &mip<false>,           &mip<true>};

}  // namespace

const Kernels* avx2Kernels() { return &kAvx2; }

}  // namespace vol2::simd
