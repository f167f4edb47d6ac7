// Evaluation of the non-delta lobes: f(wo, wi) and the pdf as the renderer's Bsdf evaluates them
// for next-event estimation (renderer/bsdf.h, called directly), compared with the lobe formulas
// and the sampling densities; reciprocity f(wo, wi) = f(wi, wo) (the BRDFs and the Lambertian
// BTDF are symmetric); finiteness of f, pdf and weights at and beyond grazing incidence.
// Tolerance: 1e-4 relative (float evaluation).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "tests/verification/lobe_driver.h"
#include "samplers/registry.h"
#include "tests/support/support.h"

namespace sph::test::verification {
namespace {
using sph::test::support::kPi;
const double kCos[] = {1.0, 0.7, 0.3, 1e-4};
const double kPhi[] = {0.0, 0.5 * kPi, kPi};

Vec3 dirLocal(double c, double phi) {
  const double s = std::sqrt(std::max(0.0, 1 - c * c));
  return {s * std::cos(phi), s * std::sin(phi), c};
}

struct Material {
  std::string name;
  sph::render::Material m;
  // Reference f (one channel, the first) and sampling pdf for local wo (upper side) and wi.
  std::function<double(const Vec3&, const Vec3&)> f;
  bool transmits = false;
  std::function<double(const Vec3&, const Vec3&)> pdf;
};

std::vector<Material> materials() {
  std::vector<Material> out;
  {
    // The default direction sampler, cosine: pdf = cos / pi (hemisphere), |cos| / (2 pi) (sphere).
    Material a{"lambert", {}, [](const Vec3&, const Vec3& wi) { return wi.z > 0 ? 0.8 / kPi : 0.0; }, false,
               [](const Vec3&, const Vec3& wi) { return std::max(0.0, wi.z) / kPi; }};
    a.m.set("diffuse", sph::render::V3{0.8f, 0.6f, 0.3f});
    out.push_back(a);
  }
  {
    Material a{"reflect+transmit", {}, [](const Vec3&, const Vec3& wi) { return (wi.z > 0 ? 0.3 : 0.6) / kPi; }, true,
               [](const Vec3&, const Vec3& wi) { return std::fabs(wi.z) / (2 * kPi); }};
    a.m.set("diffuse", sph::render::V3{0.3f, 0.2f, 0.1f});
    a.m.set("translucent", sph::render::V3{0.6f, 0.5f, 0.4f});
    out.push_back(a);
  }
  for (double alpha : {0.05, 0.3, 1.0}) {
    Material a{"ggx" + std::to_string(alpha), {}, [alpha](const Vec3& wo, const Vec3& wi) { return 0.9 * ggxF(wo, wi, alpha); },
               false, [alpha](const Vec3& wo, const Vec3& wi) { return ggxPdf(wo, wi, alpha); }};
    a.m.set("glossy", sph::render::V3{0.9f, 0.7f, 0.5f});
    a.m.set("roughness", float(alpha));
    out.push_back(a);
  }
  return out;
}

// f(wo, wi) (first channel) and the Bsdf's pdf as next-event estimation evaluates them.
Evaluation evaluated(const Material& mat, const Vec3& wo, const Vec3& wi, bool front = true) {
  DrawSettings ds;
  ds.front = front;
  return evaluate(mat.m, wo, wi, ds);
}
bool finite(const Evaluation& e) {
  return std::isfinite(e.f[0]) && std::isfinite(e.f[1]) && std::isfinite(e.f[2]) && std::isfinite(e.pdf);
}

TEST(LobeEvaluation, FMatchesFormulaAndIsReciprocal) {
  int checked = 0;
  for (const auto& mat : materials()) {
    for (double co : kCos)
      for (double ci : kCos)
        for (double phi : kPhi)
          for (bool below : {false, true}) {
            if (below && !mat.transmits) continue;
            SCOPED_TRACE(mat.name + ": cos_o " + std::to_string(co) + ", cos_i " + std::to_string(ci) + ", phi_i " +
                         std::to_string(phi) + (below ? ", transmission" : ""));
            const Vec3 wo = dirLocal(co, 0);
            Vec3 wi = dirLocal(ci, phi);
            if (below) wi.z = -wi.z;
            const double ref = mat.f(wo, wi);
            const Evaluation e = evaluated(mat, wo, wi);
            const double f = e.f[0];
            EXPECT_TRUE(finite(e));
            if (ref == 0) {
              EXPECT_EQ(f, 0);
              continue;
            }
            EXPECT_NEAR(f, ref, 1e-4 * ref);
            // The MIS weight's pdf is the density the lobe samples with.
            const double pdfRef = mat.pdf(wo, wi);
            EXPECT_NEAR(e.pdf, pdfRef, 1e-4 * pdfRef + 1e-7);
            // Reciprocity: swap the viewer and the light. For transmission the viewer moves to
            // the back side: its local frame is (x, -y, -z) of the front's, so the light at wo is
            // below it.
            const Evaluation back = below ? evaluated(mat, {wi.x, -wi.y, -wi.z}, {wo.x, -wo.y, -wo.z}, false)
                                          : evaluated(mat, wi, wo);
            EXPECT_TRUE(finite(back));
            EXPECT_NEAR(back.f[0], f, 1e-4 * std::fabs(f)) << "f(wo, wi) != f(wi, wo)";
            ++checked;
          }
  }
  // Every non-zero pair was checked (diffuse 2 x 48, R+T 48 more, GGX 3 x 48).
  EXPECT_EQ(checked, 48 * 6);
}

// Beyond the angles of the chi-square tests: incidence at cos 1e-6 and light at cos 1e-6. Every
// sampled pdf and weight and every evaluated f must be finite (no NaN, no Inf) and the radiance
// of every sample finite.
TEST(LobeEvaluation, FinitePdfFAndWeightsAtExtremeGrazing) {
  for (const auto& mat : materials()) {
    SCOPED_TRACE(mat.name);
    DrawSettings ds;
    ds.method = "quad-sep";
    const Vec3 wo = asFloat(incident(1e-6));
    const auto samples = drawMany(mat.m, wo, ds, 20000, 2000, 77);
    int64_t bad = 0, sampled = 0;
    for (const auto& t : samples) {
      if (t.kind == LobeDraw::Diffuse || t.kind == LobeDraw::Glossy) {
        ++sampled;
        if (!(std::isfinite(t.pdf) && t.pdf > 0)) ++bad;
        for (double w : t.weight)
          if (!(std::isfinite(w) && w >= 0)) ++bad;
      }
    }
    EXPECT_EQ(bad, 0);
    EXPECT_GT(sampled, 0);
    // A light at cos 1e-6 on either side of the viewer's azimuth.
    for (double phi : {0.0, kPi}) {
      const Evaluation e = evaluate(mat.m, wo, asFloat(dirLocal(1e-6, phi)), ds);
      EXPECT_TRUE(finite(e)) << "phi " << phi;
    }
  }
}

}  // namespace
}  // namespace sph::test::verification
