// Fresnel reflectance (renderer/lobes/fresnel.h) against independent double-precision formulas:
// the dielectric against the Fresnel equations written with the incident and transmitted indices
// (Born & Wolf sec. 1.5.2); the conductor against the real-arithmetic form of the complex Fresnel
// equations (the a^2, b^2 form, e.g. Lagarde 2013, "Memo on Fresnel equations") and the closed
// form at normal incidence ((n-1)^2 + k^2) / ((n+1)^2 + k^2); k = 0 against the dielectric.
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/lobes/fresnel.h"

namespace sph::test::verification {
namespace {
using sph::render::frComplex;
using sph::render::frDielectric;
using sph::render::V3;

// n1: index of the incident side, n2: of the transmitted side.
double dielectricRef(double cosI, double n1, double n2) {
  const double sinT = n1 / n2 * std::sqrt(std::max(0.0, 1 - cosI * cosI));
  if (sinT >= 1) return 1;
  const double cosT = std::sqrt(1 - sinT * sinT);
  const double rs = (n1 * cosI - n2 * cosT) / (n1 * cosI + n2 * cosT);
  const double rp = (n2 * cosI - n1 * cosT) / (n2 * cosI + n1 * cosT);
  return 0.5 * (rs * rs + rp * rp);
}

// Conductor in real arithmetic: a^2 + b^2 = sqrt((n^2 - k^2 - sin^2)^2 + 4 n^2 k^2).
double conductorRef(double cosI, double n, double k) {
  const double c2 = cosI * cosI, s2 = 1 - c2;
  const double t0 = n * n - k * k - s2;
  const double a2b2 = std::sqrt(t0 * t0 + 4 * n * n * k * k);
  const double a = std::sqrt(std::max(0.0, 0.5 * (a2b2 + t0)));
  const double t1 = a2b2 + c2, t2 = 2 * cosI * a;
  const double rs = (t1 - t2) / (t1 + t2);
  const double t3 = c2 * a2b2 + s2 * s2, t4 = t2 * s2;
  const double rp = rs * (t3 - t4) / (t3 + t4);
  return 0.5 * (rs + rp);
}

const double kCosines[] = {1.0, 0.9, 0.7, 0.5, 0.3, 0.1, 0.01, 1e-4, 1e-6};

TEST(FresnelDielectric, MatchesFresnelEquationsFromBothSides) {
  for (double eta : {1.0001, 1.33, 1.5, 2.4, 40.0}) {
    for (double c : kCosines) {
      // The reference takes the inputs as rounded to float (eta = 1.0001 is 1.000100017 in float).
      const double ef = float(eta), cf = float(c);
      const double out = frDielectric(float(c), float(eta)), in = frDielectric(float(-c), float(eta));
      EXPECT_NEAR(out, dielectricRef(cf, 1, ef), 2e-6) << "eta " << eta << " cos " << c << " from outside";
      EXPECT_NEAR(in, dielectricRef(cf, ef, 1), 2e-6) << "eta " << eta << " cos " << c << " from inside";
    }
  }
}

TEST(FresnelDielectric, TotalInternalReflectionBeyondTheCriticalAngle) {
  const double eta = 1.5, cosCrit = std::sqrt(1 - 1 / (eta * eta));
  EXPECT_EQ(frDielectric(-float(cosCrit) * 0.99f, float(eta)), 1.0f);
  EXPECT_LT(frDielectric(-std::min(1.0f, float(cosCrit) * 1.01f), float(eta)), 1.0f);
  EXPECT_NEAR(frDielectric(1.0f, 1.5f), 0.04, 1e-7);  // ((1.5 - 1) / (1.5 + 1))^2
}

// A gold-like index in the green (n = 0.43, k = 2.455): the closed form at normal incidence.
TEST(FresnelConductor, GoldAtNormalIncidence) {
  const double n = 0.43, k = 2.455;
  const double ref = ((n - 1) * (n - 1) + k * k) / ((n + 1) * (n + 1) + k * k);
  EXPECT_NEAR(frComplex(1.0f, {float(n), float(k)}), ref, 2e-6);
  EXPECT_NEAR(ref, 0.7869, 1e-4);  // about 79% at normal incidence
}

TEST(FresnelConductor, MatchesTheRealArithmeticForm) {
  const double cases[][2] = {{0.43, 2.455}, {0.2, 3.9}, {1.5, 0}, {2.9, 3.1}, {0.05, 1e3}, {40, 0}, {1, 1e-3}};
  for (const auto& nk : cases)
    for (double c : kCosines) {
      const double f = frComplex(float(c), {float(nk[0]), float(nk[1])});
      EXPECT_NEAR(f, conductorRef(double(float(c)), double(float(nk[0])), double(float(nk[1]))), 5e-6) << "n " << nk[0] << " k " << nk[1] << " cos " << c;
      EXPECT_TRUE(f >= 0 && f <= 1);
    }
}

TEST(FresnelConductor, ZeroKIsTheDielectric) {
  for (double eta : {1.0001, 1.5, 2.4, 40.0, 0.7})
    for (double c : kCosines)
      EXPECT_NEAR(frComplex(float(c), {float(eta), 0.0f}), frDielectric(float(c), float(eta)), 2e-6)
          << "eta " << eta << " cos " << c;
}

TEST(FresnelConductor, PerChannelAndGrazingLimit) {
  const V3 eta{0.2f, 0.4f, 1.5f}, k{3.9f, 2.4f, 1.8f};
  const V3 f = frComplex(0.6f, eta, k);
  for (int c = 0; c < 3; ++c) EXPECT_FLOAT_EQ(f[c], frComplex(0.6f, {eta[c], k[c]}));
  const V3 g = frComplex(0.0f, eta, k);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(g[c], 1.0, 1e-6) << "a conductor reflects everything at grazing incidence";
  // Out-of-range cosines are clamped, not propagated.
  EXPECT_TRUE(std::isfinite(frComplex(1.5f, {0.2f, 3.0f})) && std::isfinite(frComplex(-0.5f, {0.2f, 3.0f})));
}

}  // namespace
}  // namespace sph::test::verification
