// Potentials, constants and closed-form zonal integrals of the worst-case library, each checked
// against an independent computation (Legendre series, brute-force product quadrature).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "discrepancy/cap.h"
#include "discrepancy/potentials.h"
#include "tests/quadrature/gauss_legendre.h"
#include "tests/support/support.h"

namespace sph::test::discrepancy {
using namespace sph::disc;
namespace {
using sph::test::support::kPi;

// Brute force: int g(y) dmu(y) by a Gauss-Legendre product rule in (z, phi), split at z = 0.
double bruteForce(const std::function<double(Vec3)>& g, Measure mu, int nz = 400, int nphi = 800) {
  std::vector<double> x, w;
  sph::test::quadrature::gaussLegendre(nz, x, w);
  double sum = 0;
  for (int half = 0; half < 2; ++half) {
    if (mu != Measure::Sphere && half == 0) continue;
    for (int i = 0; i < nz; ++i) {
      const double z = half == 0 ? -0.5 * (x[i] + 1) : 0.5 * (x[i] + 1), wz = 0.5 * w[i];
      const double r = std::sqrt(std::max(0.0, 1 - z * z));
      for (int j = 0; j < nphi; ++j) {
        const double phi = 2 * kPi * (j + 0.5) / nphi;
        const Vec3 y{r * std::cos(phi), r * std::sin(phi), z};
        sum += wz * (2 * kPi / nphi) * g(y) * measureDensity(mu, y);
      }
    }
  }
  return sum;
}

TEST(Potentials, TableMatchesDirectQuadrature) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (Measure mu : {Measure::Hemisphere, Measure::Cosine})
    for (BaseKernel k : {BaseKernel::CuiFreeden, BaseKernel::Distance}) {
      const Potential& p = Potential::get(mu, k);
      double worst = 0;
      for (int i = 0; i < 300; ++i) {
        double z = u(rng);
        if (i % 3 == 0) z = std::ldexp(z, -int(i % 40));  // crowd z = 0, the non-smooth point
        worst = std::max(worst, std::fabs(p(z) - p.direct(z)));
      }
      EXPECT_LT(worst, 1e-13) << toString(mu) << " " << toString(k);
    }
}

TEST(Potentials, CuiFreedenMatchesLegendreSeries) {
  for (Measure mu : {Measure::Hemisphere, Measure::Cosine}) {
    const Potential& p = Potential::get(mu, BaseKernel::CuiFreeden);
    for (double z : {-0.97, -0.5, -0.01, 0.0, 0.003, 0.3, 0.77, 1.0}) {
      // Terms ~ n^-4 (interior z): the tail beyond n = 40000 is far below the tolerance.
      EXPECT_NEAR(p(z), potentialSeries(mu, z, 40000), 2e-12) << toString(mu) << " z=" << z;
    }
  }
}

TEST(Potentials, ConstantsMatchSeriesAndPlateaus) {
  for (Measure mu : {Measure::Hemisphere, Measure::Cosine})
    EXPECT_NEAR(Potential::get(mu, BaseKernel::CuiFreeden).constant(), constantSeries(mu, 100000), 1e-13);
  // A set following mu scored against the sphere tends to 4 pi D_inf^2 = constant (facts: D_inf =
  // 0.100322 for the uniform hemisphere, 0.136089 for the cosine hemisphere).
  EXPECT_NEAR(std::sqrt(Potential::get(Measure::Hemisphere, BaseKernel::CuiFreeden).constant() / (4 * kPi)), 0.100322, 1e-6);
  EXPECT_NEAR(std::sqrt(Potential::get(Measure::Cosine, BaseKernel::CuiFreeden).constant() / (4 * kPi)), 0.136089, 1e-6);
  EXPECT_EQ(Potential::get(Measure::Sphere, BaseKernel::CuiFreeden).constant(), 0.0);
  EXPECT_NEAR(Potential::get(Measure::Sphere, BaseKernel::Distance).direct(0.3), 4.0 / 3.0, 1e-14);
}

TEST(Potentials, DistancePotentialMatchesBruteForce) {
  for (Measure mu : {Measure::Hemisphere, Measure::Cosine}) {
    const Potential& p = Potential::get(mu, BaseKernel::Distance);
    for (double z : {-0.8, 0.0, 0.45, 0.99}) {
      const Vec3 x{std::sqrt(1 - z * z), 0, z};
      const double bf = bruteForce([&](Vec3 y) { return length(x - y); }, mu);
      EXPECT_NEAR(p(z), bf, 2e-6) << toString(mu) << " z=" << z;  // product rule limited by the kink at y = x
    }
    // int int |x - y| dmu dmu, brute force over x with the tabulated potential.
    const double bf = bruteForce([&](Vec3 x) { return p(x.z); }, mu);
    EXPECT_NEAR(p.constant(), bf, 1e-10) << toString(mu);
  }
}

TEST(ZonalIntegral, LegendrePolynomialsFollowFunkHecke) {
  // int P_l(a.y) dmu(y) = c_l P_l(a_z).
  const int lmax = 12;
  for (Measure mu : {Measure::Sphere, Measure::Hemisphere, Measure::Cosine}) {
    const auto c = legendreMoments(mu, lmax);
    for (int l : {0, 1, 2, 5, 12})
      for (double az : {-0.6, 0.0, 0.35, 1.0}) {
        auto P = [l](double t) {
          double pm = 1, p = t;
          if (l == 0) return 1.0;
          for (int n = 1; n < l; ++n) {
            const double nx = ((2.0 * n + 1) * t * p - n * pm) / (n + 1);
            pm = p;
            p = nx;
          }
          return p;
        };
        EXPECT_NEAR(zonalIntegral(P, az, mu, Height::Full), c[l] * P(az), 1e-14) << toString(mu) << " l=" << l;
      }
  }
}

TEST(ZonalIntegral, HeightFactorsMatchBruteForce) {
  const Vec3 a = normalize(Vec3{0.3, -0.5, 0.4});
  auto g = [](double t) { return std::exp(4 * (t - 1)); };
  for (Measure mu : {Measure::Sphere, Measure::Hemisphere, Measure::Cosine})
    for (Height h : {Height::Full, Height::Upper, Height::Clamped}) {
      const double exact = zonalIntegral(g, a.z, mu, h);
      const double bf = bruteForce(
          [&](Vec3 y) {
            const double hz = h == Height::Full ? 1.0 : (h == Height::Upper ? (y.z >= 0) : std::max(y.z, 0.0));
            return g(dot(a, y)) * hz;
          },
          mu);
      EXPECT_NEAR(exact, bf, 1e-9) << toString(mu) << " h=" << int(h);
    }
}

TEST(Cap, MeasureMatchesBruteForceAndKernelIdentity) {
  const Vec3 c = normalize(Vec3{0.2, 0.1, -0.3});
  for (Measure mu : {Measure::Sphere, Measure::Hemisphere, Measure::Cosine})
    for (double t : {-0.4, 0.2, 0.9}) {
      const double bf = bruteForce([&](Vec3 y) { return dot(c, y) >= t ? 1.0 : 0.0; }, mu, 800, 1600);
      EXPECT_NEAR(capMeasure(c, t, mu), bf, 2e-4) << toString(mu) << " t=" << t;  // indicator: O(1/n) brute force
    }
  // k_cap(x, y) = int_{-1}^{1} sigma(C(x,t) n C(y,t)) dt = 1 + E_c[min(x.c, y.c)]; brute force over c.
  const Vec3 x = normalize(Vec3{1, 2, 3}), y = normalize(Vec3{-1, 0.5, 0.2});
  const double bf = 1 + bruteForce([&](Vec3 cc) { return std::min(dot(x, cc), dot(y, cc)); }, Measure::Sphere, 800, 1600);
  EXPECT_NEAR(capKernel(x, y), bf, 1e-6);
}

}  // namespace
}  // namespace sph::test::discrepancy
