// Driver of the discrepancy engine: input checks, SoA copy, TBB over row blocks, exact final sum.
#include "samplers/discrepancy.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "samplers/discrepancy_kernels.h"

namespace sph {
namespace {

using detail::DiscAcc;
using detail::DiscPoints;
using detail::DiscTileFn;
using detail::kDiscTile;

// Double-double helpers (exact error-free transformations).
struct DD {
  double hi = 0, lo = 0;
};
void twoSum(double a, double b, double& s, double& e) {
  s = a + b;
  const double bp = s - a;
  e = (a - (s - bp)) + (b - bp);
}
DD add(DD a, DD b) {
  double s, e;
  twoSum(a.hi, b.hi, s, e);
  e += a.lo + b.lo;
  DD r;
  twoSum(s, e, r.hi, r.lo);
  return r;
}
DD mulExact(double a, double b) { return {a * b, std::fma(a, b, -(a * b))}; }

// ln 2 = kLn2 + kLn2Lo to ~1e-33.
constexpr double kLn2 = 0x1.62e42fefa39efp-1;
constexpr double kLn2Lo = 2.3190468138462996e-17;

void scalarTwoSum(double& s, double& c, double v) {
  double t, e;
  twoSum(s, v, t, e);
  c += e;
  s = t;
}

// Portable kernel, same product algorithm as the SIMD files (4 independent products per row).
void tileScalar(const DiscPoints& p, int i0, int i1, int j0, int j1, DiscAcc* acc) {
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

DiscTileFn tileFunction(DiscrepancyKernel k) {
  switch (k) {
    case DiscrepancyKernel::Scalar: return &tileScalar;
    case DiscrepancyKernel::Avx2: return detail::discTileAvx2();
    case DiscrepancyKernel::Avx512: return detail::discTileAvx512();
    case DiscrepancyKernel::Avx512Log1p: return detail::discTileAvx512Log1p();
    case DiscrepancyKernel::Auto: break;
  }
  return nullptr;
}

bool cpuHas(DiscrepancyKernel k) {
#if defined(__x86_64__) || defined(__i386__)
  switch (k) {
    case DiscrepancyKernel::Avx2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case DiscrepancyKernel::Avx512:
    case DiscrepancyKernel::Avx512Log1p:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("fma");
    default: return true;
  }
#else
  return k == DiscrepancyKernel::Scalar || k == DiscrepancyKernel::Auto;
#endif
}

// Validated, renormalized SoA copy.
struct Soa {
  std::vector<double> x, y, z;
};
Soa normalized(std::span<const Vec3> pts) {
  if (pts.empty()) throw std::invalid_argument("discrepancy: the point set is empty");
  if (pts.size() > 50'000'000u)
    throw std::invalid_argument("discrepancy: more than 50000000 points (N^2 must stay exact)");
  Soa s;
  s.x.resize(pts.size());
  s.y.resize(pts.size());
  s.z.resize(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const Vec3 p = pts[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw std::invalid_argument("discrepancy: point " + std::to_string(i) + " has a non-finite coordinate");
    const double len = std::hypot(p.x, p.y, p.z);
    if (!(len > 0)) throw std::invalid_argument("discrepancy: point " + std::to_string(i) + " is the zero vector");
    s.x[i] = p.x / len;
    s.y[i] = p.y / len;
    s.z[i] = p.z / len;
  }
  return s;
}

}  // namespace

std::string_view toString(DiscrepancyKernel k) {
  switch (k) {
    case DiscrepancyKernel::Auto: return "auto";
    case DiscrepancyKernel::Scalar: return "scalar";
    case DiscrepancyKernel::Avx2: return "avx2";
    case DiscrepancyKernel::Avx512: return "avx512";
    case DiscrepancyKernel::Avx512Log1p: return "avx512-log1p";
  }
  return "?";
}

DiscrepancyKernel parseDiscrepancyKernel(std::string_view s) {
  for (DiscrepancyKernel k : {DiscrepancyKernel::Auto, DiscrepancyKernel::Scalar, DiscrepancyKernel::Avx2,
                              DiscrepancyKernel::Avx512, DiscrepancyKernel::Avx512Log1p})
    if (s == toString(k)) return k;
  throw std::invalid_argument("unknown discrepancy kernel '" + std::string(s) +
                              "' (valid: auto, scalar, avx2, avx512, avx512-log1p)");
}

bool kernelAvailable(DiscrepancyKernel k) {
  if (k == DiscrepancyKernel::Auto || k == DiscrepancyKernel::Scalar) return true;
  return tileFunction(k) != nullptr && cpuHas(k);
}

DiscrepancyKernel bestDiscrepancyKernel() {
  if (kernelAvailable(DiscrepancyKernel::Avx512)) return DiscrepancyKernel::Avx512;
  if (kernelAvailable(DiscrepancyKernel::Avx2)) return DiscrepancyKernel::Avx2;
  return DiscrepancyKernel::Scalar;
}

size_t discrepancyRowTasks(size_t n) {
  const size_t nb = (n + kDiscTile - 1) / kDiscTile;
  return (nb + 1) / 2;
}

std::vector<DiscrepancyPartial> discrepancyRowPartials(std::span<const Vec3> points, size_t begin, size_t end,
                                                       const DiscrepancyOptions& opt) {
  const DiscrepancyKernel kind = opt.kernel == DiscrepancyKernel::Auto ? bestDiscrepancyKernel() : opt.kernel;
  if (!kernelAvailable(kind))
    throw std::invalid_argument("discrepancy kernel '" + std::string(toString(kind)) +
                                "' is not available on this build/CPU");
  const DiscTileFn tile = tileFunction(kind);
  const Soa s = normalized(points);
  const int n = static_cast<int>(points.size());
  const DiscPoints p{s.x.data(), s.y.data(), s.z.data(), n};

  // Row block b covers rows [b*T, (b+1)*T) against column blocks >= b. Task k takes blocks k and
  // nb-1-k so that all tasks have about the same number of pairs; each task writes its own slot,
  // and the slots are summed in order, so the result does not depend on scheduling.
  const int nb = (n + kDiscTile - 1) / kDiscTile;
  const size_t ntasks = discrepancyRowTasks(points.size());
  if (begin > end || end > ntasks)
    throw std::invalid_argument("discrepancy: row tasks [" + std::to_string(begin) + ", " + std::to_string(end) +
                                ") outside the " + std::to_string(ntasks) + " tasks");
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
  if (opt.parallel && count > 1) {
    tbb::parallel_for(tbb::blocked_range<int>(t0, t0 + count, 1), [&](const tbb::blocked_range<int>& r) {
      for (int k = r.begin(); k != r.end(); ++k) task(k);
    });
  } else {
    for (int k = t0; k < t0 + count; ++k) task(k);
  }
  std::vector<DiscrepancyPartial> out(acc.size());
  for (size_t i = 0; i < acc.size(); ++i) out[i] = {acc[i].sum, acc[i].comp, acc[i].expSum};
  return out;
}

double discrepancyCombine(std::span<const DiscrepancyPartial> tasks, size_t n) {
  // L = sum_{i<j} ln(1 + d_ij/2) = E ln 2 + sum ln m;  S = N + 2 (P - 2L) = N^2 - 4L.
  DD logs;
  int64_t e = 0;
  for (const DiscrepancyPartial& a : tasks) {
    logs = add(logs, DD{a.sum, a.comp});
    e += a.expSum;
  }
  const double ed = static_cast<double>(e);  // exact: |E| < 2^53
  DD lsum = add(logs, add(mulExact(ed, kLn2), DD{ed * kLn2Lo, 0}));
  const double nd = static_cast<double>(n);
  const DD total = add(DD{nd * nd, 0}, DD{-4 * lsum.hi, -4 * lsum.lo});  // N^2 exact for N < 9.4e7
  return std::max(0.0, total.hi + total.lo);
}

double discrepancyKernelSum(std::span<const Vec3> points, const DiscrepancyOptions& opt) {
  const std::vector<DiscrepancyPartial> acc =
      discrepancyRowPartials(points, 0, discrepancyRowTasks(points.size()), opt);
  return discrepancyCombine(acc, points.size());
}

double discrepancy(std::span<const Vec3> points, const DiscrepancyOptions& opt) {
  const double sum = discrepancyKernelSum(points, opt);
  const double nd = static_cast<double>(points.size());
  return std::sqrt(sum / (nd * nd)) * kDiscrepancyOnePoint;
}

long double discrepancyReference(std::span<const Vec3> points) {
  if (points.empty()) throw std::invalid_argument("discrepancy: the point set is empty");
  const size_t n = points.size();
  std::vector<long double> x(n), y(n), z(n);
  for (size_t i = 0; i < n; ++i) {
    const Vec3 p = points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw std::invalid_argument("discrepancy: point " + std::to_string(i) + " has a non-finite coordinate");
    const long double len = std::sqrt((long double)p.x * p.x + (long double)p.y * p.y + (long double)p.z * p.z);
    if (!(len > 0)) throw std::invalid_argument("discrepancy: point " + std::to_string(i) + " is the zero vector");
    x[i] = p.x / len;
    y[i] = p.y / len;
    z[i] = p.z / len;
  }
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
  const Soa s = normalized(points);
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
