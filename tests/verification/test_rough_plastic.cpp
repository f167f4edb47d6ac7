// Mitsuba 3's roughplastic (renderer/lobes/rough_plastic.h) against independent references in
// double precision. The interface tables are recomputed here over the outgoing directions (the
// library integrates over the visible normals): with Walter, Marschner, Li, Torrance 2007
// ("Microfacet Models for Refraction through Rough Surfaces"), eqs. 14-21, for light arriving
// from the side of index 1 at wi,
//   R(wi) = int_{o.z > 0} F(i.h) D(h) G1(i) G1(o) / (4 cos_i) do,        h = normalize(i + o)
//   T(wi) = int_{o.z < 0} |i.h| |o.h| eta^2 (1 - F(i.h)) D(h) G1(i) G1(o) / (cos_i (i.h + eta o.h)^2) do,
//           h = -normalize(i + eta o) turned to z > 0,
// by composite Gauss-Legendre in (cos theta_o, phi). The typed suite (test_lobe_family.cpp)
// covers both lobes' sampling, pdf, reciprocity and furnace; here: the tables, f of either lobe,
// the white furnace value, and the per-material parameters' refusals.
//
// Tolerances: the table checks 3e-4 (the direction quadrature of 16 panels is 5e-4 off at grazing
// GGX nodes, of 48 panels within 3e-4 everywhere; the tables' own quadrature agrees with one of
// twice its order to 1e-5); the albedo 1e-3 (16 panels); f 2e-5 relative (float arithmetic).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "renderer/readers/material_rules.h"
#include "renderer/textures/constant.h"
#include "tests/common/chi2.h"
#include "tests/quadrature/gauss_legendre.h"
#include "tests/verification/lobe_driver.h"

namespace sph::test::verification {
namespace {
namespace r = sph::render;
constexpr double kPi = std::numbers::pi;

struct Mf {
  bool ggx;
  double alpha;
  double D(const Vec3& h) const {
    if (h.z <= 0) return 0;
    const double c2 = h.z * h.z, t2 = (1 - c2) / c2, a2 = alpha * alpha;
    if (ggx) return 1 / (kPi * a2 * c2 * c2 * (1 + t2 / a2) * (1 + t2 / a2));
    return std::exp(-t2 / a2) / (kPi * a2 * c2 * c2);
  }
  // Smith G1 (GGX exact; Beckmann by Walter et al.'s rational fit, eq. 27, as Mitsuba 3).
  double G1(const Vec3& w) const {
    const double c = std::fabs(w.z), s = std::sqrt(std::max(0.0, 1 - c * c));
    if (s == 0) return 1;
    const double t = s / c;
    if (ggx) return 2 / (1 + std::sqrt(1 + alpha * alpha * t * t));
    const double a = 1 / (alpha * t);
    return a >= 1.6 ? 1 : (3.535 * a + 2.181 * a * a) / (1 + 2.276 * a + 2.577 * a * a);
  }
};

// Fresnel reflectance from the side of index 1 at cosine c > 0, eta the other side's index.
double fresnelIn(double c, double eta) { return fresnelDielectric(c, 1 / eta); }

// int over the hemisphere z > 0 (lower: z < 0) of f, composite Gauss-Legendre in (s, phi) with
// theta = (pi / 2) s^2 (fine near the pole, where the lobes of normal incidence are), f symmetric
// in phi -> -phi.
double hemisphere(const std::function<double(const Vec3&)>& f, bool lower, int panels, int order = 16) {
  std::vector<double> x, w;
  sph::test::quadrature::gaussLegendre(order, x, w);
  double sum = 0;
  for (int pc = 0; pc < panels; ++pc)
    for (int i = 0; i < order; ++i) {
      const double t = (pc + 0.5 * (x[size_t(i)] + 1)) / panels, theta = 0.5 * kPi * t * t;
      const double c = std::cos(theta), s = std::sin(theta);
      const double wc = 0.5 * w[size_t(i)] / panels * s * kPi * t;  // d omega = sin theta dtheta dphi
      for (int pp = 0; pp < panels; ++pp)
        for (int j = 0; j < order; ++j) {
          const double phi = kPi * (pp + 0.5 * (x[size_t(j)] + 1)) / panels, wp = 0.5 * kPi * w[size_t(j)] / panels;
          sum += wc * wp * f({s * std::cos(phi), s * std::sin(phi), lower ? -c : c});
        }
    }
  return 2 * sum;
}

double reflectanceByDirections(const Mf& mf, double cosI, double eta, int panels = 16) {
  const Vec3 i = incident(cosI);
  return hemisphere([&](const Vec3& o) {
    const Vec3 h = normalize(i + o);
    return fresnelIn(dot(i, h), eta) * mf.D(h) * mf.G1(i) * mf.G1(o) / (4 * cosI);
  }, false, panels);
}

double transmittanceByDirections(const Mf& mf, double cosI, double eta, int panels = 16) {
  const Vec3 i = incident(cosI);
  return hemisphere([&](const Vec3& o) {
    Vec3 h = normalize(i + eta * o);
    if (h.z < 0) h = -1.0 * h;
    const double ih = dot(i, h), oh = dot(o, h);
    if (ih <= 0 || oh >= 0) return 0.0;  // the facet must face i and pass o to the other side
    const double den = ih + eta * oh;
    return ih * -oh * eta * eta * (1 - fresnelIn(ih, eta)) * mf.D(h) * mf.G1(i) * mf.G1(o) / (cosI * den * den);
  }, true, panels);
}

double node(int k) { return std::max(1e-6, k / 63.0); }

struct Case {
  bool ggx;
  double alpha, eta;
};
const Case kCases[] = {{false, 0.1, 1.49}, {true, 0.1, 1.49}, {false, 0.5, 1.49}, {true, 0.3, 2.5}};

std::string name(const Case& c) {
  return std::string(c.ggx ? "ggx" : "beckmann") + " alpha " + std::to_string(c.alpha) + " eta " + std::to_string(c.eta);
}

TEST(RoughPlasticTables, TransmittanceMatchesTheDirectionIntegral) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(name(c));
    const auto& t = r::roughInterfaceTables(c.ggx, float(c.alpha), float(c.eta));
    const Mf mf{c.ggx, double(float(c.alpha))};
    for (int k : {63, 50, 32, 16, 8, 4}) {
      const double want = transmittanceByDirections(mf, node(k), double(float(c.eta)), 48);
      EXPECT_NEAR(t.transmittance[size_t(k)], want, 3e-4) << "node " << k;
    }
  }
}

// Rint is Mitsuba's 2 mean_k R(mu_k, 1 / eta) mu_k over the 64 nodes (light inside the coating,
// with total internal reflection); the exact integral 2 int R mu dmu lies above it.
TEST(RoughPlasticTables, InternalReflectanceIsMitsubasNodeMean) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(name(c));
    const auto& t = r::roughInterfaceTables(c.ggx, float(c.alpha), float(c.eta));
    const Mf mf{c.ggx, double(float(c.alpha))};
    double mean = 0;
    for (int k = 0; k < 64; ++k) mean += reflectanceByDirections(mf, node(k), 1 / double(float(c.eta))) * node(k);
    mean = 2 * mean / 64;
    EXPECT_NEAR(t.internalReflectance, mean, 3e-4);
  }
}

r::Material roughPlastic(const Case& c, const Rgb& diffuse, double specular, bool nonlinear = false) {
  r::Material m;
  m.set("roughplastic.diffuse", r::V3{float(diffuse[0]), float(diffuse[1]), float(diffuse[2])});
  m.set("roughplastic.specular", r::V3(float(specular)));
  m.set("roughplastic.alpha", float(c.alpha));
  m.set("roughplastic.ior", float(c.eta));
  m.set("roughplastic.ggx", c.ggx ? 1.0f : 0.0f);
  m.set("roughplastic.nonlinear", nonlinear ? 1.0f : 0.0f);
  m.finalize();
  return m;
}

Vec3 dir(double c, double phi) {
  const double s = std::sqrt(std::max(0.0, 1 - c * c));
  return asFloat({s * std::cos(phi), s * std::sin(phi), c});
}

// f of each lobe alone is Mitsuba's formula on the material's own tables (checked above).
TEST(RoughPlasticLobe, SpecularAndDiffuseAreMitsubasFormulas) {
  const Rgb R = {0.8, 0.4, 0.1};
  for (const Case& c : kCases) {
    SCOPED_TRACE(name(c));
    const r::Material spec = roughPlastic(c, {0, 0, 0}, 0.7);
    ASSERT_EQ(spec.lobeSet, r::kLobeBit<r::RoughPlasticSpecular>);
    const Mf mf{c.ggx, double(float(c.alpha))};
    const double eta = double(float(c.eta));
    for (bool nonlinear : {false, true}) {
      const r::Material diff = roughPlastic(c, R, 0, nonlinear);
      ASSERT_EQ(diff.lobeSet, r::kLobeBit<r::RoughPlasticDiffuse>);
      const auto& t = *diff.paramsOf<r::RoughPlasticDiffuse>().tables;
      for (double co : {0.95, 0.5, 0.05})
        for (double ci : {0.9, 0.3, 0.02}) {
          const Vec3 wo = asFloat(incident(co)), wi = dir(ci, 2.6);
          const Vec3 h = normalize(wo + wi);
          const double fs = double(0.7f) * fresnelIn(dot(wo, h), eta) * mf.D(h) * mf.G1(wo) * mf.G1(wi) / (4 * wo.z * wi.z);
          // Below 1e-20 / cos_h the float Beckmann D is 0 (Mitsuba's guard against denormals).
          EXPECT_NEAR(evaluate(spec, wo, wi, {}).f[1], fs, 2e-5 * fs + 1e-12) << co << " " << ci;
          const double to = t.transmittanceAt(float(wo.z)), ti = t.transmittanceAt(float(wi.z));
          const Evaluation ev = evaluate(diff, wo, wi, {});
          for (int ch = 0; ch < 3; ++ch) {
            const double rc = double(float(R[ch]));
            const double want = rc / (1 - (nonlinear ? rc : 1.0) * t.internalReflectance) * to * ti / (eta * eta * kPi);
            EXPECT_NEAR(ev.f[ch], want, 2e-5 * want) << co << " " << ci;
          }
        }
    }
  }
}

// The albedo of a white rough plastic (both reflectances 1), by integrating the renderer's f cos
// over the hemisphere, is the reference's R(cos_o) + T(cos_o) int T(mu) 2 mu dmu / (eta^2 (1 - Rint))
// with T the linear interpolant of the reference's node values, as the lobe interpolates; <= 1.
TEST(RoughPlasticLobe, WhiteFurnaceMatchesTheDirectionIntegrals) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(name(c));
    const Mf mf{c.ggx, double(float(c.alpha))};
    const double eta = double(float(c.eta));
    std::vector<double> T(64);
    double rint = 0;
    for (int k = 0; k < 64; ++k) {
      T[size_t(k)] = transmittanceByDirections(mf, node(k), eta);
      rint += 2.0 / 64 * reflectanceByDirections(mf, node(k), 1 / eta) * node(k);
    }
    // int_0^1 lerp(T) 2 mu dmu, exactly per segment [a, b]: the linear T times 2 mu.
    double hemi = 0;
    for (int k = 0; k < 63; ++k) {
      const double a = k / 63.0, b = (k + 1) / 63.0, ta = T[size_t(k)], tb = T[size_t(k) + 1];
      const double slope = (tb - ta) / (b - a);
      auto prim = [&](double x) { return (ta - slope * a) * x * x + slope * 2 * x * x * x / 3; };
      hemi += prim(b) - prim(a);
    }
    const r::Material m = roughPlastic(c, {1, 1, 1}, 1);
    for (double co : {0.9, 0.5, 0.1}) {
      const Vec3 wo = asFloat(incident(co));
      const double x = co * 63;
      const int k = std::min(int(x), 62);
      const double to = T[size_t(k)] + (x - k) * (T[size_t(k) + 1] - T[size_t(k)]);
      const double want = reflectanceByDirections(mf, co, eta) + to * hemi / (eta * eta * (1 - rint));
      const double got = sph::test::common::integrate([&](const Vec3& w) { return w.z > 0 ? evaluate(m, wo, w, {}).f[1] * w.z : 0.0; },
                                              sph::test::common::Region::Hemisphere, 1e-6);
      EXPECT_NEAR(got, want, 1e-3) << "cos_o " << co;
      EXPECT_LE(got, 1 + 1e-4) << "cos_o " << co;
    }
  }
}

// The typed suite samples the default (Beckmann) material; GGX, both lobes together: the sampled
// directions follow the material's pdf (chi-square, alpha = 0.01 over the angles, fixed seeds).
TEST(RoughPlasticLobe, GgxPairSamplesFollowPdf) {
  const r::Material m = roughPlastic({true, 0.3, 1.7}, {0.6, 0.5, 0.4}, 1);
  ASSERT_EQ(m.lobeSet, r::kLobeBit<r::RoughPlasticSpecular> | r::kLobeBit<r::RoughPlasticDiffuse>);
  const double angles[] = {0.9, 0.3};
  for (double c : angles) {
    SCOPED_TRACE("cos(theta_o) = " + std::to_string(c));
    const Vec3 wo = asFloat(incident(c));
    constexpr int64_t kN = 400000;
    const auto samples = drawMany(m, wo, {}, kN, 256, 0x9f1aull + uint64_t(c * 1000));
    sph::test::common::Options o;
    o.region = sph::test::common::Region::Sphere;
    o.samples = kN;
    o.alpha = 0.01, o.numTests = int(std::size(angles));
    o.allowFailures = true;  // reflections below the horizon
    o.pdfTolerance = 1e-3;   // the sample's own half vector vs normalize(wo + wi)
    const sph::test::common::Result res = sph::test::common::test(
        [&](int64_t i) {
          const LobeDraw& d = samples[size_t(i)];
          sph::test::common::Sample s;
          s.valid = d.kind != LobeDraw::None;
          s.w = d.wiLocal, s.pdf = d.pdf;
          return s;
        },
        [&](const Vec3& w) { return evaluate(m, wo, w, {}).pdf; }, o);
    EXPECT_TRUE(res.passed) << res.message;
  }
}

// alpha, ior and the distribution make the tables: a texture on them is refused by name; an
// index below 1 is outside the range.
TEST(RoughPlasticLobe, PerMaterialParametersRefuseTextures) {
  auto firstFailure = [](const r::Material& m) {
    std::string msg;
    sph::render::readers::checkMaterial(m, [&](std::string_view key, const std::string& what) {
      if (msg.empty()) msg = std::string(key) + ": " + what;
    });
    return msg;
  };
  r::Material m = roughPlastic(kCases[0], {0.5, 0.5, 0.5}, 1);
  ASSERT_TRUE(m.bind("roughplastic.alpha", std::make_shared<sph::render::tex::ConstantTexture<float>>(0.2f)));
  m.finalize();
  EXPECT_NE(firstFailure(m).find("roughplastic.alpha: rough plastic alpha is one value per material"), std::string::npos)
      << firstFailure(m);
  r::Material d = roughPlastic(kCases[0], {0.5, 0.5, 0.5}, 1);
  ASSERT_TRUE(d.bind("roughplastic.diffuse", std::make_shared<sph::render::tex::ConstantTexture<r::V3>>(r::V3(0.3f))));
  d.finalize();
  EXPECT_EQ(firstFailure(d), "");
  const r::Material low = roughPlastic({false, 0.1, 0.8}, {0.5, 0.5, 0.5}, 1);
  EXPECT_NE(firstFailure(low).find("rough plastic index of refraction 0.8 is out of range [1, 10]"), std::string::npos)
      << firstFailure(low);
}

}  // namespace
}  // namespace sph::test::verification
