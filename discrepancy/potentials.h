// Target measures of a sphere quadrature and the potentials of the two pair kernels against them.
//
// A measure mu is a probability measure on S^2 whose density (w.r.t. solid angle) depends on z only:
//   sphere      1/(4 pi)
//   hemisphere  1/(2 pi) on z >= 0
//   cosine      max(z, 0)/pi        (the cosine-weighted hemisphere)
// For such mu and a kernel k(x.y), the potential U(x) = int k(x.y) dmu(y) depends on x only through
// z = x_z. Two base kernels (the non-constant parts of the worst-case and cap kernels):
//   CuiFreeden  K(t) = 1 - 2 ln(1 + sqrt((1 - t)/2)) = sum_{n>=1} P_n(t)/(n(n+1))   (Cui & Freeden 1997)
//   Distance    d(t) = |x - y| = sqrt(2 - 2t)
// Potentials are tabulated once per (measure, kernel) to ~1e-14 on geometrically graded Chebyshev
// panels in z (the potential is smooth except at z = 0, where the density jumps or kinks); the
// nodes are filled by tanh-sinh quadrature of the one-dimensional Funk-Hecke form
//   int_{S^2} g(a.y) (y_z)_+^p dsigma(y) = int_{-1}^{1} g(t) M_p(t a_z, sqrt(1-t^2) sqrt(1-a_z^2)) dt,
//   M_p(a, s) = int_0^{2 pi} max(0, a + s cos psi)^p dpsi  (closed form, p = 0, 1, 2; "full" = 2 pi),
// and checked against the Legendre series (Funk-Hecke coefficients c_n = E_mu[P_n(z)]).
#pragma once
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "samplers/vec3.h"

namespace sph::disc {

enum class Measure { Sphere, Hemisphere, Cosine };
std::string_view toString(Measure m);
// "sphere" | "hemisphere" | "cosine"; throws std::invalid_argument naming the valid values.
Measure parseMeasure(std::string_view s);
// Density of mu w.r.t. solid angle at the unit vector x.
double measureDensity(Measure m, Vec3 x);
// Whether x lies in the (closed) support of mu.
bool inSupport(Measure m, Vec3 x);

enum class BaseKernel { CuiFreeden, Distance };
std::string_view toString(BaseKernel k);
double baseKernel(BaseKernel k, double t);  // K(t) or sqrt(2 - 2t), t clamped to [-1, 1]

// Height factor of a zonal integral: the integrand is g(a.y) * h(y_z).
enum class Height {
  Full,       // h = 1 on the whole sphere
  Upper,      // h = 1[z >= 0]
  Clamped,    // h = max(z, 0)
  ClampedSq,  // h = max(z, 0)^2
};

// int_{S^2} g(a.y) h(y_z) dsigma(y) (unnormalized solid angle) for a unit axis with z-component az,
// by tanh-sinh quadrature on [-1, 1] split at the kinks of M (t = +-sqrt(1 - az^2)) and at the
// points `breaks` where g is not smooth (e.g. a cap's height). Relative tolerance ~1e-14.
double zonalIntegral(const std::function<double(double)>& g, double az, Height h,
                     std::span<const double> breaks = {});
// The same against mu: int g(a.y) h(y_z) dmu(y) (mu's density folded into the height factor).
// Throws std::invalid_argument if the combination is not one of the closed forms (e.g. ClampedSq
// against cosine).
double zonalIntegral(const std::function<double(double)>& g, double az, Measure mu, Height h,
                     std::span<const double> breaks = {});

// Funk-Hecke coefficients c_n = E_mu[P_n(z)], n = 0..nmax (closed forms; c_0 = 1).
std::vector<double> legendreMoments(Measure mu, int nmax);

// Tabulated potential of a base kernel against mu.
class Potential {
 public:
  // The shared table of (mu, k), built on first use (thread-safe).
  static const Potential& get(Measure mu, BaseKernel k);

  // int k(x.y) dmu(y) for |x| = 1 with x_z = z.
  double operator()(double z) const;
  // int int k(x.y) dmu(x) dmu(y).
  double constant() const { return constant_; }
  // The same potential by direct quadrature (slow; for tests and for the table itself).
  double direct(double z) const;
  Measure measure() const { return mu_; }
  BaseKernel kernel() const { return k_; }
  size_t nodes() const { return values_.size(); }

  Potential(Measure mu, BaseKernel k);  // builds the table (tens of ms)

 private:
  Measure mu_;
  BaseKernel k_;
  std::vector<double> breaks_;  // panel boundaries in z, increasing
  std::vector<double> values_;  // (kDeg + 1) Chebyshev-node values per panel
  double constant_ = 0;
};

// The potential of CuiFreeden against mu by the Legendre series truncated at degree nmax, with the
// exact tail bound unavailable: for cross-checks only.
double potentialSeries(Measure mu, double z, int nmax);
// 1 + sum_{n=1}^{nmax} c_n^2 / (n(n+1)) - 1, i.e. the constant of K against mu by the series.
double constantSeries(Measure mu, int nmax);

}  // namespace sph::disc
