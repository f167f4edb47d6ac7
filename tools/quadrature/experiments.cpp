#include "tools/quadrature/experiments.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <random>
#include <stdexcept>

#include "discrepancy/cap.h"
#include "discrepancy/worst_case.h"

namespace sph::quad {
namespace {
constexpr double kPi = std::numbers::pi;

double lambda(int n) { return n == 0 ? 4 * kPi : 4 * kPi / ((2.0 * n + 1) * n * (n + 1.0)); }

// Index n^2 + n + m of Y_nm (|m| <= n), formed in ptrdiff_t: no int product is widened afterwards.
size_t harmonicIndex(int n, int m) { return size_t(std::ptrdiff_t(n) * n + n + m); }
}  // namespace

HarmonicBasis::HarmonicBasis(int L) : L_(L), a_(size()), b_(size()), mm_(size_t(L) + 1) {
  if (L < 0) throw std::invalid_argument("HarmonicBasis: degree must be >= 0");
  for (int m = 0; m <= L; ++m) {
    mm_[size_t(m)] = m == 0 ? 0.0 : -std::sqrt((2.0 * m + 1) / (2.0 * m));
    for (int n = m + 2; n <= L; ++n) {
      a_[harmonicIndex(n, m)] = std::sqrt((4.0 * n * n - 1) / (double(n) * n - double(m) * m));
      b_[harmonicIndex(n, m)] = std::sqrt((double(n - 1) * (n - 1) - double(m) * m) / (4.0 * (n - 1) * (n - 1) - 1));
    }
  }
}

void HarmonicBasis::eval(Vec3 x, double* out) const {
  const int L = L_;
  const double z = std::clamp(x.z, -1.0, 1.0);
  const double rxy = std::hypot(x.x, x.y);
  const double cphi = rxy > 0 ? x.x / rxy : 1.0, sphi = rxy > 0 ? x.y / rxy : 0.0;
  double pmm = std::sqrt(1 / (4 * kPi));
  double cm = 1, sm = 0;  // cos(m phi), sin(m phi)
  for (int m = 0; m <= L; ++m) {
    if (m > 0) {
      pmm *= mm_[size_t(m)] * rxy;
      const double c2 = cm * cphi - sm * sphi, s2 = sm * cphi + cm * sphi;
      cm = c2;
      sm = s2;
    }
    const double fc = m == 0 ? 1.0 : std::sqrt(2.0) * cm, fs = std::sqrt(2.0) * sm;
    auto store = [&](int n, double p) {
      const int base = n * n + n;
      if (m == 0) {
        out[base] = p;
      } else {
        out[base + m] = fc * p;
        out[base - m] = fs * p;
      }
    };
    store(m, pmm);
    if (m + 1 > L) continue;
    double p2 = pmm, p1 = std::sqrt(2.0 * m + 3) * z * pmm;  // P_{n-2}^m, P_{n-1}^m
    store(m + 1, p1);
    for (int n = m + 2; n <= L; ++n) {
      const size_t k = harmonicIndex(n, m);
      const double p = a_[k] * (z * p1 - b_[k] * p2);
      store(n, p);
      p2 = p1;
      p1 = p;
    }
  }
}

std::vector<std::vector<double>> harmonicErrors(std::span<const Vec3> pts, std::span<const std::vector<double>> ws,
                                                std::span<const disc::Measure> mus, int L) {
  const HarmonicBasis basis(L);
  const size_t nh = basis.size(), nq = ws.size();
  // Rules often share a weight vector (equal weights under several measures): the sums are formed
  // once per distinct vector.
  std::vector<size_t> distinct, of(nq);
  for (size_t q = 0; q < nq; ++q) {
    size_t v = 0;
    while (v < distinct.size() && ws[distinct[v]] != ws[q]) ++v;
    if (v == distinct.size()) distinct.push_back(q);
    of[q] = v;
  }
  const size_t nv = distinct.size();
  // Parallel over point blocks; each block's partial sums are added in block order.
  const size_t block = 256, nb = (pts.size() + block - 1) / block;
  std::vector<double> partial(nb * nh * nv, 0.0);
  tbb::parallel_for(size_t(0), nb, [&](size_t b) {
    std::vector<double> y(nh);
    for (size_t i = b * block; i < std::min(pts.size(), (b + 1) * block); ++i) {
      basis.eval(pts[i], y.data());
      for (size_t v = 0; v < nv; ++v) {
        double* acc = &partial[(b * nv + v) * nh];
        const double wi = ws[distinct[v]][i];
        for (size_t k = 0; k < nh; ++k) acc[k] += wi * y[k];
      }
    }
  });
  std::vector<std::vector<double>> e(nq, std::vector<double>(nh, 0.0));
  for (size_t q = 0; q < nq; ++q) {
    for (size_t b = 0; b < nb; ++b)
      for (size_t k = 0; k < nh; ++k) e[q][k] += partial[(b * nv + of[q]) * nh + k];
    const auto c = disc::legendreMoments(mus[q], L);
    for (int n = 0; n <= L; ++n) e[q][harmonicIndex(n, 0)] -= std::sqrt((2.0 * n + 1) / (4 * kPi)) * c[size_t(n)];
  }
  return e;
}

std::vector<double> harmonicErrors(std::span<const Vec3> pts, std::span<const double> w, disc::Measure mu, int L) {
  const std::vector<double> one(w.begin(), w.end());
  return harmonicErrors(pts, std::span<const std::vector<double>>(&one, 1), std::span<const disc::Measure>(&mu, 1), L)[0];
}

double truncatedWce2Spectral(std::span<const double> e, int L) {
  double s = 0;
  for (int n = 0; n <= L; ++n) {
    double sn = 0;
    for (int m = -n; m <= n; ++m) sn += e[harmonicIndex(n, m)] * e[harmonicIndex(n, m)];
    s += lambda(n) * sn;
  }
  return s;
}

double truncatedWce2Kernel(std::span<const Vec3> pts, std::span<const double> w, disc::Measure mu, int L) {
  const size_t n = pts.size();
  auto kt = [L](double t) {
    double pm = 1, p = t, s = 1;
    for (int k = 1; k <= L; ++k) {
      s += p / (double(k) * (k + 1));
      const double nx = ((2.0 * k + 1) * t * p - k * pm) / (k + 1);
      pm = p;
      p = nx;
    }
    return s;
  };
  std::vector<double> rows(n, 0.0);
  tbb::parallel_for(size_t(0), n, [&](size_t i) {
    double s = 0;
    for (size_t j = 0; j < n; ++j) s += w[j] * kt(dot(pts[i], pts[j]));
    rows[i] = w[i] * s;
  });
  const auto c = disc::legendreMoments(mu, L);
  double pair = 0, pot = 0, cst = 1;
  for (size_t i = 0; i < n; ++i) {
    pair += rows[i];
    double pm = 1, p = pts[i].z, u = 1;
    for (int k = 1; k <= L; ++k) {
      u += c[size_t(k)] * p / (double(k) * (k + 1));
      const double nx = ((2.0 * k + 1) * pts[i].z * p - k * pm) / (k + 1);
      pm = p;
      p = nx;
    }
    pot += w[i] * u;
  }
  for (int k = 1; k <= L; ++k) cst += c[size_t(k)] * c[size_t(k)] / (double(k) * (k + 1));
  return pair - 2 * pot + cst;
}

GpResult gpExperiment(std::span<const double> e, int L, int M, uint64_t seed) {
  if (L < 0 || M < 2) throw std::invalid_argument("gpExperiment: need L >= 0 and M >= 2");
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::vector<double> scale(e.size());
  for (int n = 0; n <= L; ++n)
    for (int m = -n; m <= n; ++m) scale[harmonicIndex(n, m)] = std::sqrt(lambda(n)) * e[harmonicIndex(n, m)];
  double sum2 = 0;
  for (int k = 0; k < M; ++k) {
    double err = 0;
    for (double s : scale) err += g(rng) * s;
    sum2 += err * err;
  }
  GpResult r;
  r.L = L;
  r.M = M;
  r.mse = sum2 / M;
  r.wce2 = truncatedWce2Spectral(e, L);
  r.ratio = r.wce2 > 0 ? r.mse / r.wce2 : 0;
  r.ratioSe = std::sqrt(2.0 / M);
  return r;
}

std::vector<RandomCap> randomCaps(int M, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<RandomCap> caps(size_t(std::max(M, 0)));
  for (RandomCap& c : caps) {
    const double z = 1 - 2 * u(rng), phi = 2 * kPi * u(rng), r = std::sqrt(std::max(0.0, 1 - z * z));
    c.c = {r * std::cos(phi), r * std::sin(phi), z};
    c.t = 2 * u(rng) - 1;
  }
  return caps;
}

std::vector<double> capMeasures(std::span<const RandomCap> caps, disc::Measure mu) {
  std::vector<double> out(caps.size());
  tbb::parallel_for(size_t(0), caps.size(), [&](size_t k) { out[k] = disc::capMeasure(caps[k].c, caps[k].t, mu); });
  return out;
}

std::vector<std::vector<double>> capWeightSums(std::span<const Vec3> pts, std::span<const std::vector<double>> ws,
                                               std::span<const RandomCap> caps) {
  const size_t nv = ws.size();
  std::vector<std::vector<double>> sums(nv, std::vector<double>(caps.size(), 0.0));
  tbb::parallel_for(size_t(0), caps.size(), [&](size_t k) {
    const RandomCap c = caps[k];
    double s[4];
    for (size_t v0 = 0; v0 < nv; v0 += 4) {  // up to 4 vectors per sweep over the points
      const size_t m = std::min<size_t>(4, nv - v0);
      const double* w[4] = {ws[v0].data(), ws[v0 + (m > 1)].data(), ws[v0 + (m > 2 ? 2 : 0)].data(),
                            ws[v0 + (m > 3 ? 3 : 0)].data()};
      s[0] = s[1] = s[2] = s[3] = 0;
      for (size_t i = 0; i < pts.size(); ++i)
        if (dot(c.c, pts[i]) >= c.t)
          for (size_t v = 0; v < m; ++v) s[v] += w[v][i];
      for (size_t v = 0; v < m; ++v) sums[v0 + v][k] = s[v];
    }
  });
  return sums;
}

std::vector<double> capErrors(std::span<const Vec3> pts, std::span<const double> w, std::span<const RandomCap> caps,
                              std::span<const double> exact) {
  const std::vector<double> one(w.begin(), w.end());
  std::vector<double> err = capWeightSums(pts, std::span<const std::vector<double>>(&one, 1), caps)[0];
  for (size_t k = 0; k < err.size(); ++k) err[k] -= exact[k];
  return err;
}

CapResult capExperiment(std::span<const Vec3> pts, std::span<const double> w, disc::Measure mu, int M, uint64_t seed) {
  if (M < 2) throw std::invalid_argument("capExperiment: need M >= 2");
  const auto caps = randomCaps(M, seed);
  const auto exact = capMeasures(caps, mu);
  const auto err = capErrors(pts, w, caps, exact);
  double s = 0, s2 = 0;
  for (double e : err) {
    s += e * e;
    s2 += e * e * e * e;
  }
  CapResult r;
  r.M = M;
  r.mse = s / M;
  const double var = std::max(0.0, (s2 / M - r.mse * r.mse) * M / (M - 1.0));
  r.mseSe = std::sqrt(var / M);
  r.dcap2 = disc::capDiscrepancy2(pts, w, mu);
  const double expect = r.dcap2 / 2;
  r.ratio = expect > 0 ? r.mse / expect : 0;
  r.ratioSe = expect > 0 ? r.mseSe / expect : 0;
  return r;
}

}  // namespace sph::quad
