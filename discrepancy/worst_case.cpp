#include "discrepancy/worst_case.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "discrepancy/discrepancy.h"
#include "discrepancy/pair_sum.h"

namespace sph::disc {
namespace {
constexpr double kPi = std::numbers::pi;

std::string idx(size_t i) { return "point " + std::to_string(i + 1); }

struct Soa {
  std::vector<double> x, y, z;
  explicit Soa(std::span<const Vec3> p) : x(p.size()), y(p.size()), z(p.size()) {
    for (size_t i = 0; i < p.size(); ++i) x[i] = p[i].x, y[i] = p[i].y, z[i] = p[i].z;
  }
};

// K(d) = 1 - 2 ln(1 + d/2) for d = |x - y| in [0, 2], written so the row loop vectorizes:
// ln(1 + d/2) = 2 atanh(s), s = d/(4 + d) in [0, 1/3]; 18 terms of the odd series reach 1e-18
// relative and the form has no cancellation for small d. (A range-reduced 12-term variant was
// slower and, through the rounded ln(4/3), biased by ~5e-17 per pair.)
[[gnu::always_inline]] inline double cuiFreedenOfDistance(double d) {
  const double s = d / (4 + d), s2 = s * s;
  double p = 1.0 / 35;
  p = p * s2 + 1.0 / 33;
  p = p * s2 + 1.0 / 31;
  p = p * s2 + 1.0 / 29;
  p = p * s2 + 1.0 / 27;
  p = p * s2 + 1.0 / 25;
  p = p * s2 + 1.0 / 23;
  p = p * s2 + 1.0 / 21;
  p = p * s2 + 1.0 / 19;
  p = p * s2 + 1.0 / 17;
  p = p * s2 + 1.0 / 15;
  p = p * s2 + 1.0 / 13;
  p = p * s2 + 1.0 / 11;
  p = p * s2 + 1.0 / 9;
  p = p * s2 + 1.0 / 7;
  p = p * s2 + 1.0 / 5;
  p = p * s2 + 1.0 / 3;
  p = p * s2 + 1.0;
  return 1 - 4 * s * p;
}

// out[q] = sum_{j > i} w_q[j] k(|x_i - x_j|) for the Q weight vectors.
template <int Q, bool CF>
[[gnu::always_inline]] inline void rowImpl(const Soa& s, const double* const* w, size_t i, double* out) {
  const size_t n = s.x.size();
  const double xi = s.x[i], yi = s.y[i], zi = s.z[i];
  const double* X = s.x.data();
  const double* Y = s.y.data();
  const double* Z = s.z.data();
  const double* W0 = w[0];
  const double* W1 = Q > 1 ? w[1] : w[0];
  const double* W2 = Q > 2 ? w[2] : w[0];
  const double* W3 = Q > 3 ? w[3] : w[0];
  double a0 = 0, a1 = 0, a2 = 0, a3 = 0;
#pragma omp simd reduction(+ : a0, a1, a2, a3)
  for (size_t j = i + 1; j < n; ++j) {
    const double dx = xi - X[j], dy = yi - Y[j], dz = zi - Z[j];
    const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double k = CF ? cuiFreedenOfDistance(d) : d;
    a0 += W0[j] * k;
    if constexpr (Q > 1) a1 += W1[j] * k;
    if constexpr (Q > 2) a2 += W2[j] * k;
    if constexpr (Q > 3) a3 += W3[j] * k;
  }
  out[0] = a0;
  if constexpr (Q > 1) out[1] = a1;
  if constexpr (Q > 2) out[2] = a2;
  if constexpr (Q > 3) out[3] = a3;
}

template <bool CF>
[[gnu::always_inline]] inline void rowDispatch(const Soa& s, const double* const* w, int q, size_t i, double* out) {
  switch (q) {
    case 1: rowImpl<1, CF>(s, w, i, out); break;
    case 2: rowImpl<2, CF>(s, w, i, out); break;
    case 3: rowImpl<3, CF>(s, w, i, out); break;
    default: rowImpl<4, CF>(s, w, i, out); break;
  }
}

// One row function per instruction set, picked once at run time (the always-inline row body is
// compiled into each; target_clones did not reach the inlined template bodies).
void rowSumsDefault(const Soa& s, const double* const* w, int q, size_t i, bool cf, double* out) {
  if (cf)
    rowDispatch<true>(s, w, q, i, out);
  else
    rowDispatch<false>(s, w, q, i, out);
}
#if defined(__x86_64__) && defined(__GNUC__)
#define SPH_HAVE_X86_ROWS 1
__attribute__((target("avx2,fma"))) void rowSumsAvx2(const Soa& s, const double* const* w, int q, size_t i, bool cf,
                                                     double* out) {
  if (cf)
    rowDispatch<true>(s, w, q, i, out);
  else
    rowDispatch<false>(s, w, q, i, out);
}
__attribute__((target("avx512f,avx2,fma"))) void rowSumsAvx512(const Soa& s, const double* const* w, int q, size_t i,
                                                              bool cf, double* out) {
  if (cf)
    rowDispatch<true>(s, w, q, i, out);
  else
    rowDispatch<false>(s, w, q, i, out);
}
#endif

using RowFn = void (*)(const Soa&, const double* const*, int, size_t, bool, double*);
RowFn bestRow() {
#ifdef SPH_HAVE_X86_ROWS
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f")) return rowSumsAvx512;
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return rowSumsAvx2;
#endif
  return rowSumsDefault;
}

void rowSums(const Soa& s, const double* const* w, int q, size_t i, bool cf, double* out) {
  static const RowFn fn = bestRow();
  fn(s, w, q, i, cf, out);
}

// Neumaier-compensated running sum.
struct Neumaier {
  double s = 0, c = 0;
  void add(double v) {
    const double t = s + v;
    c += std::fabs(s) >= std::fabs(v) ? (s - t) + v : (v - t) + s;
    s = t;
  }
  double value() const { return s + c; }
};

}  // namespace

void checkUnitPoints(std::span<const Vec3> pts) {
  for (size_t i = 0; i < pts.size(); ++i) {
    const Vec3 p = pts[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw std::invalid_argument(idx(i) + ": coordinate is not finite");
    const double r = length(p);
    if (std::fabs(r - 1) > 1e-9)
      throw std::invalid_argument(idx(i) + ": not a unit vector (|x| = " + std::to_string(r) + ", tolerance 1e-9)");
  }
}

std::vector<double> equalWeights(size_t n) { return std::vector<double>(n, 1.0 / double(n)); }

std::vector<double> pdfWeights(std::span<const Vec3> pts, Measure mu, const Method& method, Domain domain) {
  if (mu == Measure::Sphere && domain == Domain::Hemisphere)
    throw std::invalid_argument("measure sphere is not covered by pdf:" + std::string(method.name()) +
                                " on the hemisphere (its pdf is 0 for z < 0)");
  std::vector<double> w(pts.size());
  const double n = double(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const double p = method.pdf(pts[i], domain);
    if (!(p > 0) || !std::isfinite(p))
      throw std::invalid_argument(idx(i) + " (z = " + std::to_string(pts[i].z) + "): the pdf of " +
                                  std::string(method.name()) + " on the " + std::string(toString(domain)) +
                                  " is 0 there, so the point cannot come from it");
    w[i] = measureDensity(mu, pts[i]) / (n * p);
  }
  return w;
}

std::vector<double> pairSumsLocal(std::span<const Vec3> pts, std::span<const std::vector<double>> ws, BaseKernel k) {
  const size_t n = pts.size(), nq = ws.size();
  std::vector<double> result(nq, 0.0);
  if (n == 0 || nq == 0) return result;
  for (const auto& w : ws)
    if (w.size() != n) throw std::invalid_argument("pairSumsLocal: weight vector size differs from the point count");
  const Soa s(pts);
  const bool cf = k == BaseKernel::CuiFreeden;
  const double k0 = cf ? 1.0 : 0.0;  // k at distance 0
  // rows[i * nq + q]: w_q[i] * sum_{j>i} w_q[j] k_ij
  std::vector<double> rows(n * nq, 0.0);
  for (size_t q0 = 0; q0 < nq; q0 += 4) {
    const int qn = int(std::min<size_t>(4, nq - q0));
    const double* wp[4] = {};
    for (int q = 0; q < qn; ++q) wp[q] = ws[q0 + q].data();
    // Rows get shorter with i: pair row i with row n-1-i so every task has ~n pairs.
    const size_t half = (n + 1) / 2;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, half, 16), [&](const tbb::blocked_range<size_t>& r) {
      double out[4];
      for (size_t a = r.begin(); a != r.end(); ++a) {
        const size_t b = n - 1 - a;
        for (size_t i : {a, b}) {
          rowSums(s, wp, qn, i, cf, out);
          for (int q = 0; q < qn; ++q) rows[i * nq + q0 + q] = wp[q][i] * out[q];
          if (b == a) break;
        }
      }
    });
  }
  for (size_t q = 0; q < nq; ++q) {
    Neumaier off, diag;
    for (size_t i = 0; i < n; ++i) {
      off.add(rows[i * nq + q]);
      diag.add(ws[q][i] * ws[q][i] * k0);
    }
    result[q] = 2 * off.value() + diag.value();
  }
  return result;
}

std::vector<double> pairSums(std::span<const Vec3> pts, std::span<const std::vector<double>> ws, BaseKernel k,
                             PairEngine engine) {
  if (engine == PairEngine::Local) return pairSumsLocal(pts, ws, k);
  // The discrepancy engine's pairSum (equal weights: the D(N) product algorithm; otherwise its
  // SIMD tiles); pairSumsLocal is kept as an independent implementation for the tests.
  const PairKernel pk = k == BaseKernel::CuiFreeden ? PairKernel::CuiFreeden : PairKernel::Distance;
  // Rules often share a weight vector (equal weights for several measures, pdf weights of a uniform
  // method): each distinct vector is summed once.
  std::vector<double> out(ws.size(), 0.0);
  for (size_t q = 0; q < ws.size(); ++q) {
    size_t same = q;
    for (size_t p = 0; p < q && same == q; ++p)
      if (ws[p] == ws[q]) same = p;
    out[q] = same < q ? out[same] : sph::pairSum(pts, ws[q], pk);
  }
  return out;
}

double pairSum(std::span<const Vec3> pts, std::span<const double> w, BaseKernel k) {
  const std::vector<double> one(w.begin(), w.end());
  return pairSums(pts, std::span<const std::vector<double>>(&one, 1), k)[0];
}

long double pairSumReference(std::span<const Vec3> pts, std::span<const double> w, BaseKernel k) {
  long double s = 0, c = 0;
  for (size_t i = 0; i < pts.size(); ++i)
    for (size_t j = 0; j < pts.size(); ++j) {
      const long double dx = (long double)pts[i].x - pts[j].x, dy = (long double)pts[i].y - pts[j].y,
                        dz = (long double)pts[i].z - pts[j].z;
      const long double d = std::sqrt(dx * dx + dy * dy + dz * dz);
      const long double kv = k == BaseKernel::CuiFreeden ? 1 - 2 * std::log1p(d / 2) : d;
      const long double v = (long double)w[i] * w[j] * kv;
      const long double t = s + v;
      c += std::fabs(s) >= std::fabs(v) ? (s - t) + v : (v - t) + s;
      s = t;
    }
  return s + c;
}

KernelTerms kernelTerms(std::span<const Vec3> pts, std::span<const double> w, Measure mu, BaseKernel k, double pair) {
  const Potential& u = Potential::get(mu, k);
  KernelTerms t;
  Neumaier W, P;
  for (size_t i = 0; i < pts.size(); ++i) {
    W.add(w[i]);
    P.add(w[i] * u(pts[i].z));
  }
  t.weightSum = W.value();
  t.pair = pair;
  t.potential = P.value();
  t.constant = u.constant();
  return t;
}

WorstCase worstCaseFromTerms(const KernelTerms& t) {
  WorstCase r;
  r.terms = t;
  const double dw = t.weightSum - 1;
  r.wce2 = std::max(0.0, dw * dw + t.pair - 2 * t.potential + t.constant);
  r.wce = std::sqrt(r.wce2);
  r.D = r.wce / std::sqrt(4 * kPi);
  return r;
}

WorstCase worstCase(std::span<const Vec3> pts, std::span<const double> w, Measure mu) {
  if (pts.size() != w.size()) throw std::invalid_argument("worstCase: weight count differs from the point count");
  checkUnitPoints(pts);
  return worstCaseFromTerms(kernelTerms(pts, w, mu, BaseKernel::CuiFreeden, pairSum(pts, w, BaseKernel::CuiFreeden)));
}

}  // namespace sph::disc
