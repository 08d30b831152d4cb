// The kernels of simd.h in eight lanes (AVX2). This file alone is compiled
// with -mavx2 and no floating-point contraction (see simd_kernels.h).
#include <immintrin.h>

#include "render/simd_packet_kernels.h"

namespace vol2::simd {
namespace {

struct Avx2 {
  static constexpr int kLanes = 8;
  using F = __m256;
  using I = __m256i;
  using M = __m256;  // a lane condition: all bits set or none
  static F set(float x) { return _mm256_set1_ps(x); }
  static I seti(int x) { return _mm256_set1_epi32(x); }
  static I iota() { return _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7); }
  static F add(F a, F b) { return _mm256_add_ps(a, b); }
  static F sub(F a, F b) { return _mm256_sub_ps(a, b); }
  static F mul(F a, F b) { return _mm256_mul_ps(a, b); }
  static I addi(I a, I b) { return _mm256_add_epi32(a, b); }
  static I subi(I a, I b) { return _mm256_sub_epi32(a, b); }
  static I mini(I a, I b) { return _mm256_min_epi32(a, b); }
  static I maxi(I a, I b) { return _mm256_max_epi32(a, b); }
  static I mullo(I a, I b) { return _mm256_mullo_epi32(a, b); }
  static I andi(I a, I b) { return _mm256_and_si256(a, b); }
  template <int N> static I srli(I a) { return _mm256_srli_epi32(a, N); }
  static F toFloat(I a) { return _mm256_cvtepi32_ps(a); }
  static I truncate(F a) { return _mm256_cvttps_epi32(a); }
  template <int Scale> static I gather(const void* base, I at) {
    return _mm256_i32gather_epi32(static_cast<const int*>(base), at, Scale);
  }
  // every lane read: a masked AVX2 gather is no cheaper here (measured
  // slower, with the mask to build), and the lanes left out are not looked at
  template <int Scale> static I gatherSome(const void* base, I at, unsigned) { return gather<Scale>(base, at); }
  static F load(const float* p) { return _mm256_load_ps(p); }
  static void store(float* p, F a) { _mm256_store_ps(p, a); }
  static void storei(int* p, I a) { _mm256_store_si256(reinterpret_cast<I*>(p), a); }
  static unsigned mask(F m) { return unsigned(_mm256_movemask_ps(m)); }
  static unsigned greateri(I a, I b) { return mask(_mm256_castsi256_ps(_mm256_cmpgt_epi32(a, b))); }
  static unsigned notGreater(F a, F b) { return mask(_mm256_cmp_ps(a, b, _CMP_NGT_UQ)); }
  static unsigned lessOrEqual(F a, F b) { return mask(_mm256_cmp_ps(a, b, _CMP_LE_OQ)); }
  static unsigned equal(F a, F b) { return mask(_mm256_cmp_ps(a, b, _CMP_EQ_OQ)); }
  static float largest(F v) {
    v = _mm256_max_ps(v, _mm256_permute2f128_ps(v, v, 1));
    v = _mm256_max_ps(v, _mm256_shuffle_ps(v, v, _MM_SHUFFLE(1, 0, 3, 2)));
    return _mm256_cvtss_f32(_mm256_max_ps(v, _mm256_shuffle_ps(v, v, _MM_SHUFFLE(2, 3, 0, 1))));
  }
  static F loadu(const float* p) { return _mm256_loadu_ps(p); }
  static void storeu(float* p, F a) { _mm256_storeu_ps(p, a); }
  static F abs(F a) { return _mm256_andnot_ps(_mm256_set1_ps(-0.0f), a); }
  static void storeui(int* p, I a) { _mm256_storeu_si256(reinterpret_cast<I*>(p), a); }
  static F max(F a, F b) { return _mm256_max_ps(a, b); }  // a > b ? a : b
  static F negate(F a) { return _mm256_xor_ps(a, set(-0.0f)); }
  static M less(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
  static F select(M m, F a, F b) { return _mm256_blendv_ps(b, a, m); }  // m ? a : b
  // packets (simd_packet_kernels.h)
  static I loadui(const int* p) { return _mm256_loadu_si256(reinterpret_cast<const I*>(p)); }
  template <int N> static I slli(I a) { return _mm256_slli_epi32(a, N); }
  static unsigned equali(I a, I b) { return mask(_mm256_castsi256_ps(_mm256_cmpeq_epi32(a, b))); }
  static unsigned greater(F a, F b) { return mask(_mm256_cmp_ps(a, b, _CMP_GT_OQ)); }
  static unsigned notLess(F a, F b) { return mask(_mm256_cmp_ps(a, b, _CMP_NLT_UQ)); }
  static F div(F a, F b) { return _mm256_div_ps(a, b); }
  static F min(F a, F b) { return _mm256_min_ps(a, b); }
  static I choosei(unsigned m, I a, I b) {
    return _mm256_castps_si256(choose(m, _mm256_castsi256_ps(a), _mm256_castsi256_ps(b)));
  }
  static I ceil(F a) { return _mm256_cvtps_epi32(_mm256_ceil_ps(a)); }
  static I countLanes(I n, unsigned m) { return _mm256_add_epi32(n, choosei(m, seti(1), seti(0))); }  // n + 1 where m
  // The four floats at table + at[j] for each lane j, as four vectors
  // (column c: the floats table[at[j] + c]): eight loads, placed so that a
  // 4x4 transpose in each 128-bit half finishes it.
  static void rows4(const float* table, I at, F (&column)[4]) {
    alignas(32) int i[8];
    _mm256_store_si256(reinterpret_cast<I*>(i), at);
    F row[4];  // row[r]: lanes r and 4 + r, a half each
    for (int r = 0; r < 4; ++r)
      row[r] = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(table + i[r])), _mm_loadu_ps(table + i[4 + r]), 1);
    const F t0 = _mm256_unpacklo_ps(row[0], row[1]), t1 = _mm256_unpackhi_ps(row[0], row[1]);
    const F t2 = _mm256_unpacklo_ps(row[2], row[3]), t3 = _mm256_unpackhi_ps(row[2], row[3]);
    auto lo = [](F a, F b) { return _mm256_castpd_ps(_mm256_unpacklo_pd(_mm256_castps_pd(a), _mm256_castps_pd(b))); };
    auto hi = [](F a, F b) { return _mm256_castpd_ps(_mm256_unpackhi_pd(_mm256_castps_pd(a), _mm256_castps_pd(b))); };
    column[0] = lo(t0, t2), column[1] = hi(t0, t2), column[2] = lo(t1, t3), column[3] = hi(t1, t3);
  }
  static F choose(unsigned m, F a, F b) {  // bit j ? a : b
    const I bit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
    return select(_mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_and_si256(seti(int(m)), bit), bit)), a, b);
  }
};

constexpr Kernels kAvx2 = kernelsOf<Avx2>();

}  // namespace

const Kernels* avx2Kernels() { return &kAvx2; }

}  // namespace vol2::simd
