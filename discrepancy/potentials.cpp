#include "discrepancy/potentials.h"

#include <boost/math/quadrature/gauss.hpp>
#include <boost/math/quadrature/tanh_sinh.hpp>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <stdexcept>

namespace sph::disc {
namespace {
constexpr double kPi = std::numbers::pi;
constexpr int kDeg = 20;         // Chebyshev degree per panel
constexpr int kGraded = 48;      // geometric panels [2^-(k+1), 2^-k] on each side of z = 0
constexpr double kTol = 1e-15;   // tanh-sinh relative tolerance

// M_p(a, s) = int_0^{2pi} max(0, a + s cos psi)^p dpsi, s >= 0.
double circleMoment(Height h, double a, double s) {
  if (h == Height::Full) return 2 * kPi;
  const int p = h == Height::Upper ? 0 : (h == Height::Clamped ? 1 : 2);
  if (a >= s) return p == 0 ? 2 * kPi : (p == 1 ? 2 * kPi * a : 2 * kPi * (a * a + 0.5 * s * s));
  if (a <= -s) return 0;
  const double psi0 = std::acos(std::clamp(-a / s, -1.0, 1.0));
  const double S = std::sqrt(std::max(0.0, (s - a) * (s + a)));
  if (p == 0) return 2 * psi0;
  if (p == 1) return 2 * (a * psi0 + S);
  return 2 * ((a * a + 0.5 * s * s) * psi0 + 1.5 * a * S);
}

double tanhSinh(const std::function<double(double)>& f, double a, double b) {
  if (!(b > a)) return 0;
  // One integrator per thread: its abscissa tables are built once and are read-only afterwards.
  thread_local boost::math::quadrature::tanh_sinh<double> ts(12);
  double err = 0, l1 = 0;
  // Integrated on [-1, 1] after an affine map: Boost's own mapping of a short interval far from 0
  // ((a + b) / (b - a) large, as between two nearby kinks) measures the distance to the end
  // points in ulps of that ratio and breaks the assumption its abscissa search relies on.
  const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
  const auto g = [&](double t) { return half * f(std::clamp(mid + half * t, a, b)); };
  return ts.integrate(g, -1.0, 1.0, kTol, &err, &l1);
}

// Chebyshev-Lobatto nodes on [-1, 1], increasing.
const std::array<double, kDeg + 1>& chebNodes() {
  static const auto nodes = [] {
    std::array<double, kDeg + 1> x{};
    for (int j = 0; j <= kDeg; ++j) x[j] = std::cos(kPi * (kDeg - j) / kDeg);
    return x;
  }();
  return nodes;
}
double chebNode(int j, double a, double b) { return 0.5 * (a + b) + 0.5 * (b - a) * chebNodes()[j]; }

}  // namespace

std::string_view toString(Measure m) {
  switch (m) {
    case Measure::Sphere: return "sphere";
    case Measure::Hemisphere: return "hemisphere";
    case Measure::Cosine: return "cosine";
  }
  return "?";
}

Measure parseMeasure(std::string_view s) {
  if (s == "sphere") return Measure::Sphere;
  if (s == "hemisphere") return Measure::Hemisphere;
  if (s == "cosine") return Measure::Cosine;
  throw std::invalid_argument("unknown measure '" + std::string(s) + "' (valid: sphere, hemisphere, cosine)");
}

double measureDensity(Measure m, Vec3 x) {
  switch (m) {
    case Measure::Sphere: return 1 / (4 * kPi);
    case Measure::Hemisphere: return x.z >= 0 ? 1 / (2 * kPi) : 0;
    case Measure::Cosine: return std::max(x.z, 0.0) / kPi;
  }
  return 0;
}

bool inSupport(Measure m, Vec3 x) { return m == Measure::Sphere || x.z >= 0; }

std::string_view toString(BaseKernel k) { return k == BaseKernel::CuiFreeden ? "cui-freeden" : "distance"; }

double baseKernel(BaseKernel k, double t) {
  t = std::clamp(t, -1.0, 1.0);
  const double d = std::sqrt(2 - 2 * t);
  return k == BaseKernel::CuiFreeden ? 1 - 2 * std::log1p(0.5 * d) : d;
}

double zonalIntegral(const std::function<double(double)>& g, double az, Height h, std::span<const double> breaks) {
  az = std::clamp(az, -1.0, 1.0);
  const double r = std::sqrt(std::max(0.0, (1 - az) * (1 + az)));
  std::vector<double> cuts{-1.0, 1.0};
  if (h != Height::Full) {
    cuts.push_back(-r);
    cuts.push_back(r);
  }
  for (double b : breaks)
    if (b > -1 && b < 1) cuts.push_back(b);
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  const auto f = [&](double t) {
    const double st = std::sqrt(std::max(0.0, (1 - t) * (1 + t)));
    return g(t) * circleMoment(h, t * az, st * r);
  };
  double sum = 0;
  for (size_t i = 0; i + 1 < cuts.size(); ++i) sum += tanhSinh(f, cuts[i], cuts[i + 1]);
  return sum;
}

double zonalIntegral(const std::function<double(double)>& g, double az, Measure mu, Height h,
                     std::span<const double> breaks) {
  switch (mu) {
    case Measure::Sphere: return zonalIntegral(g, az, h, breaks) / (4 * kPi);
    case Measure::Hemisphere:
      return zonalIntegral(g, az, h == Height::Full ? Height::Upper : h, breaks) / (2 * kPi);
    case Measure::Cosine:
      if (h == Height::ClampedSq) throw std::invalid_argument("zonalIntegral: max(z,0)^3 has no closed circle moment here");
      return zonalIntegral(g, az, h == Height::Clamped ? Height::ClampedSq : Height::Clamped, breaks) / kPi;
  }
  return 0;
}

std::vector<double> legendreMoments(Measure mu, int nmax) {
  std::vector<double> c(size_t(nmax) + 1, 0.0);
  c[0] = 1;
  if (mu == Measure::Sphere) return c;
  // P_m(0) for m = 0..nmax+2, and I_m = int_0^1 P_m(z) dz.
  std::vector<double> p0(size_t(nmax) + 3, 0.0), I(size_t(nmax) + 3, 0.0);
  p0[0] = 1;
  for (int m = 0; m + 2 <= nmax + 2; m += 2) p0[m + 2] = -double(m + 1) / double(m + 2) * p0[m];
  I[0] = 1;
  for (int m = 1; m <= nmax + 1; ++m) I[m] = (p0[m - 1] - p0[m + 1]) / (2.0 * m + 1);
  for (int n = 1; n <= nmax; ++n)
    c[n] = mu == Measure::Hemisphere ? I[n] : 2 * ((n + 1) * I[n + 1] + n * I[n - 1]) / (2.0 * n + 1);
  return c;
}

double potentialSeries(Measure mu, double z, int nmax) {
  const auto c = legendreMoments(mu, nmax);
  double pm = 1, p = z, sum = 0;  // P_{n-1}, P_n
  for (int n = 1; n <= nmax; ++n) {
    sum += c[n] * p / (double(n) * (n + 1));
    const double next = ((2.0 * n + 1) * z * p - n * pm) / (n + 1);
    pm = p;
    p = next;
  }
  return sum;
}

double constantSeries(Measure mu, int nmax) {
  const auto c = legendreMoments(mu, nmax);
  double sum = 0;
  for (int n = nmax; n >= 1; --n) sum += c[n] * c[n] / (double(n) * (n + 1));
  return sum;
}

double Potential::direct(double z) const {
  const BaseKernel k = k_;
  return zonalIntegral([k](double t) { return baseKernel(k, t); }, z, mu_, Height::Full);
}

Potential::Potential(Measure mu, BaseKernel k) : mu_(mu), k_(k) {
  // Panels: geometric towards z = 0 (the only point where the potential is not smooth), uniform
  // panels of width 1/8 on [1/2, 1]; mirrored for z < 0.
  std::vector<double> pos{0.0};
  for (int e = kGraded; e >= 1; --e) pos.push_back(std::ldexp(1.0, -e));
  for (int j = 5; j <= 8; ++j) pos.push_back(j / 8.0);
  for (size_t i = pos.size(); i-- > 1;) breaks_.push_back(-pos[i]);
  for (double p : pos) breaks_.push_back(p);
  const size_t panels = breaks_.size() - 1;
  values_.resize(panels * (kDeg + 1));
  if (mu == Measure::Sphere) {
    // Rotation invariance: the potential is the kernel's sphere mean everywhere.
    const double v = k == BaseKernel::CuiFreeden ? 0.0 : 4.0 / 3.0;
    std::fill(values_.begin(), values_.end(), v);
    constant_ = v;
    return;
  }
  // Isolated: get() holds a lock while building, so this thread must not pick up outer tasks
  // (which may call get() themselves) while it waits for the nodes.
  tbb::this_task_arena::isolate([&] {
    tbb::parallel_for(size_t(0), values_.size(), [&](size_t k) {
      const size_t p = k / (kDeg + 1);
      values_[k] = direct(chebNode(int(k % (kDeg + 1)), breaks_[p], breaks_[p + 1]));
    });
  });
  // int U dmu: mu's z-density (1 on [0,1] or 2z), Gauss-Legendre per panel of the interpolant.
  double c = 0;
  for (size_t p = 0; p < panels; ++p) {
    if (breaks_[p] < 0) continue;
    c += boost::math::quadrature::gauss<double, 30>::integrate(
        [&](double z) { return (*this)(z) * (mu == Measure::Cosine ? 2 * z : 1.0); }, breaks_[p], breaks_[p + 1]);
  }
  constant_ = c;
}

double Potential::operator()(double z) const {
  z = std::clamp(z, -1.0, 1.0);
  const auto it = std::upper_bound(breaks_.begin() + 1, breaks_.end() - 1, z);
  const size_t p = size_t(it - breaks_.begin()) - 1;
  const double a = breaks_[p], b = breaks_[p + 1];
  const double* v = &values_[p * (kDeg + 1)];
  const double u = (2 * z - a - b) / (b - a);
  const auto& nodes = chebNodes();
  // Barycentric interpolation on the Chebyshev-Lobatto nodes (weights (-1)^j, halved at the ends).
  double num = 0, den = 0;
  for (int j = 0; j <= kDeg; ++j) {
    const double diff = u - nodes[j];
    if (diff == 0) return v[j];
    double w = (j & 1) ? -1.0 : 1.0;
    if (j == 0 || j == kDeg) w *= 0.5;
    w /= diff;
    num += w * v[j];
    den += w;
  }
  return num / den;
}

const Potential& Potential::get(Measure mu, BaseKernel k) {
  static std::mutex m;
  static std::map<std::pair<int, int>, std::unique_ptr<Potential>> cache;
  std::lock_guard<std::mutex> lock(m);
  auto& slot = cache[{int(mu), int(k)}];
  if (!slot) slot = std::make_unique<Potential>(mu, k);
  return *slot;
}

}  // namespace sph::disc
