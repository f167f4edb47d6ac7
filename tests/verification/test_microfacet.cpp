// The Trowbridge-Reitz distribution (renderer/lobes/microfacet.h): D's projected area is 1
// (integral of D(h) cos(theta_h) over the hemisphere), G1 against a numerical integration of the
// visible projected area (G1(w) = cos(theta) / integral of max(0, w.h) D(h) dh, Heitz 2014,
// "Understanding the Masking-Shadowing Function", eq. 2) with an independent D, the visible-
// normal sampler against its density by chi-square, and finiteness at the hard cases.
// Significance: alpha = 0.01 over the family of chi-square tests of this file (Sidak-corrected),
// fixed seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "renderer/lobes/bxdf.h"
#include "renderer/lobes/microfacet.h"
#include "tests/common/chi2.h"
#include "tests/support/support.h"

namespace sph::test::verification {
namespace {
namespace c2 = sph::test::common;
using sph::Vec3;
using sph::render::Beckmann;
using sph::render::TrowbridgeReitz;
using sph::render::V3;
using sph::test::support::kPi;

struct Alphas {
  double ax, ay;
};
const Alphas kAlphas[] = {{0.05, 0.05}, {0.3, 0.3}, {1, 1}, {0.1, 0.5}, {0.6, 0.02}};
const double kCosines[] = {1.0, 0.7, 0.3, 0.02};
const double kPhis[] = {0.0, 1.1};
constexpr int kChi2Family = 5 * 4 * 2 * 2;  // alphas x cosines x phis x (normal, reflected)

// Independent anisotropic GGX D in double (Walter et al. 2007 eq. 33 in the slope form).
double dRef(const Vec3& h, double ax, double ay) {
  if (h.z <= 0) return 0;
  const double s = (h.x / ax) * (h.x / ax) + (h.y / ay) * (h.y / ay) + h.z * h.z;
  return 1 / (kPi * ax * ay * s * s);
}

Vec3 direction(double cosTheta, double phi) {
  const double s = std::sqrt(std::max(0.0, 1 - cosTheta * cosTheta));
  return {s * std::cos(phi), s * std::sin(phi), cosTheta};
}
V3 toV3(const Vec3& v) { return {float(v.x), float(v.y), float(v.z)}; }
Vec3 toVec(V3 v) { return {v.x, v.y, v.z}; }

TEST(TrowbridgeReitz, ProjectedAreaOfDIsOne) {
  for (const auto& a : kAlphas) {
    const TrowbridgeReitz mf(float(a.ax), float(a.ay));
    const double integral = c2::integrate([&](const Vec3& h) { return double(mf.D(toV3(h))) * h.z; },
                                          c2::Region::Hemisphere, 1e-7, 64, 128, 200000);
    EXPECT_NEAR(integral, 1.0, 2e-4) << "alpha " << a.ax << ", " << a.ay;
  }
}

TEST(TrowbridgeReitz, DMatchesTheIndependentFormula) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  for (const auto& a : kAlphas) {
    const TrowbridgeReitz mf(float(a.ax), float(a.ay));
    for (int i = 0; i < 1000; ++i) {
      const Vec3 h = direction(u(rng), 2 * kPi * u(rng));
      const double ref = dRef(h, a.ax, a.ay);
      EXPECT_NEAR(mf.D(toV3(h)), ref, 2e-5 * ref + 1e-6);
    }
  }
}

TEST(TrowbridgeReitz, G1MatchesTheVisibleProjectedArea) {
  for (const auto& a : kAlphas)
    for (double c : {1.0, 0.7, 0.3, 0.05})
      for (double phi : kPhis) {
        const Vec3 w = direction(c, phi);
        const double area = c2::integrate([&](const Vec3& h) { return std::max(0.0, dot(w, h)) * dRef(h, a.ax, a.ay); },
                                          c2::Region::Hemisphere, 1e-8, 64, 128, 200000);
        const TrowbridgeReitz mf(float(a.ax), float(a.ay));
        EXPECT_NEAR(mf.G1(toV3(w)), c / area, 5e-4) << "alpha " << a.ax << "," << a.ay << " cos " << c << " phi " << phi;
      }
}

TEST(TrowbridgeReitz, LambdaIsAccurateForTinyArguments) {
  // Near normal incidence with a small alpha, the naive (sqrt(1 + t) - 1) / 2 loses every digit.
  const TrowbridgeReitz mf(1e-3f, 1e-3f);
  const Vec3 w = direction(0.999, 0.3);
  const double t = (w.x * w.x + w.y * w.y) * 1e-6 / (w.z * w.z);
  EXPECT_NEAR(mf.lambda(toV3(w)) / (t / 4), 1.0, 1e-4);
  EXPECT_FLOAT_EQ(mf.G(toV3(w), toV3(w)), 1.0f / (1.0f + 2.0f * mf.lambda(toV3(w))));
}

// Beckmann (Mitsuba 3's form): D's projected area is 1, D against the slope-space formula, G1
// within the rational approximation's 0.35 % of Smith's exact Beckmann masking
// 2 / (1 + erf(a) + exp(-a^2) / (a sqrt(pi))) (Walter et al. 2007 eq. 27), and the sampler's
// normals against pdf = D cos by chi-square.
TEST(Beckmann, ProjectedAreaOfDIsOneAndDMatchesTheFormula) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  for (const auto& a : kAlphas) {
    const Beckmann mf(float(a.ax), float(a.ay));
    const double integral = c2::integrate([&](const Vec3& h) { return double(mf.D(toV3(h))) * h.z; },
                                          c2::Region::Hemisphere, 1e-7, 64, 128, 200000);
    EXPECT_NEAR(integral, 1.0, 5e-4) << "alpha " << a.ax << ", " << a.ay;
    for (int i = 0; i < 200; ++i) {
      const Vec3 h = direction(std::max(0.05, u(rng)), 2 * kPi * u(rng));
      const double sx = h.x / h.z / a.ax, sy = h.y / h.z / a.ay;  // slopes over alpha
      const double ref = std::exp(-(sx * sx + sy * sy)) / (kPi * a.ax * a.ay * std::pow(h.z, 4));
      EXPECT_NEAR(mf.D(toV3(h)), ref, 1e-4 * ref + 1e-6);
    }
  }
}

TEST(Beckmann, G1IsSmithsMaskingWithinTheApproximation) {
  for (const auto& a : kAlphas)
    for (double c : {1.0, 0.7, 0.3, 0.05})
      for (double phi : kPhis) {
        const Vec3 w = direction(c, phi);
        const double xy = std::sqrt(std::pow(a.ax * w.x, 2) + std::pow(a.ay * w.y, 2));
        const double exact = xy == 0 ? 1 : [&] {
          const double am = w.z / xy;
          return 2 / (1 + std::erf(am) + std::exp(-am * am) / (am * std::sqrt(kPi)));
        }();
        const Beckmann mf(float(a.ax), float(a.ay));
        EXPECT_NEAR(mf.G1(toV3(w)), exact, 0.0035 * exact + 1e-6) << "alpha " << a.ax << "," << a.ay << " cos " << c;
        EXPECT_FLOAT_EQ(mf.G(toV3(w), toV3(w)), mf.G1(toV3(w)) * mf.G1(toV3(w)));
      }
}

TEST(Beckmann, SampledNormalsFollowDCos) {
  int ai = 0;
  for (const auto& a : kAlphas) {
    const Beckmann mf(float(a.ax), float(a.ay));
    c2::Options o;
    o.region = c2::Region::Hemisphere;
    o.samples = 200000;
    o.numTests = 5;  // the alphas
    o.normTolerance = 1e-5;
    o.thetaBins = 20, o.phiBins = 40;
    std::mt19937_64 rng(77 + uint64_t(ai++));
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const V3 w = toV3(direction(0.6, 0.3));  // any: the density does not depend on it
    auto sampler = [&](int64_t) {
      const float u0 = u(rng), u1 = u(rng);
      return c2::Sample{true, toVec(mf.sampleWm(w, u0, u1))};
    };
    auto pdf = [&](const Vec3& h) {
      if (h.z <= 0) return 0.0;
      const double sx = h.x / h.z / a.ax, sy = h.y / h.z / a.ay;
      return std::exp(-(sx * sx + sy * sy)) / (kPi * a.ax * a.ay * std::pow(h.z, 3));  // D cos
    };
    const c2::Result r = c2::test(sampler, pdf, o);
    EXPECT_TRUE(r.passed) << "alpha " << a.ax << "," << a.ay << ": " << r.message;
  }
}

TEST(TrowbridgeReitz, HardCasesStayFinite) {
  for (float alpha : {1e-4f, 1e-3f, 1.0f})
    for (float c : {1.0f, 1e-3f, 1e-6f}) {
      const TrowbridgeReitz mf(alpha, alpha);
      const V3 w = toV3(direction(c, 0.4));
      EXPECT_TRUE(std::isfinite(mf.G1(w)) && mf.G1(w) >= 0 && mf.G1(w) <= 1);
      for (float u0 : {0.0f, 0.5f, 0.999999f})
        for (float u1 : {0.0f, 0.25f, 0.999999f}) {
          const V3 wm = mf.sampleWm(w, u0, u1), wmBelow = mf.sampleWm(-w, u0, u1);
          EXPECT_NEAR(length(wm), 1.0f, 1e-5f);
          EXPECT_GT(wm.z, 0.0f);
          EXPECT_GT(wmBelow.z, 0.0f) << "the sampled normal is in the upper hemisphere for w below";
          EXPECT_TRUE(std::isfinite(mf.D(wm)) && std::isfinite(mf.pdf(w, wm)));
        }
    }
  EXPECT_TRUE(TrowbridgeReitz(9e-4f, 0.5f).effectivelySmooth());
  EXPECT_FALSE(TrowbridgeReitz(1e-3f, 1e-3f).effectivelySmooth());
  EXPECT_FLOAT_EQ(TrowbridgeReitz::roughnessToAlpha(0.25f), 0.5f);
}

// ------------------------------------------------------------------------------------------
// Visible normals: chi-square of sampleWm against D_w, and of the reflected direction against
// D_w / (4 |w.h|) (the rough conductor's sampling density).
using VndfParam = std::tuple<int, double, double>;  // alpha index, cos(theta), phi
class Vndf : public ::testing::TestWithParam<VndfParam> {};

c2::Result vndfTest(const VndfParam& p, bool reflected) {
  // Plain copies: structured bindings cannot be captured by the lambdas below in C++20 (Clang 14).
  const int ai = std::get<0>(p);
  const double c = std::get<1>(p), phi = std::get<2>(p);
  const TrowbridgeReitz mf(float(kAlphas[ai].ax), float(kAlphas[ai].ay));
  const V3 w = toV3(direction(c, phi));
  const Vec3 wd = toVec(w);
  c2::Options o;
  o.region = c2::Region::Hemisphere;
  o.samples = 200000;
  o.numTests = kChi2Family;
  o.normTolerance = 1e-5;
  o.allowFailures = reflected;  // reflections below the horizon
  o.thetaBins = 20, o.phiBins = 40;
  std::mt19937_64 rng(1000 * ai + uint64_t(c * 100) + uint64_t(phi * 10) + (reflected ? 5 : 0));
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  auto sampler = [&](int64_t) {
    const float u0 = u(rng), u1 = u(rng);
    const V3 wm = mf.sampleWm(w, u0, u1);
    if (!reflected) return c2::Sample{true, toVec(wm)};
    const V3 wi = sph::render::bxdf::reflect(w, wm);
    return c2::Sample{wi.z > 0, toVec(normalize(wi))};
  };
  auto pdf = [&](const Vec3& v) {
    if (!reflected) {
      const double d = std::max(0.0, dot(wd, v)) * dRef(v, kAlphas[ai].ax, kAlphas[ai].ay);
      return d * double(mf.G1(w)) / c;
    }
    Vec3 h = wd + v;
    h = (1 / std::sqrt(dot(h, h))) * h;
    return std::max(0.0, dot(wd, h)) * dRef(h, kAlphas[ai].ax, kAlphas[ai].ay) * double(mf.G1(w)) / c / (4 * dot(wd, h));
  };
  return c2::test(sampler, pdf, o);
}

TEST_P(Vndf, NormalsFollowTheVisibleDistribution) {
  const auto r = vndfTest(GetParam(), false);
  EXPECT_TRUE(r.passed) << r.message;
}
TEST_P(Vndf, ReflectionsFollowTheConductorDensity) {
  const auto r = vndfTest(GetParam(), true);
  EXPECT_TRUE(r.passed) << r.message;
}

TEST(Vndf, SamplerPdfMatchesVisibleD) {
  const TrowbridgeReitz mf(0.2f, 0.45f);
  const V3 w = toV3(direction(0.4, 0.7));
  for (float u0 : {0.1f, 0.5f, 0.9f})
    for (float u1 : {0.1f, 0.6f}) {
      const V3 wm = mf.sampleWm(w, u0, u1);
      EXPECT_FLOAT_EQ(mf.pdf(w, wm), mf.visibleD(w, wm));
      EXPECT_FLOAT_EQ(mf.pdf(-w, wm), mf.pdf(w, wm)) << "the density does not depend on the side of w";
    }
}

INSTANTIATE_TEST_SUITE_P(Microfacet, Vndf,
                         ::testing::Combine(::testing::Range(0, 5), ::testing::ValuesIn(kCosines),
                                            ::testing::ValuesIn(kPhis)),
                         [](const auto& info) {
                           return "Alpha" + std::to_string(std::get<0>(info.param)) + "_Cos" +
                                  std::to_string(int(std::lround(std::get<1>(info.param) * 100))) + "_Phi" +
                                  std::to_string(int(std::lround(std::get<2>(info.param) * 10)));
                         });

}  // namespace
}  // namespace sph::test::verification
