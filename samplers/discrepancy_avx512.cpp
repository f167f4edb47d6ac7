// AVX-512F tile kernels of the discrepancy engine (see discrepancy.h for the algorithm).
// Compiled with -mavx512f (discrepancy.cmake); only called after a runtime CPU check.
#include "samplers/discrepancy_kernels.h"

#if defined(__AVX512F__) && defined(__FMA__)
#include <immintrin.h>
#include <sleef.h>

// GCC 12 warns falsely inside _mm512_sqrt_pd/_mm512_mul_pd (their undefined pass-through operand).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace sph::detail {
namespace {

struct Row {
  __m512d x, y, z;
};

// |P_i - P_j|^2 for the 8 points starting at j.
inline __m512d dist2(const Row& r, const DiscPoints& p, int j) {
  const __m512d dx = _mm512_sub_pd(r.x, _mm512_loadu_pd(p.x + j));
  const __m512d dy = _mm512_sub_pd(r.y, _mm512_loadu_pd(p.y + j));
  const __m512d dz = _mm512_sub_pd(r.z, _mm512_loadu_pd(p.z + j));
  return _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)));
}

// Same for the first `count` (< 8) points; lanes past them hold garbage the callers mask.
inline __m512d dist2Tail(const Row& r, const DiscPoints& p, int j, __mmask8 m) {
  const __m512d dx = _mm512_sub_pd(r.x, _mm512_maskz_loadu_pd(m, p.x + j));
  const __m512d dy = _mm512_sub_pd(r.y, _mm512_maskz_loadu_pd(m, p.y + j));
  const __m512d dz = _mm512_sub_pd(r.z, _mm512_maskz_loadu_pd(m, p.z + j));
  return _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)));
}

inline __mmask8 tailMask(int count) { return static_cast<__mmask8>((1u << count) - 1u); }

// 1 + |P_i - P_j| / 2.
inline __m512d factor(const Row& r, const DiscPoints& p, int j) {
  return _mm512_fmadd_pd(_mm512_set1_pd(0.5), _mm512_sqrt_pd(dist2(r, p, j)), _mm512_set1_pd(1.0));
}
inline __m512d factorTail(const Row& r, const DiscPoints& p, int j, int count) {
  const __mmask8 m = tailMask(count);
  const __m512d f =
      _mm512_fmadd_pd(_mm512_set1_pd(0.5), _mm512_sqrt_pd(dist2Tail(r, p, j, m)), _mm512_set1_pd(1.0));
  return _mm512_mask_blend_pd(m, _mm512_set1_pd(1.0), f);  // masked lanes: factor exactly 1
}

// Knuth's TwoSum: s + c += v with the rounding error of the addition kept in c.
inline void twoSum(__m512d& s, __m512d& c, __m512d v) {
  const __m512d t = _mm512_add_pd(s, v);
  const __m512d bp = _mm512_sub_pd(t, s);
  const __m512d err = _mm512_add_pd(_mm512_sub_pd(s, _mm512_sub_pd(t, bp)), _mm512_sub_pd(v, bp));
  c = _mm512_add_pd(c, err);
  s = t;
}

inline void scalarTwoSum(double& s, double& c, double v) {
  const double t = s + v;
  const double bp = t - s;
  c += (s - (t - bp)) + (v - bp);
  s = t;
}

void finish(__m512d s, __m512d c, __m512i e, DiscAcc* acc) {
  alignas(64) double sv[8], cv[8];
  alignas(64) long long ev[8];
  _mm512_store_pd(sv, s);
  _mm512_store_pd(cv, c);
  _mm512_store_si512(reinterpret_cast<void*>(ev), e);
  for (int k = 0; k < 8; ++k) {
    scalarTwoSum(acc->sum, acc->comp, sv[k]);
    acc->comp += cv[k];
    acc->expSum += ev[k];
  }
}

void tileProduct(const DiscPoints& p, int i0, int i1, int j0, int j1, DiscAcc* acc) {
  const __m512i mantMask = _mm512_set1_epi64(0x000FFFFFFFFFFFFFll);
  const __m512i oneBits = _mm512_set1_epi64(0x3FF0000000000000ll);
  const __m512i bias = _mm512_set1_epi64(1023);
  __m512d s = _mm512_setzero_pd(), c = _mm512_setzero_pd();
  __m512i e = _mm512_setzero_si512();
  for (int i = i0; i < i1; ++i) {
    int j = j0 > i + 1 ? j0 : i + 1;
    if (j >= j1) continue;
    const Row r{_mm512_set1_pd(p.x[i]), _mm512_set1_pd(p.y[i]), _mm512_set1_pd(p.z[i])};
    // Two independent products for latency; each has <= kDiscTile/16 factors in [1, 2].
    __m512d p0 = _mm512_set1_pd(1.0), p1 = p0;
    for (; j + 16 <= j1; j += 16) {
      p0 = _mm512_mul_pd(p0, factor(r, p, j));
      p1 = _mm512_mul_pd(p1, factor(r, p, j + 8));
    }
    if (j + 8 <= j1) {
      p0 = _mm512_mul_pd(p0, factor(r, p, j));
      j += 8;
    }
    if (j < j1) p1 = _mm512_mul_pd(p1, factorTail(r, p, j, j1 - j));
    // Exact split of the product into 2^e * m, m in [1, 2): the product is >= 1 and finite.
    const __m512i bits = _mm512_castpd_si512(_mm512_mul_pd(p0, p1));
    e = _mm512_add_epi64(e, _mm512_sub_epi64(_mm512_srli_epi64(bits, 52), bias));
    const __m512d m = _mm512_castsi512_pd(_mm512_or_si512(_mm512_and_si512(bits, mantMask), oneBits));
    twoSum(s, c, Sleef_logd8_u10avx512f(m));
  }
  finish(s, c, e, acc);
}

// Per-pair SLEEF log1p(|P_i - P_j| / 2), kept to measure what the product form saves.
void tileLog1p(const DiscPoints& p, int i0, int i1, int j0, int j1, DiscAcc* acc) {
  __m512d s = _mm512_setzero_pd(), c = _mm512_setzero_pd();
  const __m512d half = _mm512_set1_pd(0.5);
  for (int i = i0; i < i1; ++i) {
    int j = j0 > i + 1 ? j0 : i + 1;
    if (j >= j1) continue;
    const Row r{_mm512_set1_pd(p.x[i]), _mm512_set1_pd(p.y[i]), _mm512_set1_pd(p.z[i])};
    for (; j + 8 <= j1; j += 8)
      twoSum(s, c, Sleef_log1pd8_u10avx512f(_mm512_mul_pd(half, _mm512_sqrt_pd(dist2(r, p, j)))));
    if (j < j1) {
      const __mmask8 m = tailMask(j1 - j);
      const __m512d y = _mm512_maskz_mul_pd(m, half, _mm512_sqrt_pd(dist2Tail(r, p, j, m)));
      twoSum(s, c, Sleef_log1pd8_u10avx512f(y));  // masked lanes: log1p(0) = 0
    }
  }
  finish(s, c, _mm512_setzero_si512(), acc);
}

}  // namespace

DiscTileFn discTileAvx512() { return &tileProduct; }
DiscTileFn discTileAvx512Log1p() { return &tileLog1p; }

}  // namespace sph::detail

#else

namespace sph::detail {
DiscTileFn discTileAvx512() { return nullptr; }
DiscTileFn discTileAvx512Log1p() { return nullptr; }
}  // namespace sph::detail

#endif
