// AVX2 + FMA tile kernel of the discrepancy engine (see discrepancy.h for the algorithm).
// Compiled with -mavx2 -mfma (discrepancy.cmake); only called after a runtime CPU check.
#include "samplers/discrepancy_kernels.h"

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#include <sleef.h>

namespace sph::detail {
namespace {

struct Row {
  __m256d x, y, z;
};

inline __m256d factorFrom(const Row& r, __m256d x, __m256d y, __m256d z) {
  const __m256d dx = _mm256_sub_pd(r.x, x);
  const __m256d dy = _mm256_sub_pd(r.y, y);
  const __m256d dz = _mm256_sub_pd(r.z, z);
  const __m256d s = _mm256_fmadd_pd(dz, dz, _mm256_fmadd_pd(dy, dy, _mm256_mul_pd(dx, dx)));
  return _mm256_fmadd_pd(_mm256_set1_pd(0.5), _mm256_sqrt_pd(s), _mm256_set1_pd(1.0));
}

// 1 + |P_i - P_j| / 2 for the 4 points starting at j.
inline __m256d factor(const Row& r, const DiscPoints& p, int j) {
  return factorFrom(r, _mm256_loadu_pd(p.x + j), _mm256_loadu_pd(p.y + j), _mm256_loadu_pd(p.z + j));
}

// Same for the first `count` (< 4) points; the other lanes give exactly 1.
inline __m256d factorTail(const Row& r, const DiscPoints& p, int j, int count) {
  const __m256i m = _mm256_cmpgt_epi64(_mm256_set1_epi64x(count), _mm256_setr_epi64x(0, 1, 2, 3));
  const __m256d f = factorFrom(r, _mm256_maskload_pd(p.x + j, m), _mm256_maskload_pd(p.y + j, m),
                               _mm256_maskload_pd(p.z + j, m));
  return _mm256_blendv_pd(_mm256_set1_pd(1.0), f, _mm256_castsi256_pd(m));
}

// Knuth's TwoSum: s + c += v with the rounding error of the addition kept in c.
inline void twoSum(__m256d& s, __m256d& c, __m256d v) {
  const __m256d t = _mm256_add_pd(s, v);
  const __m256d bp = _mm256_sub_pd(t, s);
  const __m256d err = _mm256_add_pd(_mm256_sub_pd(s, _mm256_sub_pd(t, bp)), _mm256_sub_pd(v, bp));
  c = _mm256_add_pd(c, err);
  s = t;
}

inline void scalarTwoSum(double& s, double& c, double v) {
  const double t = s + v;
  const double bp = t - s;
  c += (s - (t - bp)) + (v - bp);
  s = t;
}

void tileProduct(const DiscPoints& p, int i0, int i1, int j0, int j1, DiscAcc* acc) {
  const __m256i mantMask = _mm256_set1_epi64x(0x000FFFFFFFFFFFFFll);
  const __m256i oneBits = _mm256_set1_epi64x(0x3FF0000000000000ll);
  const __m256i bias = _mm256_set1_epi64x(1023);
  __m256d s = _mm256_setzero_pd(), c = _mm256_setzero_pd();
  __m256i e = _mm256_setzero_si256();
  for (int i = i0; i < i1; ++i) {
    int j = j0 > i + 1 ? j0 : i + 1;
    if (j >= j1) continue;
    const Row r{_mm256_set1_pd(p.x[i]), _mm256_set1_pd(p.y[i]), _mm256_set1_pd(p.z[i])};
    // Two products for latency; each has <= kDiscTile/8 factors in [1, 2], product <= 2^128.
    __m256d p0 = _mm256_set1_pd(1.0), p1 = p0;
    for (; j + 8 <= j1; j += 8) {
      p0 = _mm256_mul_pd(p0, factor(r, p, j));
      p1 = _mm256_mul_pd(p1, factor(r, p, j + 4));
    }
    if (j + 4 <= j1) {
      p0 = _mm256_mul_pd(p0, factor(r, p, j));
      j += 4;
    }
    if (j < j1) p1 = _mm256_mul_pd(p1, factorTail(r, p, j, j1 - j));
    // Exact split of the product into 2^e * m, m in [1, 2): the product is >= 1 and finite.
    const __m256i bits = _mm256_castpd_si256(_mm256_mul_pd(p0, p1));
    e = _mm256_add_epi64(e, _mm256_sub_epi64(_mm256_srli_epi64(bits, 52), bias));
    const __m256d m = _mm256_castsi256_pd(_mm256_or_si256(_mm256_and_si256(bits, mantMask), oneBits));
    twoSum(s, c, Sleef_logd4_u10avx2(m));
  }
  alignas(32) double sv[4], cv[4];
  alignas(32) long long ev[4];
  _mm256_store_pd(sv, s);
  _mm256_store_pd(cv, c);
  _mm256_store_si256(reinterpret_cast<__m256i*>(ev), e);
  for (int k = 0; k < 4; ++k) {
    scalarTwoSum(acc->sum, acc->comp, sv[k]);
    acc->comp += cv[k];
    acc->expSum += ev[k];
  }
}

}  // namespace

DiscTileFn discTileAvx2() { return &tileProduct; }

}  // namespace sph::detail

#else

namespace sph::detail {
DiscTileFn discTileAvx2() { return nullptr; }
}  // namespace sph::detail

#endif
