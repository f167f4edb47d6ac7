// The rough dielectric and the conductor in pbrt-v4's general form (renderer/lobes/
// dielectric_bxdf.h, conductor_bxdf.h): chi-square of their sampling against their pdf with wo on
// both sides of the surface, the sample's f and pdf against f() and pdf(), reciprocity
// (conductor: f(wo, wi) = f(wi, wo); dielectric: the radiance-mode BTDF is the importance-mode
// BTDF with the directions swapped, Veach 1997 sec. 5.2), energy (directional albedo <= 1, and
// the smooth limits), and the hard cases (alpha 1e-4 and 1, cos 1e-6, eta 1.0001 and 40,
// k 0 and 1e3) finite. Significance: alpha = 0.01 over the chi-square family of this file
// (Sidak), fixed seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "renderer/lobes/conductor_bxdf.h"
#include "renderer/lobes/dielectric_bxdf.h"
#include "tests/common/chi2.h"

namespace sph::test::verification {
namespace {
namespace c2 = sph::test::common;
namespace bx = sph::render::bxdf;
using sph::Vec3;
using sph::render::TrowbridgeReitz;
using sph::render::V3;

const double kCosines[] = {0.9, 0.4, 0.05};
const double kAlphas[] = {0.05, 0.3, 1.0};
// eta = 1.0001 is not in the chi-square family: its transmission lobe is a near-Dirac peak around
// -wo that no histogram resolves and whose recomputed half vector wi eta' + wo cancels; it is
// covered by the energy, reciprocity and hard-case tests.
const double kEtas[] = {1.5, 40.0};
// dielectric: alphas x cosines x etas x sides; conductor: alphas x cosines
constexpr int kChi2Family = 3 * 3 * 2 * 2 + 3 * 3;

V3 direction(double cosTheta, double phi) {
  const double s = std::sqrt(std::max(0.0, 1 - cosTheta * cosTheta));
  return {float(s * std::cos(phi)), float(s * std::sin(phi)), float(cosTheta)};
}
Vec3 toVec(V3 v) { return {v.x, v.y, v.z}; }
V3 toV3(const Vec3& v) { return {float(v.x), float(v.y), float(v.z)}; }

// Chi-square of a bxdf's sample() against its pdf() over the sphere, and every sample's own f
// and pdf against f() and pdf() at the sampled direction.
template <class B>
void checkSampling(const B& b, V3 wo, uint64_t seed, const std::string& what) {
  c2::Options o;
  o.region = c2::Region::Sphere;
  o.samples = 200000;
  o.numTests = kChi2Family;
  o.allowFailures = true;  // total internal reflection, reflections below the horizon
  o.normTolerance = 1e-5;
  // The sample's pdf comes from its own half vector, pdf() from the one recomputed from (wo, wi),
  // which for a transmission from inside a dense medium (eta 40) is off by up to ~1% in float.
  o.pdfTolerance = 3e-2;
  o.thetaBins = 20, o.phiBins = 40;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  int64_t fMismatch = 0, checked = 0;
  const auto r = c2::test(
      [&](int64_t) {
        const float uc = u(rng), u0 = u(rng), u1 = u(rng);
        const bx::Sample s = b.sample(wo, uc, u0, u1, bx::Mode::Radiance);
        if (!s.valid) return c2::Sample{};
        const V3 f = b.f(wo, s.wi, bx::Mode::Radiance);
        // Directions whose recomputed half vector is ill-conditioned (wi close to -wo for
        // reflection, or to the refraction's singular direction) are skipped for the f check.
        if (std::fabs(dot(wo, s.wi)) < 0.999f) {
          ++checked;
          if (!(std::fabs(f.x - s.f.x) <= 2e-3f * s.f.x + 1e-6f)) ++fMismatch;
        }
        return c2::Sample{true, toVec(s.wi), double(s.pdf)};
      },
      [&](const Vec3& w) { return double(b.pdf(wo, toV3(w), bx::Mode::Radiance)); }, o);
  EXPECT_TRUE(r.passed) << what << ": " << r.message;
  EXPECT_LE(fMismatch, checked / 2000) << what << ": samples whose f differs from f() at the sampled direction";
}

// ------------------------------------------------------------------------------------------
using DielParam = std::tuple<double, double, double, bool>;  // alpha, cos, eta, wo below
class RoughDielectric : public ::testing::TestWithParam<DielParam> {};

TEST_P(RoughDielectric, SamplingMatchesPdfAndF) {
  const auto& [alpha, c, eta, below] = GetParam();
  const bx::Dielectric d{float(eta), TrowbridgeReitz(float(alpha), float(alpha))};
  V3 wo = direction(c, 0.3);
  if (below) wo = -wo;
  checkSampling(d, wo, uint64_t(alpha * 1000 + c * 100 + eta * 7 + (below ? 3 : 0)),
                "alpha " + std::to_string(alpha) + " cos " + std::to_string(c) + " eta " + std::to_string(eta));
}

INSTANTIATE_TEST_SUITE_P(Bxdf, RoughDielectric,
                         ::testing::Combine(::testing::ValuesIn(kAlphas), ::testing::ValuesIn(kCosines),
                                            ::testing::ValuesIn(kEtas), ::testing::Bool()),
                         [](const auto& info) {
                           return "Alpha" + std::to_string(int(std::get<0>(info.param) * 100)) + "_Cos" +
                                  std::to_string(int(std::get<1>(info.param) * 100)) + "_Eta" +
                                  std::to_string(int(std::get<2>(info.param) * 10000)) +
                                  (std::get<3>(info.param) ? "_Inside" : "_Outside");
                         });

TEST(RoughDielectric, RadianceBtdfIsTheAdjointOfTheImportanceBtdf) {
  // Exact in real arithmetic. In float the generalized half vector of a transmission is
  // ill-conditioned, and for eta = 40 the inside direction lies within 1.4 degrees of the
  // critical angle of its facet, where F changes fastest: there a share of the pairs differs.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (double eta : {1.5, 1.0001, 40.0}) {
    const sph::render::bxdf::Dielectric d{float(eta), TrowbridgeReitz(0.3f, 0.6f)};
    int n = 0, loose = 0;
    for (int i = 0; i < 4000; ++i) {
      const V3 wo = direction(2 * u(rng) - 1, 6.283 * u(rng)), wi = direction(2 * u(rng) - 1, 6.283 * u(rng));
      const float a = d.f(wo, wi, bx::Mode::Radiance).x, b = d.f(wi, wo, bx::Mode::Importance).x;
      if (a == 0 && b == 0) continue;
      ++n;
      if (!(std::fabs(a - b) <= 2e-3f * std::max(a, b) + 1e-5f)) ++loose;
    }
    EXPECT_GT(n, 1000);
    EXPECT_LE(loose, eta > 10 ? n / 20 : n / 500) << "eta " << eta << ": " << loose << " of " << n << " pairs differ";
    std::printf("eta %g: %d of %d pairs differ by more than 2e-3\n", eta, loose, n);
  }
}

// Directional albedo in importance mode (no radiance scaling): at most 1, and close to 1 for a
// nearly smooth interface (a single-scattering microfacet model loses energy only at roughness).
TEST(RoughDielectric, AlbedoAtMostOneAndNearOneWhenNearlySmooth) {
  for (double eta : {1.5, 1.0001, 40.0})
    for (double alpha : {0.01, 0.3, 1.0})
      for (double c : {0.9, 0.3}) {
        const bx::Dielectric d{float(eta), TrowbridgeReitz(float(alpha), float(alpha))};
        std::mt19937_64 rng(11);
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        double sum = 0, sum2 = 0;
        const int n = 100000;
        const V3 wo = direction(c, 0);
        for (int i = 0; i < n; ++i) {
          const float uc = u(rng), u0 = u(rng), u1 = u(rng);
          const bx::Sample s = d.sample(wo, uc, u0, u1, bx::Mode::Importance);
          const double w = s.valid ? s.f.x * std::fabs(s.wi.z) / s.pdf : 0.0;
          sum += w, sum2 += w * w;
        }
        const double m = sum / n, se = std::sqrt(std::max(0.0, sum2 / n - m * m) / n);
        EXPECT_LE(m, 1 + 4 * se) << "eta " << eta << " alpha " << alpha << " cos " << c;
        if (alpha <= 0.01) {
          EXPECT_NEAR(m, 1.0, 4 * se + 2e-3) << "eta " << eta << " cos " << c;
        }
      }
}

// f and pdf from the sample's own microfacet normal reproduce the sample's f and pdf exactly.
TEST(RoughDielectric, OwnHalfVectorReproducesTheSample) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (float eta : {1.5f, 1.0001f, 40.0f})
    for (bool below : {false, true}) {
      const bx::Dielectric d{eta, TrowbridgeReitz(0.2f, 0.4f)};
      const V3 wo = below ? -direction(0.5, 0.7) : direction(0.5, 0.7);
      int n = 0;
      for (int i = 0; i < 2000; ++i) {
        const float uc = u(rng), u0 = u(rng), u1 = u(rng);
        const bx::Sample s = d.sample(wo, uc, u0, u1, bx::Mode::Radiance);
        if (!s.valid) continue;
        float pdf;
        const float f = d.fPdfHalf(wo, s.wi, s.wm, bx::Mode::Radiance, pdf);
        EXPECT_NEAR(f, s.f.x, 1e-5f * s.f.x) << "eta " << eta;
        EXPECT_NEAR(pdf, s.pdf, 1e-5f * s.pdf) << "eta " << eta;
        ++n;
      }
      EXPECT_GT(n, 1000);
    }
}

TEST(SmoothDielectric, WeightsAreFresnelAndRadianceScaled) {
  const bx::Dielectric d{1.5f, TrowbridgeReitz(1e-4f, 1e-4f)};
  ASSERT_TRUE(d.isSpecular());
  const V3 wo = direction(0.6, 0.2);
  const float F = sph::render::frDielectric(0.6f, 1.5f);
  const bx::Sample r = d.sample(wo, 0.0f, 0.5f, 0.5f, bx::Mode::Radiance);
  ASSERT_TRUE(r.valid && r.specular && r.reflection);
  EXPECT_NEAR(r.f.x * std::fabs(r.wi.z) / r.pdf, 1.0, 1e-6);
  const bx::Sample t = d.sample(wo, 0.999f, 0.5f, 0.5f, bx::Mode::Radiance);
  ASSERT_TRUE(t.valid && t.specular && !t.reflection);
  EXPECT_NEAR(t.pdf, 1 - F, 1e-6);
  EXPECT_NEAR(t.f.x * std::fabs(t.wi.z) / t.pdf, 1 / (1.5 * 1.5), 1e-6);
  EXPECT_NEAR(t.wi.x, -wo.x / 1.5, 1e-6) << "Snell's law";
  EXPECT_EQ(d.f(wo, t.wi, bx::Mode::Radiance).x, 0.0f);
  EXPECT_EQ(d.pdf(wo, t.wi, bx::Mode::Radiance), 0.0f);
}

// ------------------------------------------------------------------------------------------
using CondParam = std::tuple<double, double>;  // alpha, cos
class RoughConductor : public ::testing::TestWithParam<CondParam> {};

TEST_P(RoughConductor, SamplingMatchesPdfAndF) {
  const auto& [alpha, c] = GetParam();
  const bx::Conductor b{TrowbridgeReitz(float(alpha), float(alpha) * 0.7f), {0.2f, 0.9f, 1.1f}, {3.9f, 2.4f, 2.2f}};
  checkSampling(b, direction(c, 1.3), uint64_t(alpha * 1000 + c * 100), "alpha " + std::to_string(alpha) + " cos " + std::to_string(c));
}
INSTANTIATE_TEST_SUITE_P(Bxdf, RoughConductor, ::testing::Combine(::testing::ValuesIn(kAlphas), ::testing::ValuesIn(kCosines)),
                         [](const auto& info) {
                           return "Alpha" + std::to_string(int(std::get<0>(info.param) * 100)) + "_Cos" +
                                  std::to_string(int(std::get<1>(info.param) * 100));
                         });

TEST(RoughConductor, ReciprocalAndAlbedoAtMostOne) {
  const bx::Conductor b{TrowbridgeReitz(0.25f, 0.5f), {0.2f, 0.9f, 1.1f}, {3.9f, 2.4f, 2.2f}};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 2000; ++i) {
    const V3 wo = direction(u(rng), 6.283 * u(rng)), wi = direction(u(rng), 6.283 * u(rng));
    const V3 a = b.f(wo, wi, bx::Mode::Radiance), r = b.f(wi, wo, bx::Mode::Radiance);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], r[c], 1e-5f * std::max(a[c], 1.0f));
  }
  // Perfect reflector (k huge): the albedo is the microfacet model's single-scattering albedo.
  const bx::Conductor white{TrowbridgeReitz(0.05f, 0.05f), V3(1.0f), V3(1e3f)};
  std::uniform_real_distribution<float> uf(0.0f, 1.0f);
  double sum = 0;
  const int n = 50000;
  for (int i = 0; i < n; ++i) {
    const float uc = uf(rng), u0 = uf(rng), u1 = uf(rng);
    const bx::Sample s = white.sample(direction(0.7, 0), uc, u0, u1, bx::Mode::Radiance);
    if (s.valid) sum += s.f.x * std::fabs(s.wi.z) / s.pdf;
  }
  EXPECT_NEAR(sum / n, 1.0, 5e-3) << "a nearly smooth perfect conductor reflects (almost) everything";
}

TEST(SmoothConductor, MirrorWithComplexFresnel) {
  const V3 eta{0.2f, 0.9f, 1.1f}, k{3.9f, 2.4f, 2.2f};
  const bx::Conductor b{TrowbridgeReitz(5e-4f, 5e-4f), eta, k};
  const V3 wo = direction(0.35, 0.8);
  const bx::Sample s = b.sample(wo, 0.3f, 0.2f, 0.9f, bx::Mode::Radiance);
  ASSERT_TRUE(s.valid && s.specular);
  EXPECT_FLOAT_EQ(s.wi.x, -wo.x);
  EXPECT_FLOAT_EQ(s.wi.z, wo.z);
  const V3 F = sph::render::frComplex(wo.z, eta, k);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(s.f[c] * std::fabs(s.wi.z) / s.pdf, F[c], 1e-6);
  EXPECT_TRUE(isBlack(b.f(wo, s.wi, bx::Mode::Radiance)));
}

// Every hard-case combination: f, pdf and samples finite and non-negative, for both microfacet
// distributions.
template <class MF>
void hardCases() {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  auto finite = [](const bx::Sample& s) {
    return !s.valid || (isFinite(s.f) && std::isfinite(s.pdf) && s.pdf >= 0 && isFinite(s.wi) && std::fabs(length(s.wi) - 1) < 1e-4f);
  };
  for (float alpha : {1e-4f, 0.0101f, 1.0f})
    for (float c : {1.0f, 0.5f, 1e-6f})
      for (bool below : {false, true}) {
        V3 wo = direction(c, 0.5);
        if (below) wo = -wo;
        for (float eta : {1.0001f, 1.5f, 40.0f}) {
          const bx::MicrofacetDielectric<MF> d{eta, MF(alpha, alpha)};
          for (int i = 0; i < 200; ++i) {
            const float uc = u(rng), u0 = u(rng), u1 = u(rng);
            const bx::Sample s = d.sample(wo, uc, u0, u1, bx::Mode::Radiance);
            EXPECT_TRUE(finite(s)) << MF::kName << " dielectric alpha " << alpha << " cos " << c << " eta " << eta;
            const V3 wi = direction(2 * u(rng) - 1, 6.283 * u(rng));
            EXPECT_TRUE(isFinite(d.f(wo, wi, bx::Mode::Radiance)) && std::isfinite(d.pdf(wo, wi, bx::Mode::Radiance)));
          }
        }
        for (float k : {0.0f, 1e3f}) {
          const bx::MicrofacetConductor<MF> b{MF(alpha, alpha), V3(1.5f), V3(k)};
          for (int i = 0; i < 200; ++i) {
            const float uc = u(rng), u0 = u(rng), u1 = u(rng);
            EXPECT_TRUE(finite(b.sample(wo, uc, u0, u1, bx::Mode::Radiance))) << MF::kName << " conductor alpha " << alpha << " k " << k;
            const V3 wi = direction(u(rng), 6.283 * u(rng));
            EXPECT_TRUE(isFinite(b.f(wo, wi, bx::Mode::Radiance)) && std::isfinite(b.pdf(wo, wi, bx::Mode::Radiance)));
          }
        }
      }
}

TEST(HardCases, FinitePdfFAndSamples) {
  hardCases<TrowbridgeReitz>();
  hardCases<sph::render::Beckmann>();
}

}  // namespace
}  // namespace sph::test::verification
