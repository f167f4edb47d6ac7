// The layered BSDF (renderer/lobes/layered.h): the Henyey-Greenstein phase function's sampling
// against its density by chi-square; determinism of the stochastic f and pdf; white furnaces (a
// clear coat over a white diffuse base, with and without a non-absorbing medium: every walk ends
// by leaving the slab, so the directional albedo is 1 up to the walks cut at maxDepth); and
// agreement of sample() with f(): the mean weight of the samples falling in each of a set of
// direction bins against the integral of f cos over the bin (estimated from f() at uniformly
// distributed directions) -- both estimate the same quantity only if f's estimator and the
// sampling walk describe the same BSDF. The hard cases stay finite. Significance: alpha = 0.01
// per family (Sidak over the tests of the family), fixed seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "renderer/lobes/conductor_bxdf.h"
#include "renderer/lobes/dielectric_bxdf.h"
#include "renderer/lobes/layered.h"
#include "tests/common/chi2.h"
#include "tests/support/support.h"

namespace sph::test::verification {
namespace {
namespace c2 = sph::test::common;
namespace bx = sph::render::bxdf;
using sph::Vec3;
using sph::render::TrowbridgeReitz;
using sph::render::V3;
using sph::test::support::kPi;

V3 direction(double cosTheta, double phi) {
  const double s = std::sqrt(std::max(0.0, 1 - cosTheta * cosTheta));
  return {float(s * std::cos(phi)), float(s * std::sin(phi)), float(cosTheta)};
}
Vec3 toVec(V3 v) { return {v.x, v.y, v.z}; }

// Two-sided normal quantile for the family-wise z-tests (bisection on erfc).
double zFor(double alpha, int tests) {
  const double p = c2::sidak(alpha, tests);
  double lo = 0, hi = 10;
  for (int i = 0; i < 100; ++i) {
    const double m = 0.5 * (lo + hi);
    (std::erfc(m / std::sqrt(2.0)) > p ? lo : hi) = m;
  }
  return hi;
}

TEST(HenyeyGreenstein, SamplingMatchesThePhaseFunction) {
  const double gs[] = {-0.7, 0.0, 0.3, 0.9};
  for (double g : gs) {
    const bx::HenyeyGreenstein hg{float(g)};
    const V3 wo = normalize(V3(0.3f, -0.5f, 0.8f));
    c2::Options o;
    o.region = c2::Region::Sphere;
    o.samples = 200000;
    o.numTests = 4;
    o.normTolerance = 1e-5;
    o.pdfTolerance = 1e-4;
    std::mt19937_64 rng(uint64_t(100 + g * 10));
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const auto r = c2::test(
        [&](int64_t) {
          float pdf;
          const float u0 = u(rng), u1 = u(rng);
          const V3 wi = hg.sample(wo, u0, u1, pdf);
          return c2::Sample{true, toVec(wi), double(pdf)};
        },
        [&](const Vec3& w) { return double(hg.p(wo, {float(w.x), float(w.y), float(w.z)})); }, o);
    EXPECT_TRUE(r.passed) << "g " << g << ": " << r.message;
    EXPECT_NEAR(r.pdfIntegral, 1.0, 1e-4);
  }
  // pbrt's convention: forward scattering (g > 0) continues the propagation direction -wo.
  const bx::HenyeyGreenstein fwd{0.8f};
  EXPECT_GT(fwd.p(V3(0, 0, 1), V3(0, 0, -1)), fwd.p(V3(0, 0, 1), V3(0, 0, 1)));
}

using CoatedDiffuse = bx::Layered<bx::Dielectric, bx::Diffuse>;
using CoatedConductor = bx::Layered<bx::Dielectric, bx::Conductor>;

CoatedDiffuse coatedDiffuse(float alpha, float eta, V3 r, const bx::LayerParams& p) {
  return CoatedDiffuse(bx::Dielectric{eta, TrowbridgeReitz(alpha, alpha)}, bx::Diffuse{r}, p);
}

TEST(Layered, EvaluationIsADeterministicFunctionOfTheDirections) {
  bx::LayerParams p;
  p.albedo = V3(0.5f), p.thickness = 0.2f;
  const CoatedDiffuse l = coatedDiffuse(0.3f, 1.5f, V3(0.6f), p);
  const V3 wo = direction(0.6, 0.1), wi = direction(0.4, 2.0);
  const V3 f1 = l.f(wo, wi, bx::Mode::Radiance), f2 = l.f(wo, wi, bx::Mode::Radiance);
  EXPECT_EQ(f1.x, f2.x);
  EXPECT_EQ(l.pdf(wo, wi, bx::Mode::Radiance), l.pdf(wo, wi, bx::Mode::Radiance));
  const bx::Sample s1 = l.sample(wo, 0.7f, 0.2f, 0.4f, bx::Mode::Radiance), s2 = l.sample(wo, 0.7f, 0.2f, 0.4f, bx::Mode::Radiance);
  EXPECT_EQ(s1.wi.x, s2.wi.x);
  EXPECT_EQ(s1.pdf, s2.pdf);
  // Two-sided: the mirrored configuration gives the same value.
  EXPECT_EQ(l.f(-wo, -wi, bx::Mode::Radiance).x, f1.x);
}

struct Albedo {
  double mean = 0, se = 0;
};
template <class L>
Albedo sampledAlbedo(const L& l, V3 wo, int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const float uc = u(rng), u0 = u(rng), u1 = u(rng);
    const bx::Sample s = l.sample(wo, uc, u0, u1, bx::Mode::Radiance);
    const double w = s.valid ? s.f.x * std::fabs(s.wi.z) / s.pdf : 0.0;
    sum += w, sum2 += w * w;
  }
  const double m = sum / n;
  return {m, std::sqrt(std::max(0.0, sum2 / n - m * m) / n)};
}

// A smooth lossless coat over a white base (and a white medium): all light comes back out. Without
// a medium the slab is made thin (pbrt's slab absorbs with sigma_t = 1 when the albedo is 0). The
// walks cut at maxDepth = 256 lose less than 1e-3 here. A rough coat loses energy at every
// internal reflection (the single-scattering microfacet model, strongest from inside: measured
// 0.78 for alpha 0.3 at cos 0.5), so there only albedo <= 1 is required.
TEST(Layered, WhiteFurnaceOfACoatedWhiteDiffuse) {
  const double z = zFor(0.01, 8);
  int k = 0;
  for (float alpha : {1e-4f, 0.3f})
    for (bool medium : {false, true})
      for (double c : {0.8, 0.2}) {
        bx::LayerParams p;
        p.maxDepth = 256;
        p.thickness = 1e-7f;
        if (medium) p.albedo = V3(1.0f), p.thickness = 0.5f, p.g = 0.3f;
        const CoatedDiffuse l = coatedDiffuse(alpha, 1.5f, V3(1.0f), p);
        const Albedo a = sampledAlbedo(l, direction(c, 0.4), 100000, 17 + k++);
        if (alpha < 1e-3f) {
          EXPECT_NEAR(a.mean, 1.0, z * a.se + 1e-3) << "medium " << medium << " cos " << c;
        } else {
          EXPECT_LE(a.mean, 1.0 + z * a.se) << "medium " << medium << " cos " << c;
          EXPECT_GT(a.mean, 0.5) << "medium " << medium << " cos " << c;
        }
      }
}

// Mean weight per bin of (cos theta, phi) over the sphere from sample(), against the integral of
// f |cos| over the bin from f() at stratified uniform directions.
template <class L>
void checkSampleAgainstEval(const L& l, V3 wo, uint64_t seed, int familySize, const std::string& what) {
  const int nt = 6, np = 4, bins = nt * np;  // cos theta in 6 bands over [-1, 1], phi in 4
  auto binOf = [&](V3 w) {
    const int t = std::min(nt - 1, int((w.z + 1) * 0.5 * nt));
    double phi = std::atan2(w.y, w.x);
    if (phi < 0) phi += 2 * kPi;
    return t * np + std::min(np - 1, int(phi / (2 * kPi) * np));
  };
  std::vector<double> sSum(bins), sSum2(bins), eSum(bins), eSum2(bins);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const int ns = 200000, ne = 200000;
  for (int i = 0; i < ns; ++i) {
    const float uc = u(rng), u0 = u(rng), u1 = u(rng);
    const bx::Sample s = l.sample(wo, uc, u0, u1, bx::Mode::Radiance);
    if (!s.valid || s.specular) continue;  // Dirac parts are not in f
    const double w = s.f.x * std::fabs(s.wi.z) / s.pdf;
    sSum[binOf(s.wi)] += w, sSum2[binOf(s.wi)] += w * w;
  }
  for (int i = 0; i < ne; ++i) {  // uniform on the sphere, density 1 / (4 pi)
    const double zc = 2 * u(rng) - 1, phi = 2 * kPi * u(rng);
    const V3 wi = direction(zc, phi);
    const double v = l.f(wo, wi, bx::Mode::Radiance).x * std::fabs(wi.z) * 4 * kPi;
    eSum[binOf(wi)] += v, eSum2[binOf(wi)] += v * v;
  }
  const double z = zFor(0.01, familySize * bins);
  for (int b = 0; b < bins; ++b) {
    const double ms = sSum[b] / ns, vs = (sSum2[b] / ns - ms * ms) / ns;
    const double me = eSum[b] / ne, ve = (eSum2[b] / ne - me * me) / ne;
    EXPECT_LE(std::fabs(ms - me), z * std::sqrt(std::max(0.0, vs + ve)) + 2e-4)
        << what << " bin " << b << ": sampled " << ms << " evaluated " << me;
  }
}

TEST(Layered, SamplingAgreesWithEvaluation) {
  const int family = 6;
  bx::LayerParams p;
  p.maxDepth = 64;
  checkSampleAgainstEval(coatedDiffuse(0.3f, 1.5f, V3(0.8f), p), direction(0.7, 0.3), 1, family, "rough coat, diffuse");
  checkSampleAgainstEval(coatedDiffuse(1e-4f, 1.5f, V3(0.8f), p), direction(0.3, 0.3), 2, family, "smooth coat, diffuse");
  bx::LayerParams m = p;
  m.albedo = V3(0.9f), m.thickness = 0.3f, m.g = -0.4f;
  checkSampleAgainstEval(coatedDiffuse(0.5f, 1.33f, V3(0.5f), m), direction(0.5, 1.0), 3, family, "rough coat, medium, diffuse");
  const bx::Conductor gold{TrowbridgeReitz(0.2f, 0.2f), V3(0.143f / 1.5f, 0.374f / 1.5f, 1.442f / 1.5f),
                           V3(3.983f / 1.5f, 2.385f / 1.5f, 1.603f / 1.5f)};
  checkSampleAgainstEval(CoatedConductor(bx::Dielectric{1.5f, TrowbridgeReitz(0.3f, 0.3f)}, gold, p), direction(0.8, 0.3), 4,
                         family, "rough coat, rough conductor");
  checkSampleAgainstEval(CoatedConductor(bx::Dielectric{1.5f, TrowbridgeReitz(1e-4f, 1e-4f)}, gold, p), direction(0.6, 0.3), 5,
                         family, "smooth coat, rough conductor");
  checkSampleAgainstEval(CoatedConductor(bx::Dielectric{1.5f, TrowbridgeReitz(0.3f, 0.3f)}, gold, m), direction(0.4, 0.3), 6,
                         family, "rough coat, medium, rough conductor");
}

TEST(Layered, HardCasesStayFinite) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  int evaluated = 0;
  for (float alpha : {1e-4f, 1.0f})
    for (float eta : {1.0001f, 40.0f})
      for (float albedo : {0.0f, 1.0f})
        for (float thickness : {1e-6f, 0.01f, 10.0f})
          for (float k : {0.0f, 1e3f}) {
            bx::LayerParams p;
            p.albedo = V3(albedo), p.thickness = thickness, p.g = 0.9f;
            const CoatedConductor cc(bx::Dielectric{eta, TrowbridgeReitz(alpha, alpha)},
                                     bx::Conductor{TrowbridgeReitz(alpha, alpha), V3(1.2f), V3(k)}, p);
            const CoatedDiffuse cd = coatedDiffuse(alpha, eta, V3(1.0f), p);
            for (float c : {1.0f, 1e-6f}) {
              const V3 wo = direction(c, 0.2), wi = direction(u(rng), 6.283 * u(rng));
              const float uc = u(rng), u0 = u(rng), u1 = u(rng);
              for (const bx::Sample& s : {cc.sample(wo, uc, u0, u1, bx::Mode::Radiance), cd.sample(wo, uc, u0, u1, bx::Mode::Radiance)})
                EXPECT_TRUE(!s.valid || (isFinite(s.f) && std::isfinite(s.pdf) && s.pdf > 0 && isFinite(s.wi)));
              EXPECT_TRUE(isFinite(cc.f(wo, wi, bx::Mode::Radiance)) && std::isfinite(cc.pdf(wo, wi, bx::Mode::Radiance)));
              EXPECT_TRUE(isFinite(cd.f(wo, wi, bx::Mode::Radiance)) && std::isfinite(cd.pdf(wo, wi, bx::Mode::Radiance)));
              ++evaluated;
            }
          }
  EXPECT_EQ(evaluated, 96);
}

}  // namespace
}  // namespace sph::test::verification
