// Driver of pairSum / pairSums: weight checks, grouping of the weight vectors into passes, the
// multi-sum tiles over all pairs, exact final sums.
#include "discrepancy/pair_sum.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "discrepancy/detail.h"

namespace sph {
namespace {

using detail::DD;
using detail::DiscAcc;
using detail::MultiAcc;
using detail::MultiPoints;
using detail::kDiscPad;
using detail::kDiscTile;
using detail::kMultiSlots;

void checkWeights(std::span<const Vec3> points, std::span<const double> weights) {
  if (weights.empty()) return;
  if (weights.size() != points.size())
    throw std::invalid_argument("pairSum: " + std::to_string(weights.size()) + " weights for " +
                                std::to_string(points.size()) + " points");
  for (size_t i = 0; i < weights.size(); ++i)
    if (!std::isfinite(weights[i]))
      throw std::invalid_argument("pairSum: weight " + std::to_string(i) + " is not finite");
}

bool allEqual(std::span<const double> w) {
  return std::all_of(w.begin(), w.end(), [&](double v) { return v == w[0]; });
}

void addTo(DiscAcc& a, double v) {
  double t, e;
  detail::twoSum(a.sum, v, t, e);
  a.comp += e;
  a.sum = t;
}

// Portable multi-sum tile (DiscrepancyKernel::Scalar): std::log1p per pair, TwoSum per term; the
// unit-weight Cui-Freeden sum is left to the scalar product algorithm.
void scalarMultiTile(const MultiPoints& p, int nw, bool cf, bool dist, bool unit, int i0, int i1, int j0, int j1,
                     MultiAcc* a) {
  for (int i = i0; i < i1; ++i) {
    const double xi = p.x[i], yi = p.y[i], zi = p.z[i];
    for (int j = std::max(j0, i + 1); j < j1; ++j) {
      const double dx = xi - p.x[j], dy = yi - p.y[j], dz = zi - p.z[j];
      const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
      const double lg = cf ? std::log1p(0.5 * d) : 0.0;
      if (unit && dist) addTo(a->unitDist, d);
      for (int q = 0; q < nw; ++q) {
        const double wij = p.w[q][i] * p.w[q][j];
        if (cf) addTo(a->log[q], wij * lg);
        if (dist) addTo(a->dist[q], wij * d);
      }
    }
  }
}

// All pairs i < j in the task decomposition of the D(N) engine (row blocks of kDiscTile, task k
// takes blocks k and nb-1-k, each task its own accumulator, added in task order).
template <class Tile>
MultiAcc sumMulti(int n, const Tile& tile, bool parallel) {
  const int nb = (n + kDiscTile - 1) / kDiscTile;
  const int ntask = (nb + 1) / 2;
  std::vector<MultiAcc> acc(size_t(ntask), MultiAcc{});
  auto rowBlock = [&](int b, MultiAcc* a) {
    const int i0 = b * kDiscTile, i1 = std::min(n, i0 + kDiscTile);
    for (int j0 = i0; j0 < n; j0 += kDiscTile) tile(i0, i1, j0, std::min(n, j0 + kDiscTile), a);
  };
  auto task = [&](int k) {
    rowBlock(k, &acc[size_t(k)]);
    if (nb - 1 - k != k) rowBlock(nb - 1 - k, &acc[size_t(k)]);
  };
  if (parallel && ntask > 1)
    tbb::parallel_for(0, ntask, task);
  else
    for (int k = 0; k < ntask; ++k) task(k);
  MultiAcc total{};
  auto combine = [](DiscAcc& t, const DiscAcc& a) {
    const DD s = detail::add(DD{t.sum, t.comp}, DD{a.sum, a.comp});
    t = {s.hi, s.lo, t.expSum + a.expSum};
  };
  for (const MultiAcc& a : acc) {
    combine(total.product, a.product);
    combine(total.unitDist, a.unitDist);
    for (int q = 0; q < kMultiSlots; ++q) {
      combine(total.log[q], a.log[q]);
      combine(total.dist[q], a.dist[q]);
    }
  }
  return total;
}

detail::SimdTarget simdTargetOf(DiscrepancyKernel k) {
  switch (k) {
    case DiscrepancyKernel::Sse4: return detail::SimdTarget::Sse4;
    case DiscrepancyKernel::Avx2: return detail::SimdTarget::Avx2;
    case DiscrepancyKernel::Avx512: return detail::SimdTarget::Avx512;
    default: return detail::SimdTarget::Best;
  }
}

DD twice(const DiscAcc& a) { return {2 * a.sum, 2 * a.comp}; }  // exact doubling

}  // namespace

std::string_view toString(PairKernel k) {
  switch (k) {
    case PairKernel::CuiFreeden: return "cui-freeden";
    case PairKernel::Distance: return "distance";
  }
  return "?";
}

namespace {

// Which sum each weight vector needs: slot -1 is the unit-weight sums times c^2 (constant vectors;
// with the Log1p kernel they get a per-pair slot instead); identical vectors share a slot.
struct SlotUse {
  int slot;
  double c;
};

struct WeightSlots {
  std::vector<SlotUse> use;
  std::vector<std::vector<double>> w;  // padded copies
  std::vector<DD> sum;                 // sum of the weights of each slot
  bool unit = false;                   // some vector uses the unit-weight sums
};

WeightSlots weightSlots(std::span<const std::span<const double>> weights, size_t n, const DiscrepancyOptions& opt) {
  WeightSlots sl;
  sl.use.resize(weights.size());
  std::vector<size_t> slotSource;
  for (size_t q = 0; q < weights.size(); ++q) {
    const auto w = weights[q];
    const bool constant = w.empty() || allEqual(w);
    if (constant && opt.kernel != DiscrepancyKernel::Log1p) {
      sl.use[q] = {-1, w.empty() ? 1.0 : w[0]};
      sl.unit = true;
      continue;
    }
    int same = -1;
    for (size_t k = 0; k < slotSource.size() && same < 0; ++k) {
      const auto o = weights[slotSource[k]];
      if (o.size() == w.size() && std::equal(o.begin(), o.end(), w.begin())) same = int(k);
    }
    if (same >= 0) {
      sl.use[q] = {same, 1.0};
      continue;
    }
    sl.use[q] = {int(sl.w.size()), 1.0};
    slotSource.push_back(q);
    std::vector<double> pw(n + kDiscPad, 0.0);
    if (w.empty())
      std::fill_n(pw.begin(), n, 1.0);
    else
      std::copy(w.begin(), w.end(), pw.begin());
    DD sum;
    for (size_t i = 0; i < n; ++i) sum = detail::add(sum, DD{pw[i], 0});
    sl.sum.push_back(sum);
    sl.w.push_back(std::move(pw));
  }
  return sl;
}

// The pair sums over i < j of every slot (and of unit weights): log terms of the Cui-Freeden
// kernel and distances, kMultiSlots slots per pass over the pairs.
struct SlotSums {
  DD unitLog, unitDist;
  std::vector<DD> log, dist;
};

SlotSums slotSums(const detail::Soa& s, size_t n, const WeightSlots& sl, bool cf, bool dist,
                  const DiscrepancyOptions& opt) {
  SlotSums r;
  r.log.resize(sl.w.size());
  r.dist.resize(sl.w.size());
  if (sl.unit && cf && !dist && sl.w.empty()) {
    r.unitLog = detail::productLogSum(s, opt);  // exactly discrepancyKernelSum's algorithm
    return r;
  }
  const int nslots = int(sl.w.size());
  for (int g0 = 0; g0 == 0 || g0 < nslots; g0 += kMultiSlots) {
    const int nw = std::min(kMultiSlots, nslots - g0);
    const bool withUnit = sl.unit && g0 == 0;
    MultiPoints mp{s.x.data(), s.y.data(), s.z.data(), {}, int(n)};
    for (int q = 0; q < nw; ++q) mp.w[q] = sl.w[(size_t(g0) + size_t(q))].data();
    MultiAcc acc;
    if (opt.kernel == DiscrepancyKernel::Scalar) {
      // The unit Cui-Freeden sum by the scalar product algorithm (as discrepancy() with this
      // kernel), the rest per pair.
      acc = sumMulti(int(n), [&](int i0, int i1, int j0, int j1, MultiAcc* a) {
        scalarMultiTile(mp, nw, cf, dist, withUnit, i0, i1, j0, j1, a);
      }, opt.parallel);
    } else {
      const detail::MultiTileFn tile = detail::simdMultiTile(nw, cf, dist, withUnit, simdTargetOf(opt.kernel));
      if (!tile) throw std::invalid_argument("pairSum: no SIMD tile for this target");
      acc = sumMulti(int(n), [&](int i0, int i1, int j0, int j1, MultiAcc* a) { tile(mp, i0, i1, j0, j1, a); },
                     opt.parallel);
    }
    if (withUnit) {
      r.unitLog = opt.kernel == DiscrepancyKernel::Scalar && cf ? detail::productLogSum(s, opt) : detail::logSumOf(acc.product);
      r.unitDist = twice(acc.unitDist);
    }
    for (int q = 0; q < nw; ++q) {
      r.log[(size_t(g0) + size_t(q))] = DD{acc.log[q].sum, acc.log[q].comp};
      r.dist[(size_t(g0) + size_t(q))] = twice(acc.dist[q]);
    }
  }
  return r;
}

}  // namespace

std::vector<std::vector<double>> pairSums(std::span<const Vec3> points, std::span<const std::span<const double>> weights,
                                          std::span<const PairKernel> kernels, const DiscrepancyOptions& opt) {
  const detail::Soa s = detail::normalizedSoa(points);
  for (const auto& w : weights) checkWeights(points, w);
  if (!kernelAvailable(opt.kernel))
    throw std::invalid_argument("discrepancy kernel '" + std::string(toString(opt.kernel)) +
                                "' is not available on this build/CPU");
  const size_t n = points.size();
  const double nd = static_cast<double>(n);
  std::vector<std::vector<double>> out(kernels.size(), std::vector<double>(weights.size(), 0.0));
  if (kernels.empty() || weights.empty()) return out;
  const bool cf = std::find(kernels.begin(), kernels.end(), PairKernel::CuiFreeden) != kernels.end();
  const bool dist = std::find(kernels.begin(), kernels.end(), PairKernel::Distance) != kernels.end();
  const WeightSlots sl = weightSlots(weights, n, opt);
  const SlotSums sums = slotSums(s, n, sl, cf, dist, opt);

  for (size_t a = 0; a < kernels.size(); ++a)
    for (size_t q = 0; q < weights.size(); ++q) {
      const SlotUse u = sl.use[q];
      double& r = out[a][q];
      if (kernels[a] == PairKernel::CuiFreeden) {
        if (u.slot < 0) {
          // sum_ij c^2 K_ij = c^2 (N^2 - 4L).
          const DD total = detail::add(DD{nd * nd, 0}, DD{-4 * sums.unitLog.hi, -4 * sums.unitLog.lo});
          r = detail::value(detail::mul(detail::mulExact(u.c, u.c), total));
        } else {
          // sum_ij w_i w_j (1 - 2 L_ij) = W^2 - 4 sum_{i<j} w_i w_j L_ij.
          const DD w = sl.sum[size_t(u.slot)], l = sums.log[size_t(u.slot)];
          r = detail::value(detail::add(detail::mul(w, w), DD{-4 * l.hi, -4 * l.lo}));
        }
      } else {
        r = u.slot < 0 ? detail::value(detail::mul(detail::mulExact(u.c, u.c), sums.unitDist))
                       : detail::value(sums.dist[size_t(u.slot)]);
      }
    }
  return out;
}

double pairSum(std::span<const Vec3> points, std::span<const double> weights, PairKernel k,
               const DiscrepancyOptions& opt) {
  return pairSums(points, std::span<const std::span<const double>>(&weights, 1), std::span<const PairKernel>(&k, 1),
                  opt)[0][0];
}

long double pairSumReference(std::span<const Vec3> points, std::span<const double> weights, PairKernel k) {
  if (points.empty()) throw std::invalid_argument("discrepancy: the point set is empty");
  checkWeights(points, weights);
  const size_t n = points.size();
  const detail::SoaLong u = detail::normalizedLong(points);
  const std::vector<long double>&x = u.x, &y = u.y, &z = u.z;
  std::vector<long double> w(n, 1.0L);
  for (size_t i = 0; i < n; ++i)
    if (!weights.empty()) w[i] = weights[i];
  long double s = 0, c = 0;  // Neumaier
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j) {
      const long double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
      const long double d = std::sqrt(dx * dx + dy * dy + dz * dz);
      const long double kv = k == PairKernel::Distance ? d : 1.0L - 2.0L * std::log1p(0.5L * d);
      const long double v = w[i] * w[j] * kv;
      const long double t = s + v;
      c += std::fabs(s) >= std::fabs(v) ? (s - t) + v : (v - t) + s;
      s = t;
    }
  return s + c;
}

}  // namespace sph
