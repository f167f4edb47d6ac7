// Internal interface between the drivers (discrepancy.cpp, pair_sum.cpp) and the SIMD tile kernels
// (kernels.cpp, one Highway source compiled for every SIMD target and chosen at run time).
#pragma once
#include <cstdint>

namespace sph::detail {

// Structure-of-arrays copy of the unit vectors. Each array holds n values followed by at least
// kDiscPad readable padding values, so a kernel may load a full vector past the last point (the
// padded lanes are masked out of every result).
struct DiscPoints {
  const double* x;
  const double* y;
  const double* z;
  int n;
};
inline constexpr int kDiscPad = 64;  // >= the widest vector (2048-bit SVE: 32 doubles)

// What a tile kernel adds, as an unevaluated pair (sum + comp), plus, for the product job, the sum
// of the binary exponents of the products (the other jobs leave expSum at 0).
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

// What a tile adds for each pair (L = ln(1 + |P_i - P_j| / 2)); weighted sums: MultiTileFn.
enum class TileJob {
  Product,  // ln of products of (1 + d/2), split as E ln 2 + sum ln m (unweighted)
  Log1p,    // L per pair (unweighted; for comparison with Product)
};

// SIMD instruction sets the kernels are compiled for. Best is what Highway's dynamic dispatch
// picks on the running CPU; the others name one target (for tests and benchmarks).
enum class SimdTarget { Best, Sse4, Avx2, Avx512 };

// Compiled in and supported by the running CPU.
bool simdAvailable(SimdTarget t);
// Highway's name of the target (e.g. "AVX3" for AVX-512, "AVX2"); Best resolves to the chosen one.
const char* simdTargetName(SimdTarget t);
// nullptr when the target is not compiled in.
DiscTileFn simdTile(TileJob job, SimdTarget t);

// Portable C++ versions of the jobs (Product and Log1p share the product algorithm's structure).
DiscTileFn scalarTile(TileJob job);

// Several weighted pair sums in one pass (pairSums): each pair's distance d and ln(1 + d/2) are
// computed once and added, times w_q,i w_q,j, into one accumulator per weight slot q and kernel,
// so k kernels x Q weight vectors cost about one kernel's pass. With `unit`, the unit-weight sums
// ride along: the product algorithm's ln sum for the Cui-Freeden kernel (bit for bit TileProduct)
// and sum d for the distance.
inline constexpr int kMultiSlots = 4;
struct MultiPoints {
  const double* x;
  const double* y;
  const double* z;
  const double* w[kMultiSlots];  // n + padding values each; slots [0, nw)
  int n;
};
struct MultiAcc {
  DiscAcc product;                // unit weights, Cui-Freeden: as TileProduct
  DiscAcc unitDist;               // unit weights: sum d
  DiscAcc log[kMultiSlots];       // sum w_i w_j ln(1 + d/2)
  DiscAcc dist[kMultiSlots];      // sum w_i w_j d
};
// Adds the pairs (i, j) with i in [i0, i1), j in [max(j0, i + 1), j1), j1 - j0 <= kDiscTile.
using MultiTileFn = void (*)(const MultiPoints& p, int i0, int i1, int j0, int j1, MultiAcc* acc);
// nw weight slots in [0, kMultiSlots]; cf / dist: which kernels; nullptr if the target is not
// compiled in (or nothing is asked for).
MultiTileFn simdMultiTile(int nw, bool cf, bool dist, bool unit, SimdTarget t);

// ln(1 + d/2) for d in [0, 2] as the SIMD tiles compute it (table of 16 reciprocals, degree-11
// polynomial, no division; < 1 ulp with FMA, see kernels.cpp), for tests: out[k] for d[k], k < n.
void simdLog1pHalf(const double* d, double* out, int n, SimdTarget t);

// Sums the tiles over all pairs i < j, in a fixed task decomposition and order, so the result does
// not depend on the thread count. Rows are split into blocks of kDiscTile; with parallel set,
// TBB runs the row blocks.
DiscAcc sumPairs(const DiscPoints& p, DiscTileFn tile, bool parallel);

}  // namespace sph::detail
