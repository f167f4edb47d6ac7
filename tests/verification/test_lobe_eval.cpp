// Evaluation of the non-delta lobes: f(wo, wi) as the renderer evaluates it for next-event
// estimation towards a point light at direction wi (contribution = f Le |cos_i| / pdf_light,
// pdf_light = 1 for the only light, Le = I / d^2), compared with the lobe formulas; reciprocity
// f(wo, wi) = f(wi, wo) by swapping camera and light (the BRDFs and the Lambertian BTDF are
// symmetric); finiteness of f, pdf and weights at and beyond grazing incidence.
// Tolerance: 1e-4 relative (float evaluation; the contribution is printed with 9 digits).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "lobe_harness.h"

namespace {
using namespace sph::lobe;
constexpr double kPi = 3.14159265358979323846;
const double kCos[] = {1.0, 0.7, 0.3, 1e-4};
const double kPhi[] = {0.0, 0.5 * kPi, kPi};
constexpr double kLightDistance = 2, kIntensity = 3;

Vec3 dirLocal(double c, double phi) {
  const double s = std::sqrt(std::max(0.0, 1 - c * c));
  return {s * std::cos(phi), s * std::sin(phi), c};
}

struct Material {
  std::string name;
  sph::render::Material m;
  // Reference f (one channel, the first) for local wo (upper side) and wi.
  std::function<double(const Vec3&, const Vec3&)> f;
  bool transmits = false;
};

std::vector<Material> materials() {
  std::vector<Material> out;
  {
    Material a{"lambert", {}, [](const Vec3&, const Vec3& wi) { return wi.z > 0 ? 0.8 / kPi : 0.0; }};
    a.m.diffuse = {0.8f, 0.6f, 0.3f};
    out.push_back(a);
  }
  {
    Material a{"reflect+transmit", {}, [](const Vec3&, const Vec3& wi) { return (wi.z > 0 ? 0.3 : 0.6) / kPi; }, true};
    a.m.diffuse = {0.3f, 0.2f, 0.1f};
    a.m.translucent = {0.6f, 0.5f, 0.4f};
    out.push_back(a);
  }
  for (double alpha : {0.05, 0.3, 1.0}) {
    Material a{"ggx" + std::to_string(alpha), {}, [alpha](const Vec3& wo, const Vec3& wi) { return 0.9 * ggxF(wo, wi, alpha); }};
    a.m.glossy = {0.9f, 0.7f, 0.5f};
    a.m.alpha = float(alpha);
    out.push_back(a);
  }
  return out;
}

// f(wo, wi) (first channel) from the NEE contribution of one render; NaN if NEE did not
// contribute (e.g. the renderer found f = 0).
double renderedF(const Material& mat, const Vec3& wo, const Vec3& wi, bool* finite) {
  LobeSetup s;
  s.material = mat.m;
  s.view = wo;
  const Vec3 q = kLightDistance * wi;  // local = world on the front side
  s.pointLights.push_back({{float(q.x), float(q.y), float(q.z)}, sph::render::V3(float(kIntensity))});
  auto scene = makeScene(s);
  TraceSettings ts;
  ts.integrator = "mis";
  const auto samples = traceOnce(*scene, ts, 1, 5);
  const auto& t = samples[0];
  *finite = t.finiteL;
  if (!t.nee) return std::nan("");
  const auto lp = scene->pointLights[0].position;
  const Vec3 d = Vec3{lp.x, lp.y, lp.z} - t.p0;
  const double d2 = dot(d, d), cosI = std::fabs(d.z) / std::sqrt(d2);
  *finite = *finite && std::isfinite(t.neeContribution[0]);
  return t.neeContribution[0] * d2 / (kIntensity * cosI * t.neePdfL);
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
            bool finite = true;
            const double f = renderedF(mat, wo, wi, &finite);
            EXPECT_TRUE(finite);
            if (ref == 0) {
              EXPECT_TRUE(std::isnan(f) || f == 0) << f;
              continue;
            }
            ASSERT_TRUE(std::isfinite(f)) << "no NEE contribution where f = " << ref;
            EXPECT_NEAR(f, ref, 1e-4 * ref);
            // Reciprocity: swap the viewer and the light. For transmission the viewer moves to
            // the back side (its local frame flips, so the light is again on the other side).
            bool finite2 = true;
            double f2;
            if (!below) {
              f2 = renderedF(mat, wi, wo, &finite2);
            } else {
              // Viewer at wi (below): in the back side's local frame it is (wi.x, -wi.y, -wi.z);
              // the light at wo is then below that frame.
              LobeSetup s;
              s.material = mat.m;
              s.back = true;
              s.view = {wi.x, -wi.y, -wi.z};
              const Vec3 q = kLightDistance * wo;  // world
              s.pointLights.push_back({{float(q.x), float(q.y), float(q.z)}, sph::render::V3(float(kIntensity))});
              auto scene = makeScene(s);
              TraceSettings ts;
              ts.integrator = "mis";
              const auto t = traceOnce(*scene, ts, 1, 5)[0];
              ASSERT_TRUE(t.nee);
              const Vec3 d = q - t.p0;
              const double d2 = dot(d, d);
              f2 = t.neeContribution[0] * d2 / (kIntensity * (std::fabs(d.z) / std::sqrt(d2)) * t.neePdfL);
              finite2 = t.finiteL;
            }
            EXPECT_TRUE(finite2);
            EXPECT_NEAR(f2, f, 1e-4 * std::fabs(f)) << "f(wo, wi) != f(wi, wo)";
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
    LobeSetup s;
    s.material = mat.m;
    s.cosTheta = 1e-6;
    s.pointLights.push_back({{float(kLightDistance), 0.f, float(kLightDistance * 1e-6)}, sph::render::V3(1.f)});
    auto scene = makeScene(s);
    TraceSettings ts;
    ts.integrator = "mis";
    ts.method = "quad-sep";
    const auto samples = traceMany(*scene, ts, 20000, 2000, 77);
    int64_t bad = 0, sampled = 0;
    for (const auto& t : samples) {
      if (!t.finiteL) ++bad;
      if (t.nee && !std::isfinite(t.neeContribution[0] + t.neeContribution[1] + t.neeContribution[2])) ++bad;
      if (t.kind == TracedSample::Diffuse || t.kind == TracedSample::Glossy) {
        ++sampled;
        if (!(std::isfinite(t.pdf) && t.pdf > 0)) ++bad;
        for (double w : t.weight)
          if (!(std::isfinite(w) && w >= 0)) ++bad;
      }
    }
    EXPECT_EQ(bad, 0);
    EXPECT_GT(sampled, 0);
  }
}

}  // namespace
