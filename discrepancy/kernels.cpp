// SIMD tile kernels of the discrepancy engine (see discrepancy.h for the algorithm), written once
// with Google Highway. foreach_target.h re-includes this file once per SIMD target (SSE4, AVX2,
// AVX-512, ...), each copy compiled for its instruction set; HWY_DYNAMIC_DISPATCH picks the best
// one the running CPU supports, so the library still runs on CPUs without AVX2 or AVX-512.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "discrepancy/kernels.cpp"
#include <algorithm>
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>

#include <cmath>
#include <stdexcept>

#include "discrepancy/kernels.h"

#ifndef SPH_DISCREPANCY_LOG1P_TABLE
#define SPH_DISCREPANCY_LOG1P_TABLE
namespace sph::detail {
// ln(1 + u), u in [0, 1]: bin k = the top 4 mantissa bits of 1 + u; invc ~ 1/(1 + (k + 1/2)/16)
// (invc = 1 in bin 0), -ln invc = lnHi[k] + lnLo[k] to ~1e-19 (long double).
inline constexpr int kLog1pBins = 16;
struct Log1pTable {
  alignas(64) double halfInvc[kLog1pBins];  // invc / 2 (exact)
  alignas(64) double invcM1[kLog1pBins];    // invc - 1 (exact)
  alignas(64) double lnHi[kLog1pBins];
  alignas(64) double lnLo[kLog1pBins];
};
const Log1pTable& log1pTable();
}  // namespace sph::detail
#endif

HWY_BEFORE_NAMESPACE();
namespace sph::detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;
using DI = hn::RebindToSigned<D>;
using DU = hn::RebindToUnsigned<D>;

// |P_i - P_j|^2 for the lanes starting at j; (rx, ry, rz) is P_i in every lane.
template <class P>
HWY_INLINE V Dist2(D d, V rx, V ry, V rz, const P& p, int j) {
  const V dx = hn::Sub(rx, hn::LoadU(d, p.x + j));
  const V dy = hn::Sub(ry, hn::LoadU(d, p.y + j));
  const V dz = hn::Sub(rz, hn::LoadU(d, p.z + j));
  return hn::MulAdd(dz, dz, hn::MulAdd(dy, dy, hn::Mul(dx, dx)));
}

// Knuth's TwoSum: s + c += v with the rounding error of the addition kept in c.
HWY_INLINE void TwoSum(V& s, V& c, V v) {
  const V t = hn::Add(s, v);
  const V bp = hn::Sub(t, s);
  c = hn::Add(c, hn::Add(hn::Sub(s, hn::Sub(t, bp)), hn::Sub(v, bp)));
  s = t;
}

HWY_INLINE void ScalarTwoSum(double& s, double& c, double v) {
  const double t = s + v;
  const double bp = t - s;
  c += (s - (t - bp)) + (v - bp);
  s = t;
}

// Adds the lanes to acc in lane order (deterministic).
HWY_INLINE void Finish(D d, V s, V c, hn::Vec<DI> e, DiscAcc* acc) {
  constexpr size_t kMax = HWY_MAX_BYTES / sizeof(double);
  HWY_ALIGN_MAX double sv[kMax], cv[kMax];
  HWY_ALIGN_MAX int64_t ev[kMax];
  hn::Store(s, d, sv);
  hn::Store(c, d, cv);
  hn::Store(e, DI(), ev);
  for (size_t k = 0; k < hn::Lanes(d); ++k) {
    ScalarTwoSum(acc->sum, acc->comp, sv[k]);
    acc->comp += cv[k];
    acc->expSum += ev[k];
  }
}

// sum_{pairs} ln(1 + d/2) as ln of products: each lane multiplies its factors (1 + d/2) in [1, 2]
// into two running products (for latency), whose product is split exactly into 2^e * m with m in
// [1, 2); the exponents are summed as integers, ln m with TwoSum. A row has at most kDiscTile
// factors over >= 1 lanes, so a product stays <= 2^kDiscTile, far below overflow.
void TileProduct(const DiscPoints& p, int i0, int i1, int j0, int j1, DiscAcc* acc) {
  const D d;
  const DI di;
  const DU du;
  const int n = static_cast<int>(hn::Lanes(d));
  const V one = hn::Set(d, 1.0), half = hn::Set(d, 0.5);
  const auto mantMask = hn::Set(du, 0x000FFFFFFFFFFFFFull);
  const auto oneBits = hn::Set(du, 0x3FF0000000000000ull);
  const auto bias = hn::Set(di, 1023);
  V s = hn::Zero(d), c = hn::Zero(d);
  auto e = hn::Zero(di);
  for (int i = i0; i < i1; ++i) {
    int j = j0 > i + 1 ? j0 : i + 1;
    if (j >= j1) continue;
    const V rx = hn::Set(d, p.x[i]), ry = hn::Set(d, p.y[i]), rz = hn::Set(d, p.z[i]);
    V p0 = one, p1 = one;
    for (; j + 2 * n <= j1; j += 2 * n) {
      p0 = hn::Mul(p0, hn::MulAdd(half, hn::Sqrt(Dist2(d, rx, ry, rz, p, j)), one));
      p1 = hn::Mul(p1, hn::MulAdd(half, hn::Sqrt(Dist2(d, rx, ry, rz, p, j + n)), one));
    }
    if (j + n <= j1) {
      p0 = hn::Mul(p0, hn::MulAdd(half, hn::Sqrt(Dist2(d, rx, ry, rz, p, j)), one));
      j += n;
    }
    if (j < j1) {  // padded lanes past j1 contribute a factor of exactly 1
      const V f = hn::MulAdd(half, hn::Sqrt(Dist2(d, rx, ry, rz, p, j)), one);
      p1 = hn::Mul(p1, hn::IfThenElse(hn::FirstN(d, static_cast<size_t>(j1 - j)), f, one));
    }
    // The product is >= 1 and finite: exponent and mantissa come straight from the bits.
    const auto bits = hn::BitCast(du, hn::Mul(p0, p1));
    e = hn::Add(e, hn::Sub(hn::BitCast(di, hn::ShiftRight<52>(bits)), bias));
    const V m = hn::BitCast(d, hn::Or(hn::And(bits, mantMask), oneBits));
    TwoSum(s, c, hn::Log(d, m));
  }
  Finish(d, s, c, e, acc);
}

// ln(1 + d/2) per pair for the Log1p job (Highway's log1p, <= 4 ulp), summed with TwoSum per lane.
void TileLog1p(const DiscPoints& p, int i0, int i1, int j0, int j1, DiscAcc* acc) {
  const D d;
  const int n = static_cast<int>(hn::Lanes(d));
  const V half = hn::Set(d, 0.5);
  V s = hn::Zero(d), c = hn::Zero(d);
  for (int i = i0; i < i1; ++i) {
    int j = j0 > i + 1 ? j0 : i + 1;
    if (j >= j1) continue;
    const V rx = hn::Set(d, p.x[i]), ry = hn::Set(d, p.y[i]), rz = hn::Set(d, p.z[i]);
    auto term = [&](int jj) HWY_ATTR { return hn::Log1p(d, hn::Mul(half, hn::Sqrt(Dist2(d, rx, ry, rz, p, jj)))); };
    for (; j + n <= j1; j += n) TwoSum(s, c, term(j));
    if (j < j1) TwoSum(s, c, hn::IfThenElseZero(hn::FirstN(d, static_cast<size_t>(j1 - j)), term(j)));
  }
  Finish(d, s, c, hn::Zero(DI()), acc);
}

// The table of Log1pHalf as the running target reads it: on AVX-512 held in registers (16 entries
// = two vectors, one two-register permute per lookup), elsewhere gathered from memory.
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
struct Log1pLookup {
  V halfInvc[2], invcM1[2], hi[2], lo[2];
  Log1pLookup(D d, const Log1pTable& t)
      : halfInvc{hn::LoadU(d, t.halfInvc), hn::LoadU(d, t.halfInvc + 8)},
        invcM1{hn::LoadU(d, t.invcM1), hn::LoadU(d, t.invcM1 + 8)},
        hi{hn::LoadU(d, t.lnHi), hn::LoadU(d, t.lnHi + 8)},
        lo{hn::LoadU(d, t.lnLo), hn::LoadU(d, t.lnLo + 8)} {}
};
static_assert(kLog1pBins == 16, "two 8-lane vectors per table");
HWY_INLINE V Pick(D, const V* two, hn::Vec<DI> idx) {
  return V{_mm512_permutex2var_pd(two[0].raw, idx.raw, two[1].raw)};
}
#else
struct Log1pLookup {
  const double *halfInvc, *invcM1, *hi, *lo;
  Log1pLookup(D, const Log1pTable& t) : halfInvc(t.halfInvc), invcM1(t.invcM1), hi(t.lnHi), lo(t.lnLo) {}
};
HWY_INLINE V Pick(D d, const double* table, hn::Vec<DI> idx) { return hn::GatherIndex(d, table, idx); }
#endif

// ln(1 + u) for u = dist/2 in [0, 1] without a division (the divider already has the square root
// to do): 1 + u = c (1 + r) with 1/c = invc from a 16-entry table indexed by the top mantissa bits
// of y = 1 + u (the caller's rounded fma(dist, 1/2, 1); it only picks the bin),
// r = (invc/2) dist + (invc - 1) in one FMA, |r| < 1/16 (bin 0, invc = 1, r = u) or < 1/35 (the
// other bins), and ln(1 + u) = -ln(invc) + log1p(r), log1p(r) = r + r^2 g(r) with g a degree-9
// Chebyshev fit (mpmath chebyfit on [-0.029, 0.0626], relative error of log1p(r) < 7e-19).
// -ln(invc) is tabulated as hi + lo and hi + r is formed exactly (Fast2Sum: |hi| >= |r| or hi = 0).
// Error: the final rounding (1/2 ulp) plus r's rounding (about 1/4 ulp of the result at most):
// 0.75 ulp measured over 2e6 random arguments with FMA (tests/discrepancy checks < 1 ulp; about
// 1 ulp on SSE4, where MulAdd rounds twice). On AVX-512 the table lives in registers, so no
// gathers: 20 % less time per pair than a 128-entry gather table with a degree-8 Taylor polynomial
// for one weighted sum, 12 % less for the fused two-kernel pass (bench_pair_sums, one thread).
HWY_INLINE V Log1pHalf(D d, V dist, V y, const Log1pLookup& t) {
  const DU du;
  const DI di;
  // u may exceed 1 by a rounding (|P_i - P_j| of renormalized points): keep y in the last bin.
  const V yb = hn::Min(y, hn::Set(d, 0x1.fffffffffffffp0));
  const auto idx = hn::BitCast(di, hn::And(hn::ShiftRight<48>(hn::BitCast(du, yb)), hn::Set(du, kLog1pBins - 1)));
  const V r = hn::MulAdd(Pick(d, t.halfInvc, idx), dist, Pick(d, t.invcM1, idx));
  V g = hn::Set(d, 0.0783683078021888);
  g = hn::MulAdd(g, r, hn::Set(d, -0.0994747926032207));
  g = hn::MulAdd(g, r, hn::Set(d, 0.11112186094007856));
  g = hn::MulAdd(g, r, hn::Set(d, -0.12500108792243406));
  g = hn::MulAdd(g, r, hn::Set(d, 0.14285714835588761));
  g = hn::MulAdd(g, r, hn::Set(d, -0.16666666601427743));
  g = hn::MulAdd(g, r, hn::Set(d, 0.1999999999943427));
  g = hn::MulAdd(g, r, hn::Set(d, -0.2500000000001324));
  g = hn::MulAdd(g, r, hn::Set(d, 0.3333333333333341));
  g = hn::MulAdd(g, r, hn::Set(d, -0.5));
  const V tail = hn::MulAdd(hn::Mul(r, r), g, Pick(d, t.lo, idx));
  const V hi = Pick(d, t.hi, idx);
  const V sum = hn::Add(hi, r);
  const V err = hn::Sub(r, hn::Sub(sum, hi));
  return hn::Add(sum, hn::Add(err, tail));
}

// One step of TileMulti over the lanes at jj (kMasked: only the first `m` lanes count).
template <int kW, bool kCF, bool kDist, bool kUnit, bool kMasked, class M>
HWY_INLINE void MultiStep(D d, const MultiPoints& p, const Log1pLookup& t, int jj, V rx, V ry, V rz, V& prod, V& aU,
                          V* aL, V* aD, M m) {
  const V one = hn::Set(d, 1.0);
  const V dist = hn::Sqrt(Dist2(d, rx, ry, rz, p, jj));
  const V f = hn::MulAdd(hn::Set(d, 0.5), dist, one);  // 1 + d/2: TileProduct's factor
  if constexpr (kCF && kUnit) prod = hn::Mul(prod, kMasked ? hn::IfThenElse(m, f, one) : f);
  if constexpr (kDist && kUnit) aU = hn::Add(aU, kMasked ? hn::IfThenElseZero(m, dist) : dist);
  if constexpr (kW > 0) {
    V lg = hn::Zero(d);
    if constexpr (kCF) lg = Log1pHalf(d, dist, f, t);
    for (int q = 0; q < kW; ++q) {
      V wq = hn::LoadU(d, p.w[q] + jj);
      if constexpr (kMasked) wq = hn::IfThenElseZero(m, wq);
      if constexpr (kCF) aL[q] = hn::MulAdd(wq, lg, aL[q]);
      if constexpr (kDist) aD[q] = hn::MulAdd(wq, dist, aD[q]);
    }
  }
}

// The pairs of a tile for kW weight slots and the chosen kernels (see MultiAcc). A row's terms are
// summed per lane without compensation (at most kDiscTile / lanes terms per lane), times
// w_i, into TwoSum-compensated tile sums. The unit-weight product follows TileProduct's order
// exactly, so with kCF and kUnit it returns TileProduct's sums bit for bit.
template <int kW, bool kCF, bool kDist, bool kUnit>
void TileMulti(const MultiPoints& p, int i0, int i1, int j0, int j1, MultiAcc* acc) {
  constexpr int kA = std::max(kW, 1);
  const D d;
  const DI di;
  const DU du;
  const Log1pLookup t(d, log1pTable());
  const int n = static_cast<int>(hn::Lanes(d));
  const V one = hn::Set(d, 1.0);
  const auto mantMask = hn::Set(du, 0x000FFFFFFFFFFFFFull);
  const auto oneBits = hn::Set(du, 0x3FF0000000000000ull);
  const auto bias = hn::Set(di, 1023);
  const auto all = hn::FirstN(d, static_cast<size_t>(n));
  V sP = hn::Zero(d), cP = hn::Zero(d), sU = hn::Zero(d), cU = hn::Zero(d);
  auto e = hn::Zero(di);
  V sL[kA], cL[kA], sD[kA], cD[kA];
  for (int q = 0; q < kA; ++q) sL[q] = cL[q] = sD[q] = cD[q] = hn::Zero(d);
  for (int i = i0; i < i1; ++i) {
    int j = j0 > i + 1 ? j0 : i + 1;
    if (j >= j1) continue;
    const V rx = hn::Set(d, p.x[i]), ry = hn::Set(d, p.y[i]), rz = hn::Set(d, p.z[i]);
    V p0 = one, p1 = one, aU = hn::Zero(d);
    V aL[kA], aD[kA];
    for (int q = 0; q < kA; ++q) aL[q] = aD[q] = hn::Zero(d);
    for (; j + 2 * n <= j1; j += 2 * n) {
      MultiStep<kW, kCF, kDist, kUnit, false>(d, p, t, j, rx, ry, rz, p0, aU, aL, aD, all);
      MultiStep<kW, kCF, kDist, kUnit, false>(d, p, t, j + n, rx, ry, rz, p1, aU, aL, aD, all);
    }
    if (j + n <= j1) {
      MultiStep<kW, kCF, kDist, kUnit, false>(d, p, t, j, rx, ry, rz, p0, aU, aL, aD, all);
      j += n;
    }
    if (j < j1)
      MultiStep<kW, kCF, kDist, kUnit, true>(d, p, t, j, rx, ry, rz, p1, aU, aL, aD,
                                             hn::FirstN(d, static_cast<size_t>(j1 - j)));
    if constexpr (kCF && kUnit) {
      const auto bits = hn::BitCast(du, hn::Mul(p0, p1));
      e = hn::Add(e, hn::Sub(hn::BitCast(di, hn::ShiftRight<52>(bits)), bias));
      const V m = hn::BitCast(d, hn::Or(hn::And(bits, mantMask), oneBits));
      TwoSum(sP, cP, hn::Log(d, m));
    }
    if constexpr (kDist && kUnit) TwoSum(sU, cU, aU);
    for (int q = 0; q < kW; ++q) {
      const V wi = hn::Set(d, p.w[q][i]);
      if constexpr (kCF) TwoSum(sL[q], cL[q], hn::Mul(wi, aL[q]));
      if constexpr (kDist) TwoSum(sD[q], cD[q], hn::Mul(wi, aD[q]));
    }
  }
  const auto noExp = hn::Zero(di);
  if constexpr (kCF && kUnit) Finish(d, sP, cP, e, &acc->product);
  if constexpr (kDist && kUnit) Finish(d, sU, cU, noExp, &acc->unitDist);
  for (int q = 0; q < kW; ++q) {
    if constexpr (kCF) Finish(d, sL[q], cL[q], noExp, &acc->log[q]);
    if constexpr (kDist) Finish(d, sD[q], cD[q], noExp, &acc->dist[q]);
  }
}

template <int kW, bool kCF, bool kDist>
MultiTileFn PickUnit(bool unit) {
  return unit ? &TileMulti<kW, kCF, kDist, true> : &TileMulti<kW, kCF, kDist, false>;
}
template <int kW>
MultiTileFn PickKernels(bool cf, bool dist, bool unit) {
  if (cf && dist) return PickUnit<kW, true, true>(unit);
  return cf ? PickUnit<kW, true, false>(unit) : PickUnit<kW, false, true>(unit);
}
MultiTileFn GetMultiTile(int nw, bool cf, bool dist, bool unit) {
  if ((!cf && !dist) || (nw == 0 && !unit)) return nullptr;
  switch (nw) {
    case 0: return PickKernels<0>(cf, dist, unit);
    case 1: return PickKernels<1>(cf, dist, unit);
    case 2: return PickKernels<2>(cf, dist, unit);
    case 3: return PickKernels<3>(cf, dist, unit);
    case 4: return PickKernels<4>(cf, dist, unit);
    default: return nullptr;
  }
}
static_assert(kMultiSlots == 4, "GetMultiTile instantiates 0..4 slots");

void Log1pHalfBatch(const double* dist, double* out, int count) {
  const D d;
  const int n = static_cast<int>(hn::Lanes(d));
  const Log1pLookup t(d, log1pTable());
  HWY_ALIGN_MAX double buf[HWY_MAX_BYTES / sizeof(double)] = {};
  for (int k = 0; k < count; k += n) {
    const int m = count - k < n ? count - k : n;
    for (int l = 0; l < n; ++l) buf[l] = l < m ? dist[k + l] : 0.0;
    const V dist = hn::Load(d, buf);
    hn::Store(Log1pHalf(d, dist, hn::MulAdd(hn::Set(d, 0.5), dist, hn::Set(d, 1.0)), t), d, buf);
    for (int l = 0; l < m; ++l) out[k + l] = buf[l];
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace sph::detail
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sph::detail {

HWY_EXPORT(TileProduct);
HWY_EXPORT(TileLog1p);
HWY_EXPORT(GetMultiTile);
HWY_EXPORT(Log1pHalfBatch);

const Log1pTable& log1pTable() {
  static const Log1pTable table = [] {
    Log1pTable t{};
    for (int k = 0; k < kLog1pBins; ++k) {
      const double invc = k == 0 ? 1.0 : static_cast<double>(1.0L / (1.0L + (k + 0.5L) / kLog1pBins));
      t.halfInvc[k] = 0.5 * invc;
      t.invcM1[k] = invc - 1;  // exact: invc in [1/2, 1]
      const long double v = -std::log(static_cast<long double>(invc));
      t.lnHi[k] = static_cast<double>(v);
      t.lnLo[k] = static_cast<double>(v - static_cast<long double>(t.lnHi[k]));
    }
    return t;
  }();
  return table;
}

namespace {

// Dynamic dispatch: every call goes to the best target of the running CPU.
void bestProduct(const DiscPoints& p, int i0, int i1, int j0, int j1, DiscAcc* acc) {
  HWY_DYNAMIC_DISPATCH(TileProduct)(p, i0, i1, j0, j1, acc);
}
void bestLog1p(const DiscPoints& p, int i0, int i1, int j0, int j1, DiscAcc* acc) {
  HWY_DYNAMIC_DISPATCH(TileLog1p)(p, i0, i1, j0, j1, acc);
}
void bestLog1pHalf(const double* d, double* out, int n) { HWY_DYNAMIC_DISPATCH(Log1pHalfBatch)(d, out, n); }

int64_t targetBit(SimdTarget t) {
  switch (t) {
    case SimdTarget::Sse4: return HWY_SSE4;
    case SimdTarget::Avx2: return HWY_AVX2;
    case SimdTarget::Avx512: return HWY_AVX3;
    case SimdTarget::Best: break;
  }
  // The target dynamic dispatch picks: the best (lowest bit) compiled target the CPU supports.
  const int64_t usable = hwy::SupportedTargets() & HWY_TARGETS;
  return usable & -usable;
}

using MultiGetter = MultiTileFn (*)(int, bool, bool, bool);
using Log1pBatchFn = void (*)(const double*, double*, int);
struct Kernels {
  DiscTileFn product, log1p;
  MultiGetter multi;
  Log1pBatchFn log1pHalf;
};
#define SPH_KERNELS(NS) Kernels{&NS::TileProduct, &NS::TileLog1p, &NS::GetMultiTile, &NS::Log1pHalfBatch}

// The kernels of one named target, if it was compiled (HWY_TARGETS lists the compiled ones).
Kernels namedKernels(SimdTarget t) {
  switch (t) {
#if HWY_TARGETS & HWY_SSE4
    case SimdTarget::Sse4: return SPH_KERNELS(N_SSE4);
#endif
#if HWY_TARGETS & HWY_AVX2
    case SimdTarget::Avx2: return SPH_KERNELS(N_AVX2);
#endif
#if HWY_TARGETS & HWY_AVX3
    case SimdTarget::Avx512: return SPH_KERNELS(N_AVX3);
#endif
    case SimdTarget::Best: return Kernels{&bestProduct, &bestLog1p, nullptr, &bestLog1pHalf};
    default: break;
  }
  return Kernels{nullptr, nullptr, nullptr, nullptr};
}
#undef SPH_KERNELS

}  // namespace

bool simdAvailable(SimdTarget t) {
  if (t == SimdTarget::Best) return true;
  return namedKernels(t).product != nullptr && (hwy::SupportedTargets() & targetBit(t)) != 0;
}

const char* simdTargetName(SimdTarget t) { return hwy::TargetName(targetBit(t)); }

DiscTileFn simdTile(TileJob job, SimdTarget t) {
  const Kernels k = namedKernels(t);
  switch (job) {
    case TileJob::Product: return k.product;
    case TileJob::Log1p: return k.log1p;
  }
  return nullptr;
}

MultiTileFn simdMultiTile(int nw, bool cf, bool dist, bool unit, SimdTarget t) {
  // The getter runs on the chosen target and returns that target's tile (HWY_DYNAMIC_DISPATCH
  // resolves Best once).
  if (t == SimdTarget::Best) return HWY_DYNAMIC_DISPATCH(GetMultiTile)(nw, cf, dist, unit);
  const Kernels k = namedKernels(t);
  return k.multi ? k.multi(nw, cf, dist, unit) : nullptr;
}

void simdLog1pHalf(const double* d, double* out, int n, SimdTarget t) {
  const Kernels k = namedKernels(t);
  if (!k.log1pHalf) throw std::invalid_argument("simdLog1pHalf: SIMD target not compiled in");
  k.log1pHalf(d, out, n);
}

}  // namespace sph::detail
#endif  // HWY_ONCE
