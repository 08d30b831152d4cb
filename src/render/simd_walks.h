#pragma once
// simd.h's WalkFn in eight double lanes (AVX-512), for simd_avx512.cpp
// alone: PreparedFrame::walks and PreparedFrame::walk's clip and sample
// range for whole-volume frames, each operation the scalar code's, so the
// same numbers. A packet's rays take their walks eight at a time instead of
// one after another (short rays spent a third of a frame there).
#include <immintrin.h>

#include "render/simd.h"

namespace vol2::simd {
namespace {

struct WalkEight {
  __m512d dir[3];
  __m512d t0, t1;  // the clip to the box; t0 > t1: the ray misses it
};

inline __m512d broadcast(double v) { return _mm512_set1_pd(v); }

// The directions (forward + u right + v up) / sqrt(1 + u^2 + v^2), their
// inverses, and the clip to [0, hi] as clipToBox() makes it.
inline WalkEight clipEight(const WalkData& W, __m512d x, __m512d y) {
  const __m512d one = broadcast(1.0);
  const __m512d u = _mm512_add_pd(broadcast(W.u0), _mm512_mul_pd(x, broadcast(W.du)));
  const __m512d v = _mm512_add_pd(broadcast(W.v0), _mm512_mul_pd(y, broadcast(W.dv)));
  const __m512d s =
      _mm512_div_pd(one, _mm512_sqrt_pd(_mm512_add_pd(_mm512_add_pd(one, _mm512_mul_pd(u, u)), _mm512_mul_pd(v, v))));
  WalkEight e;
  e.t0 = _mm512_setzero_pd(), e.t1 = broadcast(__builtin_inf());
  for (int a = 0; a < 3; ++a) {
    const __m512d along = _mm512_add_pd(_mm512_add_pd(broadcast(W.forward[a]), _mm512_mul_pd(u, broadcast(W.right[a]))),
                                        _mm512_mul_pd(v, broadcast(W.up[a])));
    const __m512d d = e.dir[a] = _mm512_mul_pd(along, s), inv = _mm512_div_pd(one, d);
    const double o = W.eye[a];
    // a ray still along this axis: missing where the eye lies outside the box's extent
    const __mmask8 still = _mm512_cmp_pd_mask(d, _mm512_setzero_pd(), _CMP_EQ_OQ);
    const __m512d ta = _mm512_mul_pd(broadcast(0.0 - o), inv), tb = _mm512_mul_pd(broadcast(W.hi[a] - o), inv);
    // the nearer and the farther face (std::swap where ta > tb), then std::max(t0, near), std::min(t1, far)
    const __mmask8 swap = _mm512_cmp_pd_mask(ta, tb, _CMP_GT_OQ);
    const __m512d near = _mm512_mask_blend_pd(swap, ta, tb), far = _mm512_mask_blend_pd(swap, tb, ta);
    const __m512d t0 = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(e.t0, near, _CMP_LT_OQ), e.t0, near);
    const __m512d t1 = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(far, e.t1, _CMP_LT_OQ), e.t1, far);
    const bool outside = o < 0.0 || o > W.hi[a];
    e.t0 = _mm512_mask_blend_pd(still, t0, outside ? one : e.t0);
    e.t1 = _mm512_mask_blend_pd(still, t1, outside ? _mm512_setzero_pd() : e.t1);
  }
  return e;
}

// firstSampleAtOrAfter(t, step, invStep) in lanes (the lanes in `live`)
inline __m256i firstSampleEight(__m512d t, float step, double invStep, __mmask8 live) {
  __m256i k = _mm512_cvttpd_epi32(_mm512_roundscale_pd(_mm512_mul_pd(t, broadcast(invStep)), _MM_FROUND_TO_POS_INF));
  const __m256 stepLanes = _mm256_set1_ps(step);
  auto at = [&](__m256i i) { return _mm512_cvtps_pd(_mm256_mul_ps(_mm256_cvtepi32_ps(i), stepLanes)); };
  const __m256i ones = _mm256_set1_epi32(1);
  auto onesIn = [](__mmask8 m) {  // 1 in the lanes of m, else 0 (without AVX-512VL)
    return _mm512_castsi512_si256(_mm512_maskz_mov_epi32(__mmask16(m), _mm512_set1_epi32(1)));
  };
  for (__mmask8 up; (up = _mm512_mask_cmp_pd_mask(live, at(k), t, _CMP_LT_OQ));) k = _mm256_add_epi32(k, onesIn(up));
  for (__mmask8 down; (down = _mm512_mask_cmp_pd_mask(live, at(_mm256_sub_epi32(k, ones)), t, _CMP_GE_OQ));)
    k = _mm256_sub_epi32(k, onesIn(down));
  return k;
}

// rays [base, base + n) of x, y, n <= 8
inline void walkEight(const WalkData& W, const double* x, const double* y, int n, WalkLanes& out, int base) {
  const __mmask8 rays = __mmask8((1u << n) - 1);
  const WalkEight e = clipEight(W, _mm512_maskz_loadu_pd(rays, x + base), _mm512_maskz_loadu_pd(rays, y + base));
  const __mmask8 hit = _mm512_mask_cmp_pd_mask(rays, e.t0, e.t1, _CMP_NGT_UQ);  // !(t0 > t1)
  // sample 0 at the entry t0; the last sample before the next double above t1
  const __m256 t0 = _mm512_maskz_cvtpd_ps(hit, e.t0);
  const __m512d end = _mm512_castsi512_pd(_mm512_add_epi64(_mm512_castpd_si512(e.t1), _mm512_set1_epi64(1)));
  const __m256i after = firstSampleEight(_mm512_sub_pd(end, _mm512_cvtps_pd(t0)), W.step, W.invStep, hit);
  // at least the entry itself, however short the way
  const __m256i last = _mm256_max_epi32(_mm256_sub_epi32(after, _mm256_set1_epi32(1)), _mm256_setzero_si256());
  _mm256_storeu_ps(out.t0 + base, t0);
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.first + base), _mm256_setzero_si256());
  const __m512i lastOrNone = _mm512_mask_blend_epi32(__mmask16(hit), _mm512_set1_epi32(-1), _mm512_castsi256_si512(last));
  _mm256_storeu_si256(reinterpret_cast<__m256i*>(out.last + base), _mm512_castsi512_si256(lastOrNone));
  _mm256_storeu_ps(out.dx + base, _mm512_cvtpd_ps(e.dir[0]));
  _mm256_storeu_ps(out.dy + base, _mm512_cvtpd_ps(e.dir[1]));
  _mm256_storeu_ps(out.dz + base, _mm512_cvtpd_ps(e.dir[2]));
}

void walkRays(const WalkData& W, const double* x, const double* y, int n, WalkLanes& out) {
  for (int base = 0; base < n; base += 8) walkEight(W, x, y, n - base < 8 ? n - base : 8, out, base);
}

}  // namespace
}  // namespace vol2::simd
