// One typed suite over the lobe list (renderer/lobes/lobes.h): every entry of BsdfLobes gets these
// tests from its traits and parameter table alone, so a lobe added to the list is tested without
// further code. Each lobe is tested alone in a material (its parameters from its table: colours
// grey or white, sharing the energy budget; scalars at their default, or mid-range if the default
// is outside the range), through the renderer's Bsdf as the path tracer calls it (lobe_driver.h).
//   SamplesFollowPdf        chi-square of the sampled directions against the pdf (non-delta)
//   PdfIntegratesToSampledMass  the pdf's integral over the sphere = the fraction of samples kept
//   Reciprocal              f(wo, wi) = f(wi, wo), and across the surface f(wo, wi) = f(-wi, -wo)
//   WhiteFurnace            albedo of a white lobe <= 1, and = 1 if the lobe says kConservesEnergy
// The formula checks of each lobe (f, pdf and albedo against independent references, Fresnel
// weights) are in test_lobe_sampling.cpp, test_lobe_eval.cpp and test_lobe_delta.cpp.
//
// Significance: alpha = 0.01 for the statistical tests of this file together, Sidak-corrected
// over kFamily tests; fixed seeds (from the lobe's index and the incident angle).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "renderer/bsdf.h"
#include "tests/common/chi2.h"
#include "tests/verification/lobe_driver.h"

namespace sph::test::verification {
namespace {
namespace c2 = sph::test::common;
namespace r = sph::render;

const double kAngles[] = {0.9, 0.5, 0.1};  // incident cos(theta)
constexpr int kStatTests = 3;               // chi-square, pdf mass, furnace
constexpr int kFamily = int(r::BsdfLobes::kCount) * 3 * kStatTests;
constexpr double kAlpha = 0.01;
constexpr int64_t kSamples = 400000;

double zFamily() { return normalQuantileTwoSided(c2::sidak(kAlpha, kFamily)); }

template <class List>
struct GTestTypes;
template <class... L>
struct GTestTypes<r::LobeList<L...>> {
  using type = ::testing::Types<L...>;
};

struct LobeName {
  template <class L>
  static std::string GetName(int) {
    std::string n = L::kName;
    std::replace(n.begin(), n.end(), '.', '_');
    return n;
  }
};

// The lobe alone in a material. white: energy colours white (shared equally among them), else a
// grey 0.8 of that; other colours at their default; scalars at their default or mid-range.
template <class L>
r::Material soloMaterial(bool white) {
  constexpr size_t kIndex = r::BsdfLobes::indexOf<L>();
  r::Material m;
  int energyParams = 0;
  for (const auto& s : L::kParams) energyParams += s.energy && s.colour ? 1 : 0;
  r::forEachParam(m, [&](const r::ParamInfo& info, r::Param<r::V3>* colour, r::Param<float>* scalar) {
    if (info.lobe != kIndex) return;
    if (colour) colour->value = r::V3(info.energy ? (white ? 1.0f : 0.8f) / float(energyParams) : info.def);
    if (scalar) scalar->value = info.def >= info.lo && info.def <= info.hi ? info.def : 0.5f * (info.lo + info.hi);
  });
  m.requested = r::kLobeBit<L>;
  m.finalize();
  return m;
}

template <class L>
uint64_t seedOf(double cosTheta) {
  return 0x1ab0ull * (r::BsdfLobes::indexOf<L>() + 1) + uint64_t(cosTheta * 1000);
}

template <class L>
class LobeFamily : public ::testing::Test {};
TYPED_TEST_SUITE(LobeFamily, GTestTypes<r::BsdfLobes>::type, LobeName);

// A stochastic lobe (kOwnWeight: pbrt-v4's layered BSDF) has an estimated f and an approximate
// density (only its MIS weights use it), so the exact-density and exact-reciprocity tests do not
// apply; its sampling is checked against its evaluation in test_layered.cpp instead.
#define SKIP_STOCHASTIC(L)                                                                                   \
  if constexpr (r::kOwnWeight<L>) {                                                                          \
    GTEST_SKIP() << L::kName << " is stochastic: sampling against evaluation in test_layered.cpp";           \
  }

TYPED_TEST(LobeFamily, SamplesFollowPdf) {
  using L = TypeParam;
  SKIP_STOCHASTIC(L)
  if constexpr (L::kDelta) {
    GTEST_SKIP() << L::kName << " is a delta lobe: no density (its weights: test_lobe_delta.cpp, WhiteFurnace)";
  } else {
    const r::Material m = soloMaterial<L>(false);
    const DrawSettings ds;
    for (double c : kAngles) {
      SCOPED_TRACE("cos(theta_o) = " + std::to_string(c));
      const Vec3 wo = asFloat(incident(c));
      const auto samples = drawMany(m, wo, ds, kSamples, 256, seedOf<L>(c));
      c2::Options o;
      o.region = c2::Region::Sphere;
      o.samples = kSamples;
      o.alpha = kAlpha, o.numTests = kFamily;
      o.allowFailures = true;      // e.g. microfacet reflections below the horizon
      o.pdfTolerance = 1e-3;       // the sample's own half vector vs normalize(wo + wi)
      const c2::Result res = c2::test(
          [&](int64_t i) {
            const LobeDraw& d = samples[size_t(i)];
            c2::Sample s;
            s.valid = d.kind != LobeDraw::None;
            s.w = d.wiLocal, s.pdf = d.pdf;
            return s;
          },
          [&](const Vec3& w) { return evaluate(m, wo, w, ds).pdf; }, o);
      EXPECT_TRUE(res.passed) << res.message;
    }
  }
}

TYPED_TEST(LobeFamily, PdfIntegratesToSampledMass) {
  using L = TypeParam;
  SKIP_STOCHASTIC(L)
  if constexpr (L::kDelta) {
    GTEST_SKIP() << L::kName << " is a delta lobe: no density";
  } else {
    const r::Material m = soloMaterial<L>(false);
    const DrawSettings ds;
    for (double c : kAngles) {
      SCOPED_TRACE("cos(theta_o) = " + std::to_string(c));
      const Vec3 wo = asFloat(incident(c));
      const double integral = c2::integrate([&](const Vec3& w) { return evaluate(m, wo, w, ds).pdf; }, c2::Region::Sphere, 1e-6);
      const auto samples = drawMany(m, wo, ds, kSamples, 256, seedOf<L>(c) + 1);
      const double kept = double(std::count_if(samples.begin(), samples.end(),
                                               [](const LobeDraw& d) { return d.kind != LobeDraw::None; })) /
                          double(kSamples);
      const double se = std::sqrt(std::max(kept * (1 - kept), 1.0 / double(kSamples)) / double(kSamples));
      EXPECT_NEAR(integral, kept, zFamily() * se + 1e-4) << "integral of the pdf " << integral << ", kept " << kept;
      EXPECT_LE(integral, 1 + 1e-4);
    }
  }
}

TYPED_TEST(LobeFamily, Reciprocal) {
  using L = TypeParam;
  SKIP_STOCHASTIC(L)
  if constexpr (L::kDelta) {
    GTEST_SKIP() << L::kName << " is a delta lobe: f is a Dirac";
  } else {
    const r::Material m = soloMaterial<L>(false);
    DrawSettings front, back;
    back.front = false;
    int checked = 0;
    for (double co : {0.95, 0.6, 0.2})
      for (double ci : {0.9, 0.45, 0.15, -0.3, -0.8})
        for (double phi : {0.3, 1.9, 3.0}) {
          if (ci < 0 && L::kDomain != sph::Domain::Sphere) continue;
          // A BTDF in radiance mode (divided by eta'^2, the rough dielectric) is reciprocal only
          // as f(wo, wi) / eta_i^2 = f(wi, wo) / eta_o^2: its transmission pairs are checked as
          // the adjoint of the importance-mode BTDF in test_bxdf.cpp.
          if constexpr (requires { L::kRadianceScaled; })
            if (ci < 0 && L::kRadianceScaled) continue;
          const Vec3 wo = asFloat(incident(co));
          const double si = std::sqrt(1 - ci * ci);
          const Vec3 wi = asFloat({si * std::cos(phi), si * std::sin(phi), ci});
          const Rgb a = evaluate(m, wo, wi, front).f;
          // Across the surface the viewer of the swapped pair is on the other side.
          const Rgb b = ci > 0 ? evaluate(m, wi, wo, front).f : evaluate(m, Vec3{-wi.x, -wi.y, -wi.z}, Vec3{-wo.x, -wo.y, -wo.z}, back).f;
          for (int k = 0; k < 3; ++k)
            EXPECT_NEAR(a[k], b[k], 2e-5 * std::max(1.0, std::fabs(a[k]))) << "cos_o " << co << " cos_i " << ci << " phi " << phi;
          ++checked;
        }
    EXPECT_GT(checked, 0);
  }
}

TYPED_TEST(LobeFamily, WhiteFurnace) {
  using L = TypeParam;
  const r::Material m = soloMaterial<L>(true);
  const DrawSettings ds;
  for (double c : kAngles) {
    SCOPED_TRACE("cos(theta_o) = " + std::to_string(c));
    const auto samples = drawMany(m, asFloat(incident(c)), ds, kSamples, 256, seedOf<L>(c) + 2);
    double sum = 0, sum2 = 0;
    for (const LobeDraw& d : samples) {
      const double w = (d.weight[0] + d.weight[1] + d.weight[2]) / 3;  // white: the channels agree
      sum += w, sum2 += w * w;
    }
    const double n = double(samples.size()), mean = sum / n;
    const double se = std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n);
    const double slack = zFamily() * se + 1e-5;
    EXPECT_LE(mean, 1 + slack) << L::kName << " gains energy: albedo " << mean;
    if constexpr (L::kConservesEnergy) {
      EXPECT_NEAR(mean, 1, slack) << L::kName << " should conserve energy";
    }
  }
}

}  // namespace
}  // namespace sph::test::verification
