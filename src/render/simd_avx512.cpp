// The kernels of simd.h in sixteen lanes (AVX-512). This file alone is
// compiled with -mavx512f and no floating-point contraction (see
// simd_kernels.h).
#include <immintrin.h>

#include "render/simd_packet_kernels.h"
#include "render/simd_walks.h"

namespace vol2::simd {
namespace {

struct Avx512 {
  static constexpr int kLanes = 16;
  using F = __m512;
  using I = __m512i;
  using M = __mmask16;  // a lane condition
  static F set(float x) { return _mm512_set1_ps(x); }
  static I seti(int x) { return _mm512_set1_epi32(x); }
  static I iota() { return _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15); }
  static F add(F a, F b) { return _mm512_add_ps(a, b); }
  static F sub(F a, F b) { return _mm512_sub_ps(a, b); }
  static F mul(F a, F b) { return _mm512_mul_ps(a, b); }
  static I addi(I a, I b) { return _mm512_add_epi32(a, b); }
  static I subi(I a, I b) { return _mm512_sub_epi32(a, b); }
  static I mini(I a, I b) { return _mm512_min_epi32(a, b); }
  static I maxi(I a, I b) { return _mm512_max_epi32(a, b); }
  static I mullo(I a, I b) { return _mm512_mullo_epi32(a, b); }
  static I andi(I a, I b) { return _mm512_and_si512(a, b); }
  template <int N> static I srli(I a) { return _mm512_srli_epi32(a, N); }
  static F toFloat(I a) { return _mm512_cvtepi32_ps(a); }
  static I truncate(F a) { return _mm512_cvttps_epi32(a); }
  // from a zeroed register: the instruction merges into its destination, and
  // the intrinsic's undefined one may be a register still being written (a
  // false dependency that chains each gather to an earlier one)
  template <int Scale> static I gather(const void* base, I at) {
    return _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), __mmask16(0xFFFF), at, base, Scale);
  }
  template <int Scale> static I gatherSome(const void* base, I at, unsigned lanes) {
    return _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), __mmask16(lanes), at, base, Scale);
  }
  static F load(const float* p) { return _mm512_load_ps(p); }
  static void store(float* p, F a) { _mm512_store_ps(p, a); }
  static void storei(int* p, I a) { _mm512_store_si512(p, a); }
  static unsigned greateri(I a, I b) { return _mm512_cmpgt_epi32_mask(a, b); }
  static unsigned notGreater(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_NGT_UQ); }
  static unsigned lessOrEqual(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_LE_OQ); }
  static unsigned equal(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_EQ_OQ); }
  static float largest(F v) { return _mm512_reduce_max_ps(v); }
  static F loadu(const float* p) { return _mm512_loadu_ps(p); }
  static void storeu(float* p, F a) { _mm512_storeu_ps(p, a); }
  static F abs(F a) { return _mm512_castsi512_ps(_mm512_and_si512(_mm512_castps_si512(a), _mm512_set1_epi32(0x7FFFFFFF))); }
  static void storeui(int* p, I a) { _mm512_storeu_si512(p, a); }
  static F max(F a, F b) { return _mm512_max_ps(a, b); }  // a > b ? a : b
  static F negate(F a) { return _mm512_castsi512_ps(_mm512_xor_si512(_mm512_castps_si512(a), seti(int(0x80000000u)))); }
  static M less(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }
  static F select(M m, F a, F b) { return _mm512_mask_blend_ps(m, b, a); }  // m ? a : b
  // packets (simd_packet_kernels.h)
  static I loadui(const int* p) { return _mm512_loadu_si512(p); }
  template <int N> static I slli(I a) { return _mm512_slli_epi32(a, N); }
  static unsigned equali(I a, I b) { return _mm512_cmpeq_epi32_mask(a, b); }
  static unsigned greater(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
  static unsigned notLess(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_NLT_UQ); }
  static F div(F a, F b) { return _mm512_div_ps(a, b); }
  static F min(F a, F b) { return _mm512_min_ps(a, b); }
  static I choosei(unsigned m, I a, I b) { return _mm512_mask_blend_epi32(__mmask16(m), b, a); }
  static I countLanes(I n, unsigned m) { return _mm512_mask_add_epi32(n, __mmask16(m), n, seti(1)); }  // n + 1 where m
  static I ceil(F a) { return _mm512_cvt_roundps_epi32(a, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC); }
  // The four floats at table + at[j] for each lane j, as four vectors
  // (column c: the floats table[at[j] + c]): sixteen loads, placed so that a
  // 4x4 transpose in each 128-bit block finishes it.
  static void rows4(const float* table, I at, F (&column)[4]) {
    alignas(64) int i[16];
    _mm512_store_si512(i, at);
    F row[4];  // row[r]: lanes r, 4 + r, 8 + r, 12 + r, a block each
    for (int r = 0; r < 4; ++r) {
      F v = _mm512_castps128_ps512(_mm_loadu_ps(table + i[r]));
      v = _mm512_insertf32x4(v, _mm_loadu_ps(table + i[4 + r]), 1);
      v = _mm512_insertf32x4(v, _mm_loadu_ps(table + i[8 + r]), 2);
      row[r] = _mm512_insertf32x4(v, _mm_loadu_ps(table + i[12 + r]), 3);
    }
    const F t0 = _mm512_unpacklo_ps(row[0], row[1]), t1 = _mm512_unpackhi_ps(row[0], row[1]);
    const F t2 = _mm512_unpacklo_ps(row[2], row[3]), t3 = _mm512_unpackhi_ps(row[2], row[3]);
    auto lo = [](F a, F b) { return _mm512_castpd_ps(_mm512_unpacklo_pd(_mm512_castps_pd(a), _mm512_castps_pd(b))); };
    auto hi = [](F a, F b) { return _mm512_castpd_ps(_mm512_unpackhi_pd(_mm512_castps_pd(a), _mm512_castps_pd(b))); };
    column[0] = lo(t0, t2), column[1] = hi(t0, t2), column[2] = lo(t1, t3), column[3] = hi(t1, t3);
  }
  static F choose(unsigned m, F a, F b) { return _mm512_mask_blend_ps(__mmask16(m), b, a); }  // bit j ? a : b
};

constexpr Kernels withWalks(Kernels k) {
  k.walks = &walkRays;
  return k;
}
constexpr Kernels kAvx512 = withWalks(kernelsOf<Avx512>());

}  // namespace

const Kernels* avx512Kernels() { return &kAvx512; }

}  // namespace vol2::simd
