// Known values of D(N) checked with the engine and the sampler library's point sets.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "discrepancy/discrepancy.h"
#include "samplers/pointset.h"

namespace sph::test::discrepancy {
namespace {

// iid uniform points: E[D^2] = 1/(4 pi N) exactly. 400 fixed seeds; the mean must lie within 3
// standard errors (a correct engine passes with probability ~0.997; the seeds are fixed, so the
// outcome is deterministic). A missing diagonal, a factor 2 in the off-diagonal sum or a wrong
// kernel constant all move the mean by far more than 3 standard errors.
TEST(DiscrepancyValues, IidUniformMeanSquareIsOneOverFourPiN) {
  for (int n : {10, 64, 500}) {
    const int m = 400;
    double sum = 0, sum2 = 0;
    for (int s = 0; s < m; ++s) {
      std::mt19937_64 rng(0x5eed0000u + 1000u * n + s);
      std::normal_distribution<double> g;
      std::vector<Vec3> p(static_cast<size_t>(n));
      for (Vec3& v : p) v = Vec3{g(rng), g(rng), g(rng)};  // the engine renormalizes
      const double d = sph::discrepancy(p);
      sum += d * d;
      sum2 += d * d * d * d;
    }
    const double mean = sum / m, var = (sum2 / m - mean * mean) * m / (m - 1);
    const double expect = 1.0 / (4 * std::numbers::pi * n), se = std::sqrt(var / m);
    EXPECT_LE(std::fabs(mean - expect), 3 * se) << "n=" << n << " mean=" << mean << " expect=" << expect;
    // The standard error is a modest fraction of the mean, so the 3-sigma band is informative.
    EXPECT_LT(3 * se, 0.25 * expect) << "n=" << n;
  }
}

// The library's uniform method (exact area-preserving map) fed by mt19937 seeds gives the same law.
TEST(DiscrepancyValues, LibraryUniformSphereMatchesIidLaw) {
  const int n = 256, m = 300;
  double sum = 0, sum2 = 0;
  for (int s = 0; s < m; ++s) {
    const double d = sph::discrepancy(generatePoints("uniform", "mt19937", n, 77 + s, Domain::Sphere));
    sum += d * d;
    sum2 += d * d * d * d;
  }
  const double mean = sum / m, se = std::sqrt((sum2 / m - mean * mean) / (m - 1));
  EXPECT_LE(std::fabs(mean - 1.0 / (4 * std::numbers::pi * n)), 3 * se);
}

// Spherical Fibonacci points: D ~ 0.255 N^{-3/4}; the constant stays within 5 %
// while N grows 64-fold, i.e. the decay order is 3/4 (iid would be 1/2, a plateau 0).
TEST(DiscrepancyValues, SphericalFibonacciDecaysLikeNToMinusThreeQuarters) {
  for (int n : {500, 4000, 32000}) {
    std::vector<Vec3> p(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(std::max(0.0, 1 - z * z));
      const double phi = 2 * std::numbers::pi * i / std::numbers::phi;
      p[size_t(i)] = {r * std::cos(phi), r * std::sin(phi), z};
    }
    const double c = sph::discrepancy(p) * std::pow(n, 0.75);
    EXPECT_NEAR(c, 0.255, 0.05 * 0.255) << "n=" << n;
  }
}

// Points with density f of z = cos(theta) (axially symmetric) have, as N -> infinity,
//   4 pi D_inf^2 = sum_{n>=1} c_n^2 / (n(n+1)),  c_n = E_f[P_n(z)],
// from the Legendre expansion K(t) = sum_{n>=1} P_n(t) / (n(n+1)) (Cui & Freeden 1997) and the
// addition theorem. On the hemisphere: uniform f = 1 on [0, 1] gives c_n = I_n = int_0^1 P_n
// = (P_{n-1}(0) - P_{n+1}(0)) / (2n+1); cosine-weighted f = 2z gives, with
// z P_n = ((n+1) P_{n+1} + n P_{n-1}) / (2n+1), c_n = 2 ((n+1) I_{n+1} + n I_{n-1}) / (2n+1).
// c_n = O(n^{-3/2}), so the terms fall like n^{-5} and 20000 terms leave < 1e-16.
double hemisphereDInf(bool cosineWeighted) {
  const int nMax = 20000;
  std::vector<double> p0(nMax + 3);  // P_n(0): P_0 = 1, P_1 = 0, n P_n = -(n-1) P_{n-2}
  p0[0] = 1;
  p0[1] = 0;
  for (int n = 2; n < nMax + 3; ++n) p0[n] = -double(n - 1) / n * p0[n - 2];
  auto integral = [&](int n) { return n == 0 ? 1.0 : (p0[n - 1] - p0[n + 1]) / (2 * n + 1); };
  double s = 0;
  for (int n = nMax; n >= 1; --n) {  // small terms first
    const double c = cosineWeighted ? 2 * ((n + 1) * integral(n + 1) + n * integral(n - 1)) / (2 * n + 1) : integral(n);
    s += c * c / (double(n) * (n + 1));
  }
  return std::sqrt(s / (4 * std::numbers::pi));
}

TEST(DiscrepancyValues, HemispherePlateauSeries) {
  EXPECT_NEAR(hemisphereDInf(true), 0.136089, 5e-7);
  EXPECT_NEAR(hemisphereDInf(false), 0.100322, 5e-7);
}

// Hemisphere-only sets scored with the sphere kernel plateau at D_inf. With Halton points the excess
// over D_inf is O(1/N); the distance to the plateau must shrink with N and be below 1e-3 at the
// paper's largest N.
void expectPlateau(const char* method, double dInf) {
  double prevGap = 1;
  for (int n : {96, 768, 12288}) {
    const double d = sph::discrepancy(generatePoints(method, "halton", n, 0, Domain::Hemisphere));
    const double gap = std::fabs(d - dInf);
    EXPECT_LT(gap, prevGap) << method << " n=" << n << " D=" << d;
    prevGap = gap;
  }
  EXPECT_LT(prevGap, 1e-3) << method;
}
TEST(DiscrepancyValues, CosineHemispherePlateau) { expectPlateau("cosine", hemisphereDInf(true)); }
TEST(DiscrepancyValues, UniformHemispherePlateau) { expectPlateau("uniform", hemisphereDInf(false)); }

// The exact equal-area separation variants on the sphere decay roughly like N^{-3/4}: the
// log-log slope between N = 96 and 12288 lies in [-0.95, -0.6] (iid would be -0.5).
TEST(DiscrepancyValues, ExactSeparationVariantsDecay) {
  for (const char* m : {"tri-sep-ea", "quad-sep-ea", "combined-sep-ea"}) {
    const double d0 = sph::discrepancy(generatePoints(m, "halton", 96, 0, Domain::Sphere));
    const double d1 = sph::discrepancy(generatePoints(m, "halton", 12288, 0, Domain::Sphere));
    const double slope = std::log(d1 / d0) / std::log(128.0);
    EXPECT_GE(slope, -0.95) << m;
    EXPECT_LE(slope, -0.6) << m << " D(96)=" << d0 << " D(12288)=" << d1;
  }
}

}  // namespace
}  // namespace sph::test::discrepancy
