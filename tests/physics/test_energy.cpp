// Energy conservation per material type at the render level (the lobe API is internal): an
// object of each material with albedo 1 in a white environment of radiance L = 1.
//  - mirror: every sample is exactly L (one specular bounce to the environment);
//  - smooth dielectric: exactly L in expectation (lossless, closed object; paths cut at the
//    max depth carry a negligible weight at depth 64);
//  - diffuse: L (and exactly L per sample with cosine sampling);
//  - GGX glossy (no Fresnel, separable Smith G): <= L, and equal to the pixel-footprint average
//    of the directional albedo A(mu) computed by quadrature (physics_util.cpp), since a convex
//    object's reflected rays escape: pixel = L A(mu) with mu the cosine of the view angle;
//  - diffuse + glossy: L (rho_d + rho_g A(mu)), exercising the lobe-selection pdf mix, for every
//    method of the registry.
// Comparisons: 4 x 4 pixel blocks, z from the render's variance image (glossy directions and the
// dielectric's choices come from the i.i.d. hash stream) plus the reference's quadrature
// variance; threshold Šidák-corrected over the blocks of the test at family alpha 0.01.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "tests/physics/physics_util.h"
#include "samplers/registry.h"

namespace sph::test::physics {
namespace {

constexpr double kAlphaFamily = 0.01;
constexpr int kW = 16;

// mu = cos(view angle) at the sphere point hit through image point (px, py).
double viewCosine(const Camera& cam, double px, double py) {
  const auto d = cam.dir(px, py);
  const auto& o = cam.pos;
  const double b = o[0] * d[0] + o[1] * d[1] + o[2] * d[2];
  const double c = o[0] * o[0] + o[1] * o[1] + o[2] * o[2] - 1;
  const double disc = b * b - c;
  if (disc <= 0) return -1;  // miss (does not happen for the framing of sphereInEnv)
  const double t = -b - std::sqrt(disc);
  const double n[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
  return -(d[0] * n[0] + d[1] * n[1] + d[2] * n[2]);
}

// A(mu) on a table (257 nodes, linear interpolation; A is smooth on the mu >= 0.2 seen here).
struct AlbedoTable {
  std::vector<double> a;
  explicit AlbedoTable(double alpha) {
    for (int i = 0; i <= 256; ++i) a.push_back(ggxAlbedo(std::max(i / 256.0, 1e-4), alpha, 256));
  }
  double operator()(double mu) const {
    const double x = std::clamp(mu, 0.0, 1.0) * 256;
    const int i = std::min(int(x), 255);
    return a[i] + (x - i) * (a[i + 1] - a[i]);
  }
};

// Reference image of an object whose pixels are L (rhoD + rhoG A(mu)).
RefImage glossyReference(const AlbedoTable& A, double rhoD, double rhoG) {
  const Camera cam(kSphereCameraPos, {0, 0, 0}, {0, 1, 0}, kSphereFov, kW, kW);
  return footprintImage(kW, kW, 16, [&](double px, double py) {
    const double v = rhoD + rhoG * A(viewCosine(cam, px, py));
    return std::array<double, 3>{v, v, v};
  });
}

double imageMean(const RenderOutput& r, double* se) {
  double s = 0, v = 0;
  for (size_t i = 0; i < r.image.rgb.size(); ++i) s += r.image.rgb[i], v += r.variance.rgb[i];
  const double n = double(r.image.rgb.size());
  *se = std::sqrt(v) / n;
  return s / n;
}

TEST(Energy, MirrorIsExactlyTheEnvironment) {
  auto scene = render::loadScene(writeTempScene("mirror.json", sphereInEnv(R"({"mirror": [1, 1, 1]})", {1, 1, 1})));
  for (const char* integ : {"bsdf", "mis"}) {
    const RenderOutput out = render::render(*scene, settings(kW, kW, 16, 5, integ));
    ASSERT_TRUE(allFinite(out));
    // Throughput 1 x radiance 1: any deviation beyond float rounding is an error.
    for (float v : out.image.rgb) ASSERT_NEAR(v, 1.0f, 1e-6f) << integ;
  }
}

TEST(Energy, DielectricFurnaceIsTheEnvironment) {
  for (double ior : {1.33, 1.5, 2.4}) {
    auto scene = render::loadScene(
        writeTempScene("glass.json", sphereInEnv(R"({"ior": )" + std::to_string(ior) + "}", {1, 1, 1})));
    for (const char* integ : {"bsdf", "mis"}) {
      RenderSettings st = settings(kW, kW, 64, 11, integ);
      st.maxDepth = 64;
      const RenderOutput out = render::render(*scene, st);
      ASSERT_TRUE(allFinite(out));
      RefImage ref{kW, kW, std::vector<double>(3 * kW * kW, 1.0), std::vector<double>(3 * kW * kW, 0.0), {}};
      // 3 iors x 2 estimators x 16 blocks x 3 channels.
      const double zCrit = normalTwoSided(sidak(kAlphaFamily, 3 * 2 * 16 * 3));
      const BlockResult br = compareBlocks(toRef(out), ref, 4, 1e-5);
      EXPECT_LT(br.maxAbsZ, zCrit) << "ior " << ior << " " << integ << ": " << br.describe();
      EXPECT_EQ(br.exactFailures, 0) << br.describe();
      double se;
      const double m = imageMean(out, &se);
      EXPECT_NEAR(m, 1.0, zCrit * se + 1e-5) << "ior " << ior << " " << integ;
    }
  }
}

TEST(Energy, GlossyConservesAtMostAndMatchesQuadratureAlbedo) {
  const double alphas[] = {0.05, 0.3, 1.0};
  const double zCrit = normalTwoSided(sidak(kAlphaFamily, std::size(alphas) * 2 * 16 * 3));
  for (double alpha : alphas) {
    const AlbedoTable A(alpha);
    const RefImage ref = glossyReference(A, 0, 1);
    auto scene = render::loadScene(writeTempScene(
        "glossy.json", sphereInEnv(R"({"glossy": [1, 1, 1], "roughness": )" + std::to_string(alpha) + "}", {1, 1, 1})));
    for (const char* integ : {"bsdf", "mis"}) {
      const RenderOutput out = render::render(*scene, settings(kW, kW, 64, 13, integ));
      ASSERT_TRUE(allFinite(out));
      const BlockResult br = compareBlocks(toRef(out), ref, 4, 1e-5);
      EXPECT_LT(br.maxAbsZ, zCrit) << "alpha " << alpha << " " << integ << ": " << br.describe();
      double se;
      const double m = imageMean(out, &se);
      EXPECT_LE(m, 1.0 + zCrit * se) << "glossy albedo above 1: alpha " << alpha << " " << integ;
      std::printf("glossy alpha %.2f %s: image mean %.5f (A(1) = %.5f, A(0.3) = %.5f), %s\n", alpha, integ, m, A(1.0),
                  A(0.3), br.describe().c_str());
    }
  }
}

TEST(Energy, DiffusePlusGlossyForEveryMethod) {
  const double alpha = 0.3, rhoD = 0.5, rhoG = 0.5;
  const AlbedoTable A(alpha);
  const RefImage ref = glossyReference(A, rhoD, rhoG);
  auto scene = render::loadScene(writeTempScene(
      "mix.json", sphereInEnv(R"({"diffuse": [0.5, 0.5, 0.5], "glossy": [0.5, 0.5, 0.5], "roughness": 0.3})", {1, 1, 1})));
  const auto methods = sph::allMethods();
  const double zCrit = normalTwoSided(sidak(kAlphaFamily, methods.size() * 2 * 16 * 3));
  for (const Method* m : methods)
    for (const char* integ : {"bsdf", "mis"}) {
      RenderSettings st = settings(kW, kW, 64, 17, integ);
      st.sampler = std::string(m->name()), st.rng = "pcg32";
      const RenderOutput out = render::render(*scene, st);
      ASSERT_TRUE(allFinite(out));
      // The diffuse half uses the sampler's sets: the variance image is then conservative for
      // the stratified methods (negatively correlated samples), exact for the i.i.d. ones.
      const BlockResult br = compareBlocks(toRef(out), ref, 4, 1e-5);
      EXPECT_LT(br.maxAbsZ, zCrit) << st.sampler << " " << integ << ": " << br.describe();
    }
}

}  // namespace
}  // namespace sph::test::physics
