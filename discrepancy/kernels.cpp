// SIMD tile kernels of the discrepancy engine (see discrepancy.h for the algorithm), written once
// with Google Highway. foreach_target.h re-includes this file once per SIMD target (SSE4, AVX2,
// AVX-512, ...), each copy compiled for its instruction set; HWY_DYNAMIC_DISPATCH picks the best
// one the running CPU supports, so the library still runs on CPUs without AVX2 or AVX-512.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "discrepancy/kernels.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h

#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>

#include "discrepancy/kernels.h"

HWY_BEFORE_NAMESPACE();
namespace sph::detail {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;
using DI = hn::RebindToSigned<D>;
using DU = hn::RebindToUnsigned<D>;

// |P_i - P_j|^2 for the lanes starting at j; (rx, ry, rz) is P_i in every lane.
HWY_INLINE V Dist2(D d, V rx, V ry, V rz, const DiscPoints& p, int j) {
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

// Per-pair terms f(d) (times w_i w_j when weighted), summed with TwoSum in each lane.
template <TileJob kJob>
HWY_INLINE V PairTerm(D d, V d2) {
  const V dist = hn::Sqrt(d2);
  if constexpr (kJob == TileJob::WeightedDistance) return dist;
  return hn::Log1p(d, hn::Mul(hn::Set(d, 0.5), dist));
}

template <TileJob kJob>
void TilePairs(const DiscPoints& p, int i0, int i1, int j0, int j1, DiscAcc* acc) {
  constexpr bool kWeighted = kJob != TileJob::Log1p;
  const D d;
  const int n = static_cast<int>(hn::Lanes(d));
  V s = hn::Zero(d), c = hn::Zero(d);
  for (int i = i0; i < i1; ++i) {
    int j = j0 > i + 1 ? j0 : i + 1;
    if (j >= j1) continue;
    const V rx = hn::Set(d, p.x[i]), ry = hn::Set(d, p.y[i]), rz = hn::Set(d, p.z[i]);
    const V wi = hn::Set(d, kWeighted ? p.w[i] : 1.0);
    auto term = [&](int jj) HWY_ATTR {
      const V t = PairTerm<kJob>(d, Dist2(d, rx, ry, rz, p, jj));
      if constexpr (kWeighted) return hn::Mul(hn::Mul(wi, hn::LoadU(d, p.w + jj)), t);
      return t;
    };
    for (; j + n <= j1; j += n) TwoSum(s, c, term(j));
    if (j < j1) TwoSum(s, c, hn::IfThenElseZero(hn::FirstN(d, static_cast<size_t>(j1 - j)), term(j)));
  }
  Finish(d, s, c, hn::Zero(DI()), acc);
}

void TileLog1p(const DiscPoints& p, int i0, int i1, int j0, int j1, DiscAcc* acc) {
  TilePairs<TileJob::Log1p>(p, i0, i1, j0, j1, acc);
}
void TileWeightedLog1p(const DiscPoints& p, int i0, int i1, int j0, int j1, DiscAcc* acc) {
  TilePairs<TileJob::WeightedLog1p>(p, i0, i1, j0, j1, acc);
}
void TileWeightedDistance(const DiscPoints& p, int i0, int i1, int j0, int j1, DiscAcc* acc) {
  TilePairs<TileJob::WeightedDistance>(p, i0, i1, j0, j1, acc);
}

}  // namespace HWY_NAMESPACE
}  // namespace sph::detail
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sph::detail {

HWY_EXPORT(TileProduct);
HWY_EXPORT(TileLog1p);
HWY_EXPORT(TileWeightedLog1p);
HWY_EXPORT(TileWeightedDistance);

namespace {

// Dynamic dispatch: every call goes to the best target of the running CPU.
void bestProduct(const DiscPoints& p, int i0, int i1, int j0, int j1, DiscAcc* acc) {
  HWY_DYNAMIC_DISPATCH(TileProduct)(p, i0, i1, j0, j1, acc);
}
void bestLog1p(const DiscPoints& p, int i0, int i1, int j0, int j1, DiscAcc* acc) {
  HWY_DYNAMIC_DISPATCH(TileLog1p)(p, i0, i1, j0, j1, acc);
}
void bestWeightedLog1p(const DiscPoints& p, int i0, int i1, int j0, int j1, DiscAcc* acc) {
  HWY_DYNAMIC_DISPATCH(TileWeightedLog1p)(p, i0, i1, j0, j1, acc);
}
void bestWeightedDistance(const DiscPoints& p, int i0, int i1, int j0, int j1, DiscAcc* acc) {
  HWY_DYNAMIC_DISPATCH(TileWeightedDistance)(p, i0, i1, j0, j1, acc);
}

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

struct Kernels {
  DiscTileFn product, log1p, weightedLog1p, weightedDistance;
};
#define SPH_KERNELS(NS) Kernels{&NS::TileProduct, &NS::TileLog1p, &NS::TileWeightedLog1p, &NS::TileWeightedDistance}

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
    case SimdTarget::Best: return Kernels{&bestProduct, &bestLog1p, &bestWeightedLog1p, &bestWeightedDistance};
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
    case TileJob::WeightedLog1p: return k.weightedLog1p;
    case TileJob::WeightedDistance: return k.weightedDistance;
  }
  return nullptr;
}

}  // namespace sph::detail
#endif  // HWY_ONCE
