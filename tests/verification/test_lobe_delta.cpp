// Delta lobes (mirror, smooth dielectric): a chi-square test does not apply, so every sample's
// direction and weight are checked exactly — reflection law, Snell's law, the Fresnel value and
// the probability of reflecting, the radiance scaling (eta_i/eta_t)^2 * tint on refraction, total
// internal reflection beyond the critical angle — and energy: the mirror returns rho, the
// dielectric loses nothing (every sample reflects or refracts, R + T = 1).
//
// The lobes (renderer/bsdf.h) are sampled directly. Tolerances are those of float arithmetic:
// directions 2e-6 per component, weights 1e-6 relative, F 2e-5 relative. The reflect fraction is
// a binomial z-test at alpha = 0.01, Sidak-corrected over the kDielectricCases cases.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/common/chi2.h"
#include "tests/verification/lobe_driver.h"

namespace sph::test::verification {
namespace {

const double kAngles[] = {1.0, 0.7, 0.3, 1e-4};
constexpr double kIor = 1.5;
const Rgb kTint = {0.95, 0.9, 0.85};
constexpr double kWeightTol = 1e-6, kDirTol = 2e-6;

bool near3(const Vec3& a, const Vec3& b, double tol) {
  return std::fabs(a.x - b.x) <= tol && std::fabs(a.y - b.y) <= tol && std::fabs(a.z - b.z) <= tol;
}
std::string str(const Vec3& v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, "(%.9g, %.9g, %.9g)", v.x, v.y, v.z);
  return buf;
}

TEST(MirrorLobe, ReflectionLawAndWeightRhoAtEveryAngle) {
  const Rgb rho = {0.9, 0.8, 0.7};
  for (bool back : {false, true}) {
    for (double cosTheta : kAngles) {
      SCOPED_TRACE("cos(theta) = " + std::to_string(cosTheta) + (back ? ", back face" : ", front face"));
      sph::render::Material mat;
      mat.set("mirror", sph::render::V3{0.9f, 0.8f, 0.7f});
      DrawSettings ds;
      ds.front = !back;
      const Vec3 wo = asFloat(incident(cosTheta));
      const Vec3 expected = {-wo.x, -wo.y, wo.z};
      const auto samples = drawMany(mat, wo, ds, 256, 256, 3);
      int64_t bad = 0;
      for (const auto& t : samples) {
        ASSERT_EQ(t.kind, LobeDraw::Mirror);
        const Vec3 wi = t.wiLocal;
        if (!near3(wi, expected, kDirTol)) {
          if (bad++ == 0) ADD_FAILURE() << "reflected " << str(wi) << ", expected " << str(expected);
        }
        // Energy: the weight is rho (no Fresnel, one lobe), so the albedo is rho exactly.
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(t.weight[c], rho[c], kWeightTol * rho[c]);
      }
      EXPECT_EQ(bad, 0);
    }
  }
}

struct DielectricCase {
  double cosTheta;
  bool back;  // leaving the dielectric (eta_i = ior) rather than entering it
};
// Entering at every angle; leaving at normal incidence, below the critical angle
// (cos_c = sqrt(1 - 1/ior^2) = 0.745) and beyond it (TIR) at 0.7, 0.3 and grazing.
const DielectricCase kDielectricCases[] = {{1, false}, {0.7, false}, {0.3, false}, {1e-4, false}, {1, true},
                                           {0.8, true}, {0.7, true}, {0.3, true}, {1e-4, true}};
constexpr int kNumDielectricCases = int(std::size(kDielectricCases));

// What one dielectric case measured.
struct DielectricResult {
  double fresnel = -1;  // the lobe's F (the same for every sample)
  int64_t reflect = 0, refract = 0, n = 0;
  Vec3 refracted{};  // last refracted direction (local)
  Rgb refractWeight{};  // its weight
};

DielectricResult runDielectric(double cosTheta, bool back, uint64_t seed) {
  DielectricResult res;
  sph::render::Material mat;
  mat.set("ior", float(kIor));
  mat.set("tint", sph::render::V3{float(kTint[0]), float(kTint[1]), float(kTint[2])});
  DrawSettings ds;
  ds.front = !back;
  const Vec3 wo = asFloat(incident(cosTheta));
  const double eta = back ? kIor : 1 / kIor;  // eta_i / eta_t
  const double sin2T = eta * eta * (1 - wo.z * wo.z);
  const bool tir = sin2T >= 1;
  const double cosT = tir ? 0 : std::sqrt(1 - sin2T);
  const double F = fresnelDielectric(wo.z, eta);
  const auto samples = drawMany(mat, wo, ds, 20000, 5000, seed);
  res.n = int64_t(samples.size());
  int64_t badDir = 0, badWeight = 0, badF = 0;
  for (const auto& t : samples) {
    if (t.kind != LobeDraw::Reflect && t.kind != LobeDraw::Refract) {
      ADD_FAILURE() << "a dielectric sample was neither reflected nor refracted (energy lost)";
      continue;
    }
    res.fresnel = t.fresnel;
    if (!(std::fabs(t.fresnel - F) <= 2e-5 * F)) {
      if (badF++ == 0) ADD_FAILURE() << "renderer F = " << t.fresnel << ", Fresnel equations give " << F;
    }
    const Vec3 wi = t.wiLocal;
    if (t.kind == LobeDraw::Reflect) {
      ++res.reflect;
      if (!near3(wi, Vec3{-wo.x, -wo.y, wo.z}, kDirTol) && badDir++ == 0)
        ADD_FAILURE() << "reflected " << str(wi) << " for wo " << str(wo);
      for (int c = 0; c < 3; ++c)
        if (!(std::fabs(t.weight[c] - 1) <= kWeightTol) && badWeight++ == 0)
          ADD_FAILURE() << "reflection weight " << t.weight[c] << ", expected 1 (sampled with probability F)";
    } else {
      ++res.refract;
      res.refracted = wi;
      res.refractWeight = t.weight;
      // Snell: tangential component scaled by eta and reversed, normal component -cos(theta_t).
      const Vec3 expected = {-eta * wo.x, -eta * wo.y, -cosT};
      if (!near3(wi, expected, kDirTol) && badDir++ == 0)
        ADD_FAILURE() << "refracted " << str(wi) << ", Snell's law gives " << str(expected);
      // Radiance scaling on crossing (eta_i/eta_t)^2, times the tint; weight 1/(1-F) * (1-F).
      for (int c = 0; c < 3; ++c) {
        const double w = kTint[c] * eta * eta;
        if (!(std::fabs(t.weight[c] - w) <= kWeightTol * w) && badWeight++ == 0)
          ADD_FAILURE() << "refraction weight " << t.weight[c] << ", expected tint * eta^2 = " << w;
      }
    }
  }
  EXPECT_EQ(badDir, 0);
  EXPECT_EQ(badWeight, 0);
  EXPECT_EQ(badF, 0);
  // R + T = 1: every sample is one or the other.
  EXPECT_EQ(res.reflect + res.refract, res.n);
  if (tir) {
    EXPECT_EQ(res.refract, 0) << "refraction beyond the critical angle";
    EXPECT_EQ(res.fresnel, 1.0);
  } else {
    // Reflect with probability F: binomial z-test.
    const double z = normalQuantileTwoSided(sph::test::common::sidak(0.01, kNumDielectricCases));
    const double sd = std::sqrt(F * (1 - F) * double(res.n));
    EXPECT_LE(std::fabs(double(res.reflect) - F * double(res.n)), z * sd + 0.5)
        << res.reflect << " of " << res.n << " reflected, F = " << F;
  }
  return res;
}

class DielectricLobe : public ::testing::TestWithParam<DielectricCase> {};

TEST_P(DielectricLobe, SnellFresnelWeightsAndNoLoss) {
  const auto& dc = GetParam();
  runDielectric(dc.cosTheta, dc.back, 17 + uint64_t(dc.cosTheta * 1e4) + (dc.back ? 1000 : 0));
}

INSTANTIATE_TEST_SUITE_P(Lobes, DielectricLobe, ::testing::ValuesIn(kDielectricCases), [](const auto& info) {
  const auto& c = info.param;
  const std::string a = c.cosTheta == 1e-4 ? "Grazing" : "Cos" + std::to_string(int(std::lround(c.cosTheta * 10)));
  const bool tir = c.back && c.cosTheta < 0.745;
  return std::string(c.back ? "Leaving_" : "Entering_") + a + (tir ? "_TIR" : "");
});

// The two directions of one refraction: F is the same seen from either side (Stokes), the
// reversed refraction returns to the incident direction, and the two radiance scalings multiply
// to tint^2 (eta^2 * 1/eta^2): the dielectric's non-symmetric BTDF obeys f(wo,wi)/eta_i^2 =
// f(wi,wo)/eta_o^2.
TEST(DielectricLobe, EnteringAndLeavingAlongTheSamePathAgree) {
  for (double cosTheta : {1.0, 0.7, 0.3}) {
    SCOPED_TRACE("cos(theta) = " + std::to_string(cosTheta));
    const double sinI = std::sqrt(1 - cosTheta * cosTheta);
    const double cosT = std::sqrt(1 - sinI * sinI / (kIor * kIor));
    // Entering at theta leaves at theta_t; view the back side from the refracted direction.
    const auto in = runDielectric(cosTheta, false, 101);
    const auto out = runDielectric(cosT, true, 202);
    EXPECT_NEAR(in.fresnel, out.fresnel, 2e-5) << "F differs between the two sides of one path";
    ASSERT_GT(out.refract, 0);
    // Leaving from theta_t refracts to theta: |wi.z| = cos(theta) in the other frame.
    EXPECT_NEAR(-out.refracted.z, cosTheta, 2e-5);
    ASSERT_GT(in.refract, 0);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(in.refractWeight[c] * out.refractWeight[c], kTint[c] * kTint[c], 4e-5) << "channel " << c;
  }
}

}  // namespace
}  // namespace sph::test::verification
