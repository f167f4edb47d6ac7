// Furnace scenes rendered with every registry sampler (method x generator) and both estimators,
// against their analytic values.
//
// Statistic. Every pixel of a furnace image has the same expectation mu (the scenes are built so
// that the object fills the image, or the background has the same value). The pixels are
// independent (each has its own generator stream and slot offset), so the spread of the pixel
// values gives the standard error of their mean whatever the correlation of the samples inside
// a pixel (stratified and QMC sets make the per-pixel variance image unreliable):
//   z = (mean - mu) / (s / sqrt(N)),  N = number of pixels, s = sample std. dev. of the pixels.
// Pass: |mean - mu| <= z* SE + 1e-5 mu (the second term allows float rounding when an estimator
// is exact, e.g. cosine sampling of a Lambertian lobe, where s = 0). z* is the two-sided normal
// quantile at the Šidák-corrected level of all comparisons of the test (family-wise alpha 0.01).
// A gross-error bound per pixel catches isolated wrong pixels that the mean would hide.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>

#include "tests/physics/physics_util.h"
#include "samplers/registry.h"

namespace sph::test::physics {
namespace {

constexpr double kAlphaFamily = 0.01;

std::string vec(const double (&v)[3]) { return jsonVec({v[0], v[1], v[2]}); }
std::string sphereInEnv(const std::string& material, const double (&env)[3]) {
  return sph::test::physics::sphereInEnv(material, {env[0], env[1], env[2]});
}

struct FurnaceCase {
  std::string name, path;
  int maxDepth;
  double mu[3];
  // Gross per-pixel bound on |pixel - mu| / mu at kSpp samples per pixel (not a statistical
  // test: it catches isolated wrong pixels). 1 for the one- and few-bounce furnaces (largest seen
  // over all samplers: 0.83), 25 for the translucent ones, whose paths bounce many times inside
  // with Russian roulette: a pixel is then a mean of products of ~40 per-bounce weights, heavy-
  // tailed for the maps that are not equal-area. Measured for quad-sep/drand48 (16 x 16 x 16 spp,
  // seeds 100..300, 51k pixels): largest deviation 13.2 with the random streams of Dec 2026's
  // first release and 11.3 with the current ones; the bound is about twice that.
  double maxRel;
};

constexpr int kSpp = 16;

std::vector<FurnaceCase> furnaceCases() {
  std::vector<FurnaceCase> cs;
  // Albedo 1 in radiance 1 (bundled): 1 everywhere, sphere and background alike. A convex
  // object's reflected rays never hit it again, so the value is exact at any depth >= 1.
  cs.push_back({"env-white", scenePath("furnace/furnace-env.json"), 8, {1, 1, 1}, 1.0});
  {
    // Coloured albedo rho in a coloured environment L: rho L on every pixel.
    const double rho[3] = {0.25, 0.5, 0.9}, L[3] = {2, 1, 0.5};
    FurnaceCase c{"env-colour", writeTempScene("env-colour.json", sphereInEnv(R"({"diffuse": )" + vec(rho) + "}", L)),
                  8, {}, 1.0};
    for (int k = 0; k < 3; ++k) c.mu[k] = rho[k] * L[k];
    cs.push_back(c);
  }
  {
    // Camera inside a closed sphere of albedo a emitting Le (bundled: a = Le = 0.5). A path
    // collects Le at each of its D + 1 vertices with throughput a^k, so
    //   L = Le (1 - a^(D+1)) / (1 - a)    (D = max depth = number of scattering events).
    FurnaceCase c{"inside", scenePath("furnace/furnace-inside.json"), 8, {}, 1.0};
    for (int k = 0; k < 3; ++k) c.mu[k] = 0.5 * (1 - std::pow(0.5, 9)) / 0.5;  // 0.998046875
    cs.push_back(c);
  }
  {
    const double a[3] = {0.2, 0.5, 0.8}, Le[3] = {1, 0.5, 0.25};
    const int D = 5;
    FurnaceCase c{"inside-colour",
                  writeTempScene("inside-colour.json", R"({"image": {"width": 16, "height": 16},
 "camera": {"position": [0.2, -0.1, 0.3], "look_at": [0, 0, 1], "up": [0, 1, 0], "fov": 90},
 "materials": {"wall": {"diffuse": )" + vec(a) + R"(, "emission": )" + vec(Le) + R"(}},
 "spheres": [{"center": [0, 0, 0], "radius": 1, "material": "wall"}]})"),
                  D, {}, 1.0};
    for (int k = 0; k < 3; ++k) c.mu[k] = Le[k] * (1 - std::pow(a[k], D + 1)) / (1 - a[k]);
    cs.push_back(c);
  }
  {
    // Lossless reflect + transmit (0.5 + 0.5) sphere (bundled), sphere-domain sampling. Each
    // scattering event inside lets half the throughput out, so the sphere pixels are
    // L (1 - 0.5^D); at D = 40 that is 1 - 9e-13, the background is exactly 1.
    cs.push_back({"translucent", scenePath("furnace/furnace-translucent.json"), 40, {1, 1, 1}, 25.0});
  }
  {
    // Diffuse reflectance r and transmittance t: the first event reflects r out; t enters; each
    // later event inside transmits t out and reflects r back in, so with D events
    //   value = L [r + t^2 (1 - r^(D-1)) / (1 - r)].
    const double r[3] = {0.3, 0.5, 0.2}, t[3] = {0.6, 0.5, 0.1}, L[3] = {1, 2, 4};
    const int D = 6;
    FurnaceCase c{"translucent-colour",
                  writeTempScene("translucent-colour.json",
                                 sphereInEnv(R"({"diffuse": )" + vec(r) + R"(, "translucent": )" + vec(t) + "}", L)),
                  D, {}, 25.0};
    for (int k = 0; k < 3; ++k) c.mu[k] = L[k] * (r[k] + t[k] * t[k] * (1 - std::pow(r[k], D - 1)) / (1 - r[k]));
    cs.push_back(c);
  }
  return cs;
}

struct PopCheck {
  double z[3]{}, mean[3]{}, se[3]{}, maxRel = 0;
  bool ok = true;
  std::string msg;
};

PopCheck checkPopulation(const RenderOutput& r, const double (&mu)[3], double zCrit, double maxRel) {
  PopCheck pc;
  const size_t n = size_t(r.image.width) * r.image.height;
  for (int c = 0; c < 3; ++c) {
    double s = 0, s2 = 0;
    for (size_t p = 0; p < n; ++p) {
      const double v = r.image.rgb[3 * p + c];
      s += v, s2 += v * v;
      pc.maxRel = std::max(pc.maxRel, std::fabs(v - mu[c]) / mu[c]);
    }
    const double mean = s / n, var = std::max(0.0, (s2 - n * mean * mean) / (n - 1));
    pc.mean[c] = mean, pc.se[c] = std::sqrt(var / n);
    // Effective z: the deviation beyond the float-rounding allowance, in standard errors.
    const double dev = std::max(0.0, std::fabs(mean - mu[c]) - 1e-5 * mu[c]);
    pc.z[c] = dev == 0 ? 0 : (pc.se[c] > 0 ? dev / pc.se[c] : INFINITY);
    if (!(pc.z[c] <= zCrit)) {
      pc.ok = false;
      char buf[200];
      std::snprintf(buf, sizeof buf, " channel %d: mean %.7g vs analytic %.7g (z = %.2f, SE %.3g);", c, mean, mu[c],
                    pc.z[c], pc.se[c]);
      pc.msg += buf;
    }
  }
  if (pc.maxRel > maxRel) {
    pc.ok = false;
    pc.msg += " max per-pixel relative deviation " + std::to_string(pc.maxRel);
  }
  return pc;
}

// Every method x generator x estimator on the six furnaces (936 renders of 16 x 16 x 16 spp).
TEST(Furnace, EverySamplerBothIntegratorsMatchAnalytic) {
  const auto cases = furnaceCases();
  const auto methods = sph::allMethods();
  const auto gens = sph::allGenerators();
  const double m = double(cases.size()) * methods.size() * gens.size() * 2 * 3;
  const double zCrit = normalTwoSided(sidak(kAlphaFamily, m));
  double worstZ = 0, worstRel = 0;
  std::string worstWhere;
  int failures = 0;
  for (const auto& fc : cases) {
    auto scene = render::loadScene(fc.path);
    for (const Method* meth : methods)
      for (const GeneratorInfo* gen : gens)
        for (const char* integ : {"bsdf", "mis"}) {
          RenderSettings st = settings(16, 16, kSpp, 7, integ);
          st.sampler = std::string(meth->name()), st.rng = std::string(gen->name), st.maxDepth = fc.maxDepth;
          const RenderOutput out = render::render(*scene, st);
          const std::string where = fc.name + " " + st.sampler + "/" + st.rng + " " + integ;
          ASSERT_TRUE(allFinite(out)) << where;
          const PopCheck pc = checkPopulation(out, fc.mu, zCrit, fc.maxRel);
          for (double z : pc.z)
            if (std::fabs(z) > worstZ) worstZ = std::fabs(z), worstWhere = where;
          worstRel = std::max(worstRel, pc.maxRel);
          if (!pc.ok) {
            ++failures;
            ADD_FAILURE() << where << ":" << pc.msg;
          }
        }
  }
  std::printf("furnace: %g comparisons, z* = %.3f, worst |z| = %.3f (%s), worst per-pixel rel. dev. = %.3f, failures %d\n",
              m, zCrit, worstZ, worstWhere.c_str(), worstRel, failures);
}

// The depth convention of the analytic series is the renderer's: D = 0 is emission only.
TEST(Furnace, InsideSphereFollowsTheGeometricSeriesInMaxDepth) {
  auto scene = render::loadScene(scenePath("furnace/furnace-inside.json"));
  const int depths[] = {0, 1, 2, 3, 5, 12};
  const double zCrit = normalTwoSided(sidak(kAlphaFamily, std::size(depths) * 2 * 3));
  for (int D : depths)
    for (const char* integ : {"bsdf", "mis"}) {
      RenderSettings st = settings(16, 16, 32, 3, integ);
      st.sampler = "quad-sep", st.rng = "sobol-owen", st.maxDepth = D;
      const RenderOutput out = render::render(*scene, st);
      ASSERT_TRUE(allFinite(out));
      const double v = 1 - std::pow(0.5, D + 1);
      const double mu[3] = {v, v, v};
      const PopCheck pc = checkPopulation(out, mu, zCrit, 1.0);
      EXPECT_TRUE(pc.ok) << "D = " << D << " " << integ << ":" << pc.msg;
    }
}

}  // namespace
}  // namespace sph::test::physics
