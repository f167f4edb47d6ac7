// Chi-square tests of the renderer's non-delta lobes: the directions the renderer's Bsdf samples
// (renderer/bsdf.h, called directly) against the pdf the lobe should have, at incident
// cos(theta) in {1, 0.7, 0.3, 1e-4}; the pdf the renderer divides by against the same pdf; f
// recovered from each sample's weight against the lobe's formula; and the directional albedo
// (the mean weight) against its analytic or quadrature value and against 1.
//
// Significance: alpha = 0.01 for each family (chi-square family, albedo family), Sidak-corrected
// over the kChi2Family tests of this file (every test is run by ctest, so the family is fixed).
// Fixed seeds: each case derives its seeds from its parameters.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <map>
#include <tuple>

#include "tests/common/chi2.h"
#include "tests/verification/lobe_driver.h"
#include "samplers/registry.h"
#include "tests/support/support.h"

namespace sph::test::verification {
namespace {
namespace c2 = sph::test::common;
using sph::test::support::kPi;

const double kAngles[] = {1.0, 0.7, 0.3, 1e-4};  // incident cos(theta); 1e-4 = grazing
const std::string kMethods[] = {"cosine", "quad-sep", "tri-sep-ea", "uniform"};
const double kAlphas[] = {0.05, 0.3, 1.0};
// Family sizes: diffuse 4 methods x 4 angles x {R, R+T} + GGX 3 roughnesses x 4 angles.
constexpr int kChi2Family = 4 * 4 * 2 + 3 * 4;
constexpr double kAlpha = 0.01;
constexpr int64_t kDiffuseSamples = 60000, kGgxSamples = 120000;

double zFamily() { return normalQuantileTwoSided(c2::sidak(kAlpha, kChi2Family)); }

std::string angleName(double c) {
  if (c == 1e-4) return "Grazing";
  return "Cos" + std::to_string(int(std::lround(c * 10)));
}

// Mean and standard error of a per-sample value.
struct MeanSe {
  double mean = 0, se = 0;
};
template <class F>
MeanSe meanSe(const std::vector<LobeDraw>& s, F value) {
  double sum = 0, sum2 = 0;
  for (const auto& t : s) {
    const double v = value(t);
    sum += v, sum2 += v * v;
  }
  const double n = double(s.size()), m = sum / n;
  return {m, std::sqrt(std::max(0.0, sum2 / n - m * m) / n)};
}

// ------------------------------------------------------------------------------------------
// Diffuse lobes: Lambertian reflection (hemisphere) and reflection + diffuse transmission
// (sphere: the lower half is the BTDF), sampled by a registry method.
using DiffuseParam = std::tuple<std::string, double, bool>;  // method, cos(theta), with transmission

class DiffuseLobe : public ::testing::TestWithParam<DiffuseParam> {};

struct DiffuseCase {
  Rgb rhoR, rhoT;
  sph::Domain domain;
  std::vector<LobeDraw> samples;
};
// The samples of a case, made once and shared by the case's tests.
const DiffuseCase& diffuseCase(const DiffuseParam& p) {
  static std::map<DiffuseParam, DiffuseCase> cache;
  auto it = cache.find(p);
  if (it != cache.end()) return it->second;
  const auto& [method, cosTheta, transmit] = p;
  DiffuseCase dc;
  dc.rhoR = transmit ? Rgb{0.3, 0.2, 0.1} : Rgb{0.8, 0.6, 0.3};
  dc.rhoT = transmit ? Rgb{0.6, 0.5, 0.4} : Rgb{0, 0, 0};
  dc.domain = transmit ? sph::Domain::Sphere : sph::Domain::Hemisphere;
  sph::render::Material mat;
  mat.set("diffuse", sph::render::V3{float(dc.rhoR[0]), float(dc.rhoR[1]), float(dc.rhoR[2])});
  mat.set("translucent", sph::render::V3{float(dc.rhoT[0]), float(dc.rhoT[1]), float(dc.rhoT[2])});
  DrawSettings ds;
  ds.method = method;
  // Transmission cases are viewed from the back: the BTDF must not care which side is "inside".
  ds.front = !transmit;
  uint64_t seed = 1000 * uint64_t(cosTheta * 1e4) + (transmit ? 7 : 0);
  for (char ch : method) seed = seed * 31 + uint64_t(ch);
  dc.samples = drawMany(mat, asFloat(incident(cosTheta)), ds, kDiffuseSamples, 256, seed);
  return cache.emplace(p, std::move(dc)).first->second;
}

// Every sample is a diffuse-lobe sample with f = rho / pi on its side and the method's pdf.
void checkEverySampleHasFRhoOverPiAndTheMethodPdf(const DiffuseParam& param) {
  const DiffuseCase& dc = diffuseCase(param);
  const sph::Method& m = sph::findMethod(std::get<0>(param));
  int64_t wrongKind = 0, wrongF = 0, wrongPdf = 0;
  for (const auto& t : dc.samples) {
    if (t.kind != LobeDraw::Diffuse) {
      ++wrongKind;
      continue;
    }
    const double ref = m.pdf(t.wiLocal, dc.domain);
    if (!(std::fabs(t.pdf - ref) <= 1e-5 * ref)) ++wrongPdf;
    const Rgb& rho = t.wiLocal.z > 0 ? dc.rhoR : dc.rhoT;
    for (int c = 0; c < 3; ++c) {
      const double f = t.weight[c] * t.pdf / std::fabs(t.wiLocal.z);
      if (!(std::fabs(f - rho[c] / kPi) <= 2e-5 * std::max(rho[c] / kPi, 1e-3))) ++wrongF;
    }
  }
  EXPECT_EQ(wrongKind, 0) << "samples that were not a diffuse-lobe sample";
  EXPECT_EQ(wrongPdf, 0) << "samples whose pdf is not the method's pdf (float rounding 1e-5 allowed)";
  EXPECT_EQ(wrongF, 0) << "samples whose weight * pdf / |cos| is not rho / pi";
}

void checkChiSquareOfDirectionsAgainstMethodPdf(const DiffuseParam& param) {
  const DiffuseCase& dc = diffuseCase(param);
  const sph::Method& m = sph::findMethod(std::get<0>(param));
  c2::Options o;
  o.region = dc.domain == sph::Domain::Sphere ? c2::Region::Sphere : c2::Region::Hemisphere;
  o.samples = int64_t(dc.samples.size());
  o.alpha = kAlpha;
  o.numTests = kChi2Family;
  o.normTolerance = 1e-5;  // float directions
  const auto r = c2::test(
      [&](int64_t i) {
        const auto& t = dc.samples[size_t(i)];
        return c2::Sample{t.kind == LobeDraw::Diffuse, t.wiLocal};
      },
      [&](const Vec3& w) { return m.pdf(w, dc.domain); }, o);
  EXPECT_TRUE(r.passed) << r.message;
}

// Directional albedo: E[weight] over each hemisphere is rho_R (up) and rho_T (down), exactly for
// any sampling pdf; z-test at the family level (plus float rounding); the sum is at most 1.
void checkAlbedoIsRhoReflectedAndRhoTransmitted(const DiffuseParam& param) {
  const DiffuseCase& dc = diffuseCase(param);
  const double z = zFamily();
  for (int c = 0; c < 3; ++c) {
    const auto up = meanSe(dc.samples, [&](const LobeDraw& t) { return t.wiLocal.z > 0 ? t.weight[c] : 0.0; });
    const auto down = meanSe(dc.samples, [&](const LobeDraw& t) { return t.wiLocal.z < 0 ? t.weight[c] : 0.0; });
    EXPECT_LE(std::fabs(up.mean - dc.rhoR[c]), z * up.se + 1e-5) << "channel " << c << " reflection albedo " << up.mean;
    EXPECT_LE(std::fabs(down.mean - dc.rhoT[c]), z * down.se + 1e-5) << "channel " << c << " transmission albedo " << down.mean;
    EXPECT_LE(up.mean + down.mean, 1 + z * std::hypot(up.se, down.se) + 1e-5);
  }
}

// One test per case (ctest runs each in its own process, so the samples are drawn once).
TEST_P(DiffuseLobe, SamplingPdfFAndAlbedo) {
  {
    SCOPED_TRACE("EverySampleHasFRhoOverPiAndTheMethodPdf");
    checkEverySampleHasFRhoOverPiAndTheMethodPdf(GetParam());
  }
  {
    SCOPED_TRACE("ChiSquareOfDirectionsAgainstMethodPdf");
    checkChiSquareOfDirectionsAgainstMethodPdf(GetParam());
  }
  {
    SCOPED_TRACE("AlbedoIsRhoReflectedAndRhoTransmitted");
    checkAlbedoIsRhoReflectedAndRhoTransmitted(GetParam());
  }
}

INSTANTIATE_TEST_SUITE_P(Lobes, DiffuseLobe,
                         ::testing::Combine(::testing::ValuesIn(kMethods), ::testing::ValuesIn(kAngles),
                                            ::testing::Bool()),
                         [](const auto& info) {
                           std::string m = std::get<0>(info.param);
                           std::replace(m.begin(), m.end(), '-', '_');
                           return m + "_" + angleName(std::get<1>(info.param)) +
                                  (std::get<2>(info.param) ? "_ReflectTransmit" : "_Reflect");
                         });

// A material with only a BTDF: nothing is reflected, rho_T is transmitted.
TEST(DiffuseTransmissionOnly, ReflectionIsZeroTransmissionIsRhoT) {
  for (double cosTheta : kAngles) {
    sph::render::Material mat;
    mat.set("translucent", sph::render::V3{0.7f, 0.5f, 0.25f});
    DrawSettings ds;
    ds.method = "quad-sep";
    const auto samples = drawMany(mat, asFloat(incident(cosTheta)), ds, 20000, 256, 11);
    const double z = zFamily();
    const Rgb rhoT = {0.7, 0.5, 0.25};
    int64_t up = 0;
    for (const auto& t : samples) {
      ASSERT_EQ(t.kind, LobeDraw::Diffuse);
      if (t.wiLocal.z > 0) {
        ++up;
        for (int c = 0; c < 3; ++c) EXPECT_EQ(t.weight[c], 0.0) << "reflection through a BTDF-only material";
      }
    }
    // Sphere domain: about half the samples land on the (black) reflection side.
    EXPECT_GT(up, 0);
    for (int c = 0; c < 3; ++c) {
      const auto a = meanSe(samples, [&](const LobeDraw& t) { return t.weight[c]; });
      EXPECT_LE(std::fabs(a.mean - rhoT[c]), z * a.se + 1e-5) << "cos " << cosTheta << " channel " << c;
    }
  }
}

// ------------------------------------------------------------------------------------------
// GGX reflection: D(h) cos(theta_h) half-vector sampling, directions below the surface are
// failures (the Bsdf returns no sample and the path ends). The histogram is taken in a frame whose pole is the
// mirror direction, with theta bins fine enough to resolve the lobe (width ~ alpha).
using GgxParam = std::tuple<double, double>;  // alpha, cos(theta)
class GgxLobe : public ::testing::TestWithParam<GgxParam> {};

struct GgxCase {
  double alpha;
  Vec3 wo;
  std::vector<LobeDraw> samples;
};
const Rgb kGlossy = {0.9, 0.7, 0.5};
const GgxCase& ggxCase(const GgxParam& p) {
  static std::map<GgxParam, GgxCase> cache;
  auto it = cache.find(p);
  if (it != cache.end()) return it->second;
  const auto& [alpha, cosTheta] = p;
  sph::render::Material mat;
  mat.set("glossy", sph::render::V3{float(kGlossy[0]), float(kGlossy[1]), float(kGlossy[2])});
  mat.set("roughness", float(alpha));
  GgxCase gc;
  gc.alpha = alpha;
  gc.wo = asFloat(incident(cosTheta));
  gc.samples = drawMany(mat, gc.wo, DrawSettings{}, kGgxSamples, 8192, uint64_t(alpha * 1000) * 31 + uint64_t(cosTheta * 1e4));
  return cache.emplace(p, std::move(gc)).first->second;
}

// Every sample is a glossy sample or a failure (below the horizon); its f (weight * pdf / cos)
// and its pdf agree with the formulas evaluated in double at the sampled direction.
void checkEverySampleHasGgxFAndPdf(const GgxParam& param) {
  const GgxCase& gc = ggxCase(param);
  int64_t wrongKind = 0, wrongF = 0, wrongPdf = 0;
  double worstF = 0, worstPdf = 0;
  Vec3 worstPdfDir{};
  for (const auto& t : gc.samples) {
    if (t.kind == LobeDraw::None) continue;
    if (t.kind != LobeDraw::Glossy) {
      ++wrongKind;
      continue;
    }
    // The estimator's pdf is that of the sampled half vector h (kept by the sample): wi must be the
    // reflection of wo about h to float precision (|error| <= 1e-6), and the pdf must match the
    // formula at h to 1e-3, plus the float rounding of wo in wo.h (4 * 2^-24 / |wo.h|).
    if (!t.haveH) {
      ++wrongKind;
      continue;
    }
    const Vec3 h = t.hLocal;
    const double woh = dot(gc.wo, h);
    const Vec3 reflected = 2 * woh * h - gc.wo;
    if (!(length(reflected - t.wiLocal) <= 1e-6) || !(std::fabs(length(h) - 1) <= 1e-6)) ++wrongKind;
    const double pdf = ggxPdfFromHalf(gc.wo, h, gc.alpha);
    const double relPdf = std::fabs(t.pdf - pdf) / pdf;
    if (!(relPdf <= 1e-3 + 4 * 0x1p-24 / std::fabs(woh))) ++wrongPdf;
    if (!(relPdf <= worstPdf)) worstPdf = relPdf, worstPdfDir = t.wiLocal;
    const double ref = ggxF(gc.wo, t.wiLocal, gc.alpha);
    for (int c = 0; c < 3; ++c) {
      const double f = t.weight[c] * t.pdf / t.wiLocal.z;
      const double rel = std::fabs(f - kGlossy[c] * ref) / (kGlossy[c] * ref);
      worstF = std::max(worstF, rel);
      if (!(rel <= 1e-3)) ++wrongF;
    }
  }
  EXPECT_EQ(wrongKind, 0);
  EXPECT_EQ(wrongF, 0) << "samples with |f - f_ref| > 1e-3 f_ref; worst relative error " << worstF;
  EXPECT_EQ(wrongPdf, 0) << "samples with |pdf - pdf_ref| > 1e-3 pdf_ref; worst relative error " << worstPdf
                         << " at wi = (" << worstPdfDir.x << ", " << worstPdfDir.y << ", " << worstPdfDir.z
                         << "), wo = (" << gc.wo.x << ", " << gc.wo.y << ", " << gc.wo.z << ")";
}

void checkChiSquareOfDirectionsAgainstGgxPdf(const GgxParam& param) {
  const GgxCase& gc = ggxCase(param);
  const Rotation rot({-gc.wo.x, -gc.wo.y, gc.wo.z});  // pole = mirror direction
  c2::Options o;
  o.region = c2::Region::Sphere;
  o.thetaBins = std::clamp(int(4 / (gc.alpha * gc.alpha)), 20, 1600);
  o.phiBins = 24;
  o.samples = int64_t(gc.samples.size());
  o.alpha = kAlpha;
  o.numTests = kChi2Family;
  o.allowFailures = true;  // below-horizon reflections: one more cell of mass 1 - integral of the pdf
  o.normTolerance = 1e-5;
  const auto r = c2::test(
      [&](int64_t i) {
        const auto& t = gc.samples[size_t(i)];
        if (t.kind != LobeDraw::Glossy) return c2::Sample{};
        return c2::Sample{true, rot.apply(t.wiLocal)};
      },
      [&](const Vec3& w) { return ggxPdf(gc.wo, rot.inverse(w), gc.alpha); }, o);
  EXPECT_TRUE(r.passed) << r.message;
}

// Directional albedo: E[weight] = integral of f cos over the hemisphere, computed by cubature in
// the rotated frame (independent of the sampling), and never above 1.
void checkAlbedoMatchesQuadratureAndIsAtMostOne(const GgxParam& param) {
  const GgxCase& gc = ggxCase(param);
  const Rotation rot({-gc.wo.x, -gc.wo.y, gc.wo.z});
  const double albedo = c2::integrate(
      [&](const Vec3& w) {
        const Vec3 wi = rot.inverse(w);
        return ggxF(gc.wo, wi, gc.alpha) * std::max(0.0, wi.z);
      },
      c2::Region::Sphere, 1e-7, 64, 32, 40000);
  ASSERT_TRUE(std::isfinite(albedo));
  EXPECT_LE(albedo, 1 + 1e-6);
  const double z = zFamily();
  for (int c = 0; c < 3; ++c) {
    const auto a = meanSe(gc.samples, [&](const LobeDraw& t) { return t.kind == LobeDraw::Glossy ? t.weight[c] : 0.0; });
    EXPECT_LE(std::fabs(a.mean - kGlossy[c] * albedo), z * a.se + 1e-4 * kGlossy[c] * albedo)
        << "channel " << c << ": MC " << a.mean << " +- " << a.se << ", quadrature " << kGlossy[c] * albedo;
    EXPECT_LE(a.mean, 1 + z * a.se);
  }
}

// One test per case (ctest runs each in its own process, so the samples are drawn once).
TEST_P(GgxLobe, SamplingPdfFAndAlbedo) {
  {
    SCOPED_TRACE("EverySampleHasGgxFAndPdf");
    checkEverySampleHasGgxFAndPdf(GetParam());
  }
  {
    SCOPED_TRACE("ChiSquareOfDirectionsAgainstGgxPdf");
    checkChiSquareOfDirectionsAgainstGgxPdf(GetParam());
  }
  {
    SCOPED_TRACE("AlbedoMatchesQuadratureAndIsAtMostOne");
    checkAlbedoMatchesQuadratureAndIsAtMostOne(GetParam());
  }
}

INSTANTIATE_TEST_SUITE_P(Lobes, GgxLobe, ::testing::Combine(::testing::ValuesIn(kAlphas), ::testing::ValuesIn(kAngles)),
                         [](const auto& info) {
                           return "Alpha" + std::to_string(int(std::lround(std::get<0>(info.param) * 100))) + "_" +
                                  angleName(std::get<1>(info.param));
                         });

}  // namespace
}  // namespace sph::test::verification
