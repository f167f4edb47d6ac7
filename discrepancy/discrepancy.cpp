// Driver of the discrepancy engine: input checks, padded SoA copy, TBB over row blocks, exact final sum.
#include "discrepancy/discrepancy.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <stdexcept>
#include <string>

#include "discrepancy/detail.h"
#include "discrepancy/kernels.h"

namespace sph {
namespace detail {

namespace {

void scalarTwoSum(double& s, double& c, double v) {
  double t, e;
  twoSum(s, v, t, e);
  c += e;
  s = t;
}

// Portable product kernel: the SIMD algorithm with 4 independent products per row.
void tileScalarProduct(const DiscPoints& p, int i0, int i1, int j0, int j1, DiscAcc* acc) {
  for (int i = i0; i < i1; ++i) {
    int j = std::max(j0, i + 1);
    if (j >= j1) continue;
    const double xi = p.x[i], yi = p.y[i], zi = p.z[i];
    double q[4] = {1, 1, 1, 1};  // each <= 2^(kDiscTile/4)
    for (int k = 0; j < j1; ++j, k = (k + 1) & 3) {
      const double dx = xi - p.x[j], dy = yi - p.y[j], dz = zi - p.z[j];
      q[k] *= 1.0 + 0.5 * std::sqrt(dx * dx + dy * dy + dz * dz);
    }
    for (double v : q) {
      int e = 0;
      const double m = std::frexp(v, &e);  // v = m 2^e, m in [0.5, 1): use 2m in [1, 2)
      acc->expSum += e - 1;
      scalarTwoSum(acc->sum, acc->comp, std::log(2.0 * m));
    }
  }
}

// Portable per-pair kernel (Log1p job).
void tileScalarLog1p(const DiscPoints& p, int i0, int i1, int j0, int j1, DiscAcc* acc) {
  for (int i = i0; i < i1; ++i) {
    const double xi = p.x[i], yi = p.y[i], zi = p.z[i];
    for (int j = std::max(j0, i + 1); j < j1; ++j) {
      const double dx = xi - p.x[j], dy = yi - p.y[j], dz = zi - p.z[j];
      scalarTwoSum(acc->sum, acc->comp, std::log1p(0.5 * std::sqrt(dx * dx + dy * dy + dz * dz)));
    }
  }
}

}  // namespace

DiscTileFn scalarTile(TileJob job) {
  switch (job) {
    case TileJob::Product: return &tileScalarProduct;
    case TileJob::Log1p: return &tileScalarLog1p;
  }
  return nullptr;
}

size_t pairTaskCount(int n) {
  const int nb = (n + kDiscTile - 1) / kDiscTile;
  return size_t((nb + 1) / 2);
}

std::vector<DiscAcc> sumPairTasks(const DiscPoints& p, DiscTileFn tile, bool parallel, size_t begin, size_t end) {
  // Row block b covers rows [b*T, (b+1)*T) against column blocks >= b. Task k takes blocks k and
  // nb-1-k so that all tasks have about the same number of pairs; each task writes its own slot,
  // and the slots are summed in order, so the result does not depend on scheduling (or on which
  // process computed which task: mpi/ hands tasks to ranks).
  const int n = p.n;
  const int nb = (n + kDiscTile - 1) / kDiscTile;
  const int t0 = int(begin), count = int(end - begin);
  std::vector<DiscAcc> acc(size_t(count), DiscAcc{0, 0, 0});
  auto rowBlock = [&](int b, DiscAcc* a) {
    const int i0 = b * kDiscTile, i1 = std::min(n, i0 + kDiscTile);
    for (int j0 = i0; j0 < n; j0 += kDiscTile) tile(p, i0, i1, j0, std::min(n, j0 + kDiscTile), a);
  };
  auto task = [&](int k) {
    rowBlock(k, &acc[size_t(k - t0)]);
    if (nb - 1 - k != k) rowBlock(nb - 1 - k, &acc[size_t(k - t0)]);
  };
  if (parallel && count > 1) {
    tbb::parallel_for(tbb::blocked_range<int>(t0, t0 + count, 1), [&](const tbb::blocked_range<int>& r) {
      for (int k = r.begin(); k != r.end(); ++k) task(k);
    });
  } else {
    for (int k = t0; k < t0 + count; ++k) task(k);
  }
  return acc;
}

DiscAcc combineTasks(std::span<const DiscAcc> acc) {
  DD sum;
  int64_t e = 0;
  for (const DiscAcc& a : acc) {
    sum = add(sum, DD{a.sum, a.comp});
    e += a.expSum;
  }
  return {sum.hi, sum.lo, e};
}

DiscAcc sumPairs(const DiscPoints& p, DiscTileFn tile, bool parallel) {
  const std::vector<DiscAcc> acc = sumPairTasks(p, tile, parallel, 0, pairTaskCount(p.n));
  return combineTasks(acc);
}

// |p| in T; throws std::invalid_argument naming point i if p is not finite or is the zero vector.
template <class T>
T checkedLength(const Vec3& p, size_t i) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
    throw std::invalid_argument("discrepancy: point " + std::to_string(i) + " has a non-finite coordinate");
  const T len = std::is_same_v<T, double> ? T(std::hypot(p.x, p.y, p.z))
                                          : std::sqrt(T(p.x) * p.x + T(p.y) * p.y + T(p.z) * p.z);
  if (!(len > 0)) throw std::invalid_argument("discrepancy: point " + std::to_string(i) + " is the zero vector");
  return len;
}

Soa normalizedSoa(std::span<const Vec3> pts) {
  if (pts.empty()) throw std::invalid_argument("discrepancy: the point set is empty");
  if (pts.size() > 50'000'000u)
    throw std::invalid_argument("discrepancy: more than 50000000 points (N^2 must stay exact)");
  Soa s;
  s.x.assign(pts.size() + kDiscPad, 0.0);
  s.y.assign(pts.size() + kDiscPad, 0.0);
  s.z.assign(pts.size() + kDiscPad, 0.0);
  for (size_t i = 0; i < pts.size(); ++i) {
    const Vec3 p = pts[i];
    const double len = checkedLength<double>(p, i);
    s.x[i] = p.x / len;
    s.y[i] = p.y / len;
    s.z[i] = p.z / len;
  }
  return s;
}

}  // namespace detail

namespace {

using detail::DD;
using detail::DiscTileFn;
using detail::SimdTarget;
using detail::TileJob;

constexpr DiscrepancyKernel kAllKernels[] = {DiscrepancyKernel::Auto, DiscrepancyKernel::Scalar,
                                             DiscrepancyKernel::Sse4,  DiscrepancyKernel::Avx2,
                                             DiscrepancyKernel::Avx512, DiscrepancyKernel::Log1p};

SimdTarget simdTargetOf(DiscrepancyKernel k) {
  switch (k) {
    case DiscrepancyKernel::Sse4: return SimdTarget::Sse4;
    case DiscrepancyKernel::Avx2: return SimdTarget::Avx2;
    case DiscrepancyKernel::Avx512: return SimdTarget::Avx512;
    default: return SimdTarget::Best;
  }
}

}  // namespace

std::string_view toString(DiscrepancyKernel k) {
  switch (k) {
    case DiscrepancyKernel::Auto: return "auto";
    case DiscrepancyKernel::Scalar: return "scalar";
    case DiscrepancyKernel::Sse4: return "sse4";
    case DiscrepancyKernel::Avx2: return "avx2";
    case DiscrepancyKernel::Avx512: return "avx512";
    case DiscrepancyKernel::Log1p: return "log1p";
  }
  return "?";
}

DiscrepancyKernel parseDiscrepancyKernel(std::string_view s) {
  for (DiscrepancyKernel k : kAllKernels)
    if (s == toString(k)) return k;
  throw std::invalid_argument("unknown discrepancy kernel '" + std::string(s) +
                              "' (valid: auto, scalar, sse4, avx2, avx512, log1p)");
}

bool kernelAvailable(DiscrepancyKernel k) {
  if (k == DiscrepancyKernel::Scalar) return true;
  return detail::simdAvailable(simdTargetOf(k));
}

std::string kernelDescription(DiscrepancyKernel k) {
  if (k == DiscrepancyKernel::Scalar) return "scalar";
  const std::string target = detail::simdTargetName(simdTargetOf(k));
  if (k == DiscrepancyKernel::Auto) return "auto (" + target + ")";
  return std::string(toString(k)) + " (" + target + ")";
}

namespace detail {

DiscTileFn tileFor(DiscrepancyKernel k, TileJob job) {
  if (!kernelAvailable(k))
    throw std::invalid_argument("discrepancy kernel '" + std::string(toString(k)) +
                                "' is not available on this build/CPU");
  if (k == DiscrepancyKernel::Scalar) return scalarTile(job);
  return simdTile(job, simdTargetOf(k));
}

// L = sum_{i<j} ln(1 + d_ij/2) = E ln 2 + sum ln m, from the combined task accumulators.
DD logSumOf(const DiscAcc& a) {
  const double ed = static_cast<double>(a.expSum);  // exact: |E| < 2^53
  return add(DD{a.sum, a.comp}, add(mulExact(ed, kLn2), DD{ed * kLn2Lo, 0}));
}

TileJob productJob(const DiscrepancyOptions& opt) {
  return opt.kernel == DiscrepancyKernel::Log1p ? TileJob::Log1p : TileJob::Product;
}

DD productLogSum(const Soa& s, const DiscrepancyOptions& opt) {
  return logSumOf(sumPairs(s.view(), tileFor(opt.kernel, productJob(opt)), opt.parallel));
}

// S = N + 2 (P - 2L) = N^2 - 4L, with P = N(N-1)/2 pairs.
double kernelSumOf(const DD& lsum, size_t n) {
  const double nd = static_cast<double>(n);
  const DD total = add(DD{nd * nd, 0}, DD{-4 * lsum.hi, -4 * lsum.lo});  // N^2 exact for N < 9.4e7
  return std::max(0.0, value(total));
}

}  // namespace detail

size_t discrepancyRowTasks(size_t n) { return detail::pairTaskCount(int(n)); }

std::vector<DiscrepancyPartial> discrepancyRowPartials(std::span<const Vec3> points, size_t begin, size_t end,
                                                       const DiscrepancyOptions& opt) {
  const detail::Soa s = detail::normalizedSoa(points);
  const size_t ntasks = discrepancyRowTasks(points.size());
  if (begin > end || end > ntasks)
    throw std::invalid_argument("discrepancy: row tasks [" + std::to_string(begin) + ", " + std::to_string(end) +
                                ") outside the " + std::to_string(ntasks) + " tasks");
  const std::vector<detail::DiscAcc> acc = detail::sumPairTasks(
      s.view(), detail::tileFor(opt.kernel, detail::productJob(opt)), opt.parallel, begin, end);
  std::vector<DiscrepancyPartial> out(acc.size());
  for (size_t i = 0; i < acc.size(); ++i) out[i] = {acc[i].sum, acc[i].comp, acc[i].expSum};
  return out;
}

double discrepancyCombine(std::span<const DiscrepancyPartial> tasks, size_t n) {
  std::vector<detail::DiscAcc> acc(tasks.size());
  for (size_t i = 0; i < tasks.size(); ++i) acc[i] = {tasks[i].sum, tasks[i].comp, int64_t(tasks[i].expSum)};
  return detail::kernelSumOf(detail::logSumOf(detail::combineTasks(acc)), n);
}

double discrepancyKernelSum(std::span<const Vec3> points, const DiscrepancyOptions& opt) {
  const detail::Soa s = detail::normalizedSoa(points);
  return detail::kernelSumOf(detail::productLogSum(s, opt), points.size());
}

double discrepancy(std::span<const Vec3> points, const DiscrepancyOptions& opt) {
  const double sum = discrepancyKernelSum(points, opt);
  const double nd = static_cast<double>(points.size());
  return std::sqrt(sum / (nd * nd)) * kDiscrepancyOnePoint;
}

namespace detail {
SoaLong normalizedLong(std::span<const Vec3> points) {
  if (points.empty()) throw std::invalid_argument("discrepancy: the point set is empty");
  const size_t n = points.size();
  SoaLong s{std::vector<long double>(n), std::vector<long double>(n), std::vector<long double>(n)};
  for (size_t i = 0; i < n; ++i) {
    const Vec3 p = points[i];
    const long double len = checkedLength<long double>(p, i);
    s.x[i] = p.x / len;
    s.y[i] = p.y / len;
    s.z[i] = p.z / len;
  }
  return s;
}
}  // namespace detail

long double discrepancyReference(std::span<const Vec3> points) {
  const detail::SoaLong u = detail::normalizedLong(points);
  const size_t n = points.size();
  const std::vector<long double>&x = u.x, &y = u.y, &z = u.z;
  // Neumaier summation of all N^2 terms in long double.
  long double s = 0, c = 0;
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j) {
      const long double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
      const long double k = 1.0L - 2.0L * std::log1p(0.5L * std::sqrt(dx * dx + dy * dy + dz * dz));
      const long double t = s + k;
      c += std::fabs(s) >= std::fabs(k) ? (s - t) + k : (k - t) + s;
      s = t;
    }
  const long double sum = std::max(0.0L, s + c);
  const long double nn = static_cast<long double>(n);
  // 1/(2 sqrt(pi)) in long double.
  return std::sqrt(sum) / (2.0L * nn * std::sqrt(3.14159265358979323846264338327950288L));
}

double discrepancyPlainLoop(std::span<const Vec3> points) {
  const detail::Soa s = detail::normalizedSoa(points);
  const size_t n = points.size();
  double sum = 0;
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j) {
      const double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j], dz = s.z[i] - s.z[j];
      sum += 1.0 - 2.0 * std::log1p(0.5 * std::sqrt(dx * dx + dy * dy + dz * dz));
    }
  const double nd = static_cast<double>(n);
  return std::sqrt(std::max(0.0, sum) / (nd * nd)) * kDiscrepancyOnePoint;
}

double discrepancyIid(double n) { return kDiscrepancyOnePoint / std::sqrt(n); }

}  // namespace sph
