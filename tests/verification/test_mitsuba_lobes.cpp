// The lobes of Mitsuba 3's plastic and thindielectric (renderer/lobes/plastic.h,
// thin_dielectric.h) against their closed forms in double precision: the plastic's diffuse f
// (Mitsuba 3 src/bsdfs/plastic.cpp), its specular weight and lobe choice, the thin sheet's
// reflectance R' = 2R / (1 + R) (src/bsdfs/thindielectric.cpp; pbrt-v4 ThinDielectricBxDF), and
// the hard cases: eta 1.0001 and 40 (the plastic: 2, the end of its range, and 40 refused),
// grazing cos 1e-6, both sides. The typed suite
// (test_lobe_family.cpp) covers their sampling, pdf, reciprocity and furnace.
//
// Tolerances: f 1e-5 relative (float arithmetic; plus 2e-7 / (1 - F) where 1 - F cancels),
// weights 1e-5 relative, directions 2e-6. The
// counting tests are binomial z-tests at alpha = 0.01 together, Sidak-corrected over
// kCountingTests; fixed seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "renderer/readers/material_rules.h"
#include "tests/common/chi2.h"
#include "tests/verification/lobe_driver.h"

namespace sph::test::verification {
namespace {
namespace r = sph::render;

const double kEtas[] = {1.0001, 1.49, 40.0};        // thin dielectric
const double kPlasticEtas[] = {1.0001, 1.49, 2.0};  // plastic: its range ends at 2 (renderer/lobes/plastic.h)
const double kCosines[] = {1.0, 0.5, 1e-6};
constexpr int kCountingTests = 3 * 3 * 2 + 3 * 3;  // thin dielectric: etas x cosines x sides; plastic: etas x cosines
constexpr double kAlpha = 0.01;
double zCount() { return normalQuantileTwoSided(sph::test::common::sidak(kAlpha, kCountingTests)); }

// Mitsuba's diffuse Fresnel reflectance fits, evaluated in double (Egan and Hilgeman 1973 below
// eta = 1, d'Eon and Irving 2011 above).
double fdr(double eta) {
  if (eta < 1) return -1.4399 * eta * eta + 0.7099 * eta + 0.6681 + 0.0636 / eta;
  const double x = 1 / eta;
  return 0.919317 - 3.4793 * x + 6.75335 * x * x - 7.80989 * x * x * x + 4.98554 * std::pow(x, 4) - 1.36881 * std::pow(x, 5);
}

r::Material plastic(double eta, const Rgb& diffuse, double specular, bool nonlinear) {
  r::Material m;
  m.set("plastic.diffuse", r::V3{float(diffuse[0]), float(diffuse[1]), float(diffuse[2])});
  m.set("plastic.specular", r::V3(float(specular)));
  m.set("plastic.ior", float(eta));
  m.set("plastic.nonlinear", nonlinear ? 1.0f : 0.0f);
  m.finalize();
  return m;
}

Vec3 dir(double c, double phi) {
  const double s = std::sqrt(std::max(0.0, 1 - c * c));
  return asFloat({s * std::cos(phi), s * std::sin(phi), c});
}

TEST(PlasticLobe, DiffuseIsMitsubasClosedForm) {
  const Rgb R = {0.8, 0.4, 0.1};
  for (double eta : kPlasticEtas)
    for (bool nonlinear : {false, true}) {
      const r::Material m = plastic(float(eta), R, 1, nonlinear);
      const double e = double(float(eta));
      for (double co : kCosines)
        for (double ci : {0.9, 0.3, 1e-6}) {
          const Vec3 wo = asFloat(incident(co)), wi = dir(ci, 2.1);
          const Evaluation ev = evaluate(m, wo, wi, {});
          const double to = 1 - fresnelDielectric(wo.z, 1 / e), ti = 1 - fresnelDielectric(wi.z, 1 / e), t = to * ti;
          // Grazing, 1 - F cancels: the float F's rounding (2e-7) is then a relative error of 2e-7 / (1 - F).
          const double rel = 1e-5 + 2e-7 / to + 2e-7 / ti;
          for (int c = 0; c < 3; ++c) {
            const double rc = double(float(R[c]));
            const double want = rc / (1 - (nonlinear ? rc : 1.0) * fdr(1 / e)) * t / (e * e * M_PI);
            EXPECT_NEAR(ev.f[c], want, rel * want + 1e-12) << "eta " << eta << " nonlinear " << nonlinear << " cos_o " << co << " cos_i " << ci;
          }
          EXPECT_TRUE(std::isfinite(ev.pdf) && ev.pdf >= 0);
        }
      // Nothing below the surface (a reflector).
      EXPECT_EQ(evaluate(m, asFloat(incident(0.5)), dir(-0.5, 1.0), {}).f[0], 0.0);
    }
}

// Specular samples: the mirror direction, weight F(cos_o) specular / P(specular), with the lobe
// chosen with the fixed probability Fdr_ext s / (Fdr_ext s + (1 - Fdr_ext) d); every weight finite.
TEST(PlasticLobe, SpecularWeightAndLobeChoice) {
  const Rgb R = {0.5, 0.5, 0.5};
  const double spec = 0.9;
  int caseIndex = 0;
  for (double eta : kPlasticEtas)
    for (double co : kCosines) {
      SCOPED_TRACE("eta " + std::to_string(eta) + ", cos_o " + std::to_string(co));
      const r::Material m = plastic(eta, R, spec, false);
      const double e = double(float(eta)), fe = fdr(e);
      const double pSpec = fe * double(float(spec)) / (fe * double(float(spec)) + (1 - fe) * 0.5);
      const Vec3 wo = asFloat(incident(co));
      const double F = fresnelDielectric(wo.z, 1 / e);
      // The material's choice is the formula's; in float the fit cancels near eta = 1 (Fdr_ext = 2e-4
      // from terms of size 7): relative error 1e-6 / Fdr_ext.
      const double select = m.select[r::BsdfLobes::indexOf<r::PlasticSpecular>()];
      EXPECT_NEAR(select, pSpec, pSpec * (1e-5 + 1e-6 / fe));
      const auto samples = drawMany(m, wo, {}, 20000, 5000, 0x91a5ull + uint64_t(caseIndex++));
      int64_t specular = 0, bad = 0;
      for (const LobeDraw& d : samples) {
        for (int c = 0; c < 3; ++c)
          if (!std::isfinite(d.weight[c]) || d.weight[c] < 0) ++bad;
        if (d.kind != LobeDraw::Reflect) continue;
        ++specular;
        // F's float rounding: its amplitude sqrt(F) carries an absolute error ~1e-7.
        const double want = F * double(float(spec)) / select;
        if (std::fabs(d.weight[0] - want) > (1e-5 + 2e-7 / std::sqrt(F)) * want + 1e-7 || std::fabs(d.wiLocal.x + wo.x) > 2e-6 || std::fabs(d.wiLocal.z - wo.z) > 2e-6)
          if (bad++ == 0) ADD_FAILURE() << "specular weight " << d.weight[0] << ", expected " << want;
      }
      EXPECT_EQ(bad, 0);
      const double n = double(samples.size()), se = std::sqrt(pSpec * (1 - pSpec) / n);
      EXPECT_NEAR(double(specular) / n, select, zCount() * se + 1e-9);
    }
}

// A plastic keeps at most what it receives at every eta and angle (4 standard errors: p = 6e-5
// each), nearly index-matched (eta 1.0001) it is its base alone: albedo R (the fits' Fdr_int is
// 0.002 there), and at grazing incidence the coating reflects everything.
TEST(PlasticLobe, HardCasesAlbedo) {
  for (double eta : {1.0001, 2.0})
    for (double co : kCosines) {
      SCOPED_TRACE("eta " + std::to_string(eta) + ", cos_o " + std::to_string(co));
      const r::Material m = plastic(eta, {0.5, 0.5, 0.5}, 1, false);
      const auto samples = drawMany(m, asFloat(incident(co)), {}, 100000, 5000, 0x7a1bull + uint64_t(co * 1e3 + eta));
      double sum = 0, sum2 = 0;
      for (const LobeDraw& d : samples) sum += d.weight[1], sum2 += d.weight[1] * d.weight[1];
      const double n = double(samples.size()), mean = sum / n, se = std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n);
      EXPECT_LE(mean, 1 + 4 * se + 1e-6);
      if (eta < 1.001 && co > 0.1) {
        EXPECT_NEAR(mean, 0.5, 0.01 + 4 * se) << "albedo " << mean;
      }
      // Grazing, the coating reflects everything (F = 1); at eta 2 its lobe is chosen 28% of the time.
      if (co < 1e-3 && eta > 1.5) {
        EXPECT_NEAR(mean, 1.0, 4 * se + 1e-4) << "albedo " << mean;
      }
    }
}

// Beyond eta 2 Mitsuba's Fdr fits break (at 40 Fdr_int = 3.2: a negative diffuse term): refused.
TEST(PlasticLobe, IndexOutsideTheFitsIsRefused) {
  const r::Material m = plastic(40.0, {0.5, 0.5, 0.5}, 1, false);
  std::string msg;
  sph::render::readers::checkMaterial(m, [&](std::string_view key, const std::string& what) {
    if (msg.empty()) msg = std::string(key) + ": " + what;
  });
  EXPECT_NE(msg.find("plastic.ior: plastic index of refraction 40 is out of range [0.5, 2]"), std::string::npos) << msg;
}

// The sheet: reflected with probability R' = 2R / (1 + R), else straight through (wi = -wo); the
// weights are the tints; the same from either side.
TEST(ThinDielectricLobe, ReflectsTwoROverOnePlusR) {
  const r::V3 reflT{0.9f, 0.8f, 0.7f}, transT{0.6f, 0.5f, 0.4f};
  int caseIndex = 0;
  for (double eta : kEtas)
    for (double co : kCosines)
      for (bool back : {false, true}) {
        SCOPED_TRACE("eta " + std::to_string(eta) + ", cos_o " + std::to_string(co) + (back ? ", back" : ", front"));
        r::Material m;
        m.set("thindielectric.ior", float(eta));
        m.set("thindielectric.reflectance", reflT), m.set("thindielectric.transmittance", transT);
        m.finalize();
        DrawSettings ds;
        ds.front = !back;
        const Vec3 wo = asFloat(incident(co));
        const double R = fresnelDielectric(wo.z, 1 / double(float(eta))), Rs = 2 * R / (1 + R);
        const auto samples = drawMany(m, wo, ds, 20000, 5000, 0x7d1eull + uint64_t(caseIndex++));
        int64_t reflected = 0, bad = 0;
        for (const LobeDraw& d : samples) {
          const bool refl = d.kind == LobeDraw::Reflect;
          if (!refl && d.kind != LobeDraw::Refract) {
            if (bad++ == 0) ADD_FAILURE() << "a sample neither reflected nor transmitted";
            continue;
          }
          reflected += refl;
          const Vec3 want = refl ? Vec3{-wo.x, -wo.y, wo.z} : Vec3{-wo.x, -wo.y, -wo.z};
          const r::V3 tint = refl ? reflT : transT;
          if (std::fabs(d.wiLocal.x - want.x) > 2e-6 || std::fabs(d.wiLocal.z - want.z) > 2e-6 ||
              std::fabs(d.weight[2] - double(tint.z)) > 1e-6)
            if (bad++ == 0) ADD_FAILURE() << (refl ? "reflected" : "transmitted") << " weight " << d.weight[2];
          if (std::fabs(d.fresnel - Rs) > 2e-5 * Rs + 1e-7 && bad++ == 0) ADD_FAILURE() << "R' " << d.fresnel << ", expected " << Rs;
        }
        EXPECT_EQ(bad, 0);
        const double n = double(samples.size()), se = std::sqrt(Rs * (1 - Rs) / n);
        EXPECT_NEAR(double(reflected) / n, Rs, zCount() * se + 1e-9);
      }
}

}  // namespace
}  // namespace sph::test::verification
