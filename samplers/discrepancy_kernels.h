// Internal interface between the discrepancy driver (discrepancy.cpp) and its SIMD tile kernels
// (discrepancy_avx2.cpp, discrepancy_avx512.cpp), which are compiled with their own -m flags and
// therefore must not include standard headers with inline functions (ODR: an AVX-512 copy of an
// inline std function could be picked for the whole program).
#pragma once
#include <cstdint>

namespace sph::detail {

// Structure-of-arrays copy of the unit vectors.
struct DiscPoints {
  const double* x;
  const double* y;
  const double* z;
  int n;
};

// What a tile kernel adds: sum of ln(mantissa) as an unevaluated pair (sum + comp), and the sum of
// the binary exponents of the products. The log1p kernel leaves expSum at 0 and adds the
// ln(1 + d/2) terms directly.
// Plain aggregate on purpose (no inline constructor to be emitted in a SIMD file).
struct DiscAcc {
  double sum;
  double comp;
  int64_t expSum;
};

// Maximal tile width: a row of a tile multiplies at most this many factors in [1, 2] spread over
// the lanes, so the products stay far below the double overflow threshold.
inline constexpr int kDiscTile = 512;

// Adds the pairs (i, j) with i in [i0, i1), j in [max(j0, i + 1), j1), j1 - j0 <= kDiscTile.
using DiscTileFn = void (*)(const DiscPoints& p, int i0, int i1, int j0, int j1, DiscAcc* acc);

// nullptr when the file was compiled without the instruction set (the driver then falls back).
DiscTileFn discTileAvx2();
DiscTileFn discTileAvx512();
DiscTileFn discTileAvx512Log1p();

}  // namespace sph::detail
