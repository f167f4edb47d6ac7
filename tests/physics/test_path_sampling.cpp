// The path samplers (sobol-owen, zsobol), solid-angle light sampling and path-sampler points for
// the sphere method at the render level: unbiased against references, furnaces, a floor under a
// triangle light against Lambert's formula (the light 2 cm above the floor, so the shading points
// cover both sides of the solid-angle switch), and bit-identical images for any thread count.
// Statistical tests: fixed seeds, family-wise level 0.01 per test (Šidák over its comparisons).
// The per-pixel variance of a stratified path sampler's estimate is below the sample variance /
// spp the renderer reports, so the per-pixel tests are conservative for it; the Cornell box test
// uses the seed-to-seed spread, which is exact whatever the correlation inside a pixel.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tests/physics/physics_util.h"

namespace sph::test::physics {
namespace {

constexpr double kAlphaFamily = 0.01;
using render::DiffusePoints;
using render::LightSampling;

struct Config {
  std::string method, rng;
  PathSamplerKind ps;
  LightSampling light;
  DiffusePoints points;
  std::string name() const {
    return method + "/" + rng + " " + std::string(toString(ps)) + " " + std::string(toString(light)) + " " +
           std::string(toString(points));
  }
  void apply(RenderSettings& st) const {
    st.sampler = method, st.rng = rng, st.pathSampler = ps, st.lightSampling = light, st.diffusePoints = points;
  }
};

std::vector<Config> newConfigs() {
  using K = PathSamplerKind;
  std::vector<Config> cs;
  for (K k : {K::Independent, K::SobolOwen, K::ZSobol})
    for (LightSampling l : {LightSampling::Area, LightSampling::SolidAngle})
      for (DiffusePoints d : {DiffusePoints::Generator, DiffusePoints::PathSampler}) {
        if (k == K::Independent && l == LightSampling::Area && d == DiffusePoints::Generator) continue;  // today's
        cs.push_back({"cosine", "mt19937", k, l, d});
      }
  // Multi-slot methods fed by the path sampler, and with their own quasi-random generators.
  cs.push_back({"quad-sep", "halton", K::SobolOwen, LightSampling::SolidAngle, DiffusePoints::PathSampler});
  cs.push_back({"tri-sep-ea", "sobol-owen", K::ZSobol, LightSampling::SolidAngle, DiffusePoints::Generator});
  cs.push_back({"stratified", "pcg32", K::SobolOwen, LightSampling::Area, DiffusePoints::PathSampler});
  // render's command-line defaults (sobol-owen path sampler, cosine x pcg32, solid-angle lights),
  // the same with area lights and with sobol-owen points, and the README's main job (quad-sep x
  // halton) under the default path and light sampling.
  cs.push_back({"cosine", "pcg32", K::SobolOwen, LightSampling::SolidAngle, DiffusePoints::Generator});
  cs.push_back({"cosine", "pcg32", K::SobolOwen, LightSampling::Area, DiffusePoints::Generator});
  cs.push_back({"cosine", "sobol-owen", K::SobolOwen, LightSampling::Area, DiffusePoints::Generator});
  cs.push_back({"quad-sep", "halton", K::SobolOwen, LightSampling::SolidAngle, DiffusePoints::Generator});
  return cs;
}

// ---- Cornell box: the mean of K seeds against a high-spp independent reference --------------
constexpr int kW = 16, kB = 4, kBlocks = (kW / kB) * (kW / kB);

std::vector<double> blockMeans(const RenderOutput& r, std::vector<double>* var = nullptr) {
  std::vector<double> m((kBlocks + 1) * 3, 0.0);
  if (var) var->assign(m.size(), 0.0);
  for (int y = 0; y < kW; ++y)
    for (int x = 0; x < kW; ++x)
      for (int c = 0; c < 3; ++c) {
        const int blk = (y / kB) * (kW / kB) + x / kB;
        const size_t i = 3 * (size_t(y) * kW + x) + c;
        m[3 * blk + c] += r.image.rgb[i] / double(kB * kB);
        m[3 * kBlocks + c] += r.image.rgb[i] / double(kW * kW);
        if (var) {
          (*var)[3 * blk + c] += r.variance.rgb[i] / double(kB * kB * kB * kB);
          (*var)[3 * kBlocks + c] += r.variance.rgb[i] / double(kW * kW * kW * kW);
        }
      }
  return m;
}

// Per 4 x 4 block and channel, and for the whole image: t = (mean of K seeds - ref) /
// sqrt(s^2 / K + var_ref), against the two-sided Student-t quantile with K - 1 degrees of freedom.
TEST(PathSampling, UnbiasedOnCornellBox) {
  auto scene = render::loadScene(scenePath("cornell-box/cornell-box.json"));
  RenderSettings rs = settings(kW, kW, 4096, 1000, "mis");
  rs.sampler = "cosine", rs.rng = "pcg32";
  const RenderOutput refOut = render::render(*scene, rs);
  ASSERT_TRUE(allFinite(refOut));
  std::vector<double> refVar;
  const std::vector<double> ref = blockMeans(refOut, &refVar);
  const auto configs = newConfigs();
  const int K = 24, spp = 4;
  const double tests = double(configs.size()) * (kBlocks + 1) * 3;
  const double tCrit = studentTwoSided(sidak(kAlphaFamily, tests), K - 1);
  double worst = 0;
  std::string worstWhere;
  for (const Config& cf : configs) {
    std::vector<double> s(ref.size(), 0), s2(ref.size(), 0);
    for (int k = 0; k < K; ++k) {
      RenderSettings st = settings(kW, kW, spp, 100 + k, "mis");
      cf.apply(st);
      const RenderOutput out = render::render(*scene, st);
      ASSERT_TRUE(allFinite(out)) << cf.name();
      const auto b = blockMeans(out);
      for (size_t i = 0; i < s.size(); ++i) s[i] += b[i], s2[i] += b[i] * b[i];
    }
    for (size_t i = 0; i < s.size(); ++i) {
      const double mean = s[i] / K, var = std::max(0.0, (s2[i] - K * mean * mean) / (K - 1));
      const double t = (mean - ref[i]) / std::sqrt(var / K + refVar[i]);
      const std::string where = cf.name() + (i / 3 == size_t(kBlocks) ? " image" : " block " + std::to_string(i / 3)) +
                                " channel " + std::to_string(i % 3);
      if (std::fabs(t) > worst) worst = std::fabs(t), worstWhere = where;
      EXPECT_LT(std::fabs(t), tCrit) << where << ": mean of " << K << " seeds " << mean << " vs reference " << ref[i];
    }
  }
  std::printf("path sampling unbiased: %zu configurations, %g tests, t* = %.3f, worst |t| = %.3f (%s)\n",
              configs.size(), tests, tCrit, worst, worstWhere.c_str());
}

// ---- furnaces --------------------------------------------------------------------------------
// A convex Lambertian sphere of albedo 0.8 in a uniform environment 1 (0.8 on the sphere, 1 beside
// it), and the bundled lossless translucent sphere (1 - 0.5^40 on it at depth 40, 1 beside it).
// Each pixel is compared with its footprint value (sphere coverage of the pixel by 16 x 16
// jittered camera rays); the mean deviation over the 256 pixels per channel is z-tested, both
// estimators.
TEST(PathSampling, FurnacesMatchAnalytic) {
  struct Case {
    std::string name, path;
    int maxDepth;
    double fov, inside;
  };
  const std::vector<Case> cases = {
      {"white", writeTempScene("white-furnace.json", sphereInEnv(R"({"diffuse": [0.8, 0.8, 0.8]})", {1, 1, 1})), 8,
       kSphereFov, 0.8},
      {"translucent", scenePath("furnace/furnace-translucent.json"), 40, 40, 1 - std::pow(0.5, 40)},
  };
  const auto configs = newConfigs();
  const double m = double(cases.size()) * configs.size() * 2 * 3;
  const double zCrit = normalTwoSided(sidak(kAlphaFamily, m));
  double worstZ = 0;
  std::string worstWhere;
  for (const Case& fc : cases) {
    auto scene = render::loadScene(fc.path);
    const Camera cam({0, 0, -4}, {0, 0, 0}, {0, 1, 0}, fc.fov, 16, 16);
    std::vector<double> expect(256);
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x)
        expect[size_t(y) * 16 + x] = footprint(x, y, 16, [&](double px, double py) {
                                       // (0, 0, -4) + t d meets the unit sphere iff (o.d)^2 >= |o|^2 - 1.
                                       const double b = -4 * cam.dir(px, py)[2];
                                       const double v = b * b >= 15 ? fc.inside : 1.0;
                                       return std::array<double, 3>{v, v, v};
                                     }).mean[0];
    for (const Config& cf : configs)
      for (const char* integ : {"bsdf", "mis"}) {
        RenderSettings st = settings(16, 16, 16, 7, integ);
        cf.apply(st);
        st.maxDepth = fc.maxDepth;
        const RenderOutput out = render::render(*scene, st);
        const std::string where = fc.name + " " + cf.name() + " " + integ;
        ASSERT_TRUE(allFinite(out)) << where;
        for (int c = 0; c < 3; ++c) {
          double s = 0, s2 = 0;
          for (size_t p = 0; p < 256; ++p) {
            const double dv = out.image.rgb[3 * p + c] - expect[p];
            s += dv, s2 += dv * dv;
          }
          const double n = 256, mean = s / n, var = std::max(0.0, (s2 - n * mean * mean) / (n - 1));
          const double dev = std::max(0.0, std::fabs(mean) - 1e-5);  // float rounding allowance
          const double z = dev == 0 ? 0 : dev / std::sqrt(var / n);
          if (z > worstZ) worstZ = z, worstWhere = where;
          EXPECT_LT(z, zCrit) << where << " channel " << c << ": mean deviation " << mean;
        }
      }
  }
  std::printf("path sampling furnaces: %g comparisons, z* = %.3f, worst |z| = %.3f (%s)\n", m, zCrit, worstZ,
              worstWhere.c_str());
}

// ---- a floor under a triangle or rectangle light: Lambert's formula ---------------------------
// A Lambertian floor (rho 0.5) and a two-sided light (Le 4) above it (at the height of poly), no environment: a
// triangle, or a rectangle given as one quad face (split into two triangles, which solid-angle
// mode samples as one spherical rectangle). A floor point x has radiance rho / pi * Le * P(x), P
// the projected solid angle of the light from x; camera rays that reach the light see Le. The
// shading points range from under the light (solid angle near 2 pi: area sampling) over nearby
// points (solid angle) to far ones (below 1e-3 sr: area sampling again).
void floorUnderLight(const std::string& name, const std::vector<std::array<double, 3>>& poly) {
  std::string verts, idx;
  for (size_t k = 0; k < poly.size(); ++k) {
    verts += (k ? ", " : "") + jsonVec(poly[k]);
    idx += (k ? ", " : "") + std::to_string(k);
  }
  const std::string scene = writeTempScene(name + ".json", R"({"image": {"width": 24, "height": 24},
 "camera": {"position": [0, 1.2, -3], "look_at": [0, 0, 3], "up": [0, 1, 0], "fov": 50},
 "materials": {"floor": {"diffuse": [0.5, 0.5, 0.5]}, "lamp": {"emission": [4, 4, 4]}},
 "meshes": [{"name": "floor", "material": "floor", "vertices": [[-200, 0, -200], [200, 0, -200], [200, 0, 200], [-200, 0, 200]], "triangles": [[0, 1, 2, 3]]},
            {"name": "light", "material": "lamp", "vertices": [)" + verts + R"(], "triangles": [[)" + idx + R"(]]}]})");
  const int W = 24;
  const Camera cam({0, 1.2, -3}, {0, 0, 3}, {0, 1, 0}, 50, W, W);
  auto value = [&](double px, double py) -> std::array<double, 3> {
    const auto d = cam.dir(px, py);
    const std::array<double, 3> o{0, 1.2, -3};
    if (d[1] >= 0) return {0, 0, 0};
    // The light plane first: inside the convex polygon (same side of every edge in x, z)?
    const double tl = (poly[0][1] - o[1]) / d[1];
    const double lx = o[0] + tl * d[0], lz = o[2] + tl * d[2];
    int pos = 0, neg = 0;
    for (size_t k = 0; k < poly.size(); ++k) {
      const auto &u = poly[k], &v = poly[(k + 1) % poly.size()];
      const double e = (v[0] - u[0]) * (lz - u[2]) - (v[2] - u[2]) * (lx - u[0]);
      pos += e >= 0, neg += e <= 0;
    }
    if (pos == int(poly.size()) || neg == int(poly.size())) return {4, 4, 4};
    const double t = -o[1] / d[1];
    const std::array<double, 3> p{o[0] + t * d[0], 0, o[2] + t * d[2]};
    if (std::fabs(p[0]) > 200 || std::fabs(p[2]) > 200) return {0, 0, 0};
    const double v = 0.5 / M_PI * 4 * projectedSolidAngle(p, {0, 1, 0}, poly);
    return {v, v, v};
  };
  const RefImage ref = footprintImage(W, W, 24, value);
  auto sc = render::loadScene(scene);
  const int spp = 256;
  std::vector<Config> cs;
  for (PathSamplerKind k : {PathSamplerKind::Independent, PathSamplerKind::SobolOwen, PathSamplerKind::ZSobol})
    cs.push_back({"cosine", "pcg32", k, LightSampling::SolidAngle, DiffusePoints::Generator});
  cs.push_back({"cosine", "pcg32", PathSamplerKind::SobolOwen, LightSampling::Area, DiffusePoints::PathSampler});
  // Per pixel and channel, plus the whole image: the mean of the per-pixel standardised deviations
  // times sqrt(pixels), standard normal under the null (pixels are independent), the most
  // sensitive to a bias spread over the image.
  const double zCrit = normalTwoSided(sidak(kAlphaFamily, double(cs.size()) * (W * W * 3 + 3)));
  for (const Config& cf : cs) {
    RenderSettings st = settings(W, W, spp, 5, "mis");
    cf.apply(st);
    st.maxDepth = 2;
    const RenderOutput out = render::render(*sc, st);
    ASSERT_TRUE(allFinite(out)) << name << " " << cf.name();
    const RefImage got = toRefWithFloor(out, ref, spp);
    const BlockResult br = compareBlocks(got, ref, 1, 1e-5);
    EXPECT_LT(br.maxAbsZ, zCrit) << cf.name() << ": " << br.describe();
    EXPECT_EQ(br.exactFailures, 0) << cf.name() << ": " << br.describe();
    for (int c = 0; c < 3; ++c) {
      double sz = 0;
      int n = 0;
      for (size_t p = 0; p < size_t(W) * W; ++p) {
        const size_t i = 3 * p + c;
        const double v = got.var[i] + ref.var[i];
        if (!(v > 0)) continue;
        sz += (got.mean[i] - ref.mean[i]) / std::sqrt(v), ++n;
      }
      const double z = sz / std::sqrt(double(n));
      EXPECT_LT(std::fabs(z), zCrit) << cf.name() << ": whole image, channel " << c << " (" << n << " pixels)";
      if (c == 0)
        std::printf("floor under a %s light, %s: %s; whole image z = %.3f\n", name.c_str(), cf.name().c_str(),
                    br.describe().c_str(), z);
    }
  }
}

TEST(PathSampling, FloorUnderTriangleLightMatchesLambert) {
  floorUnderLight("triangle", {{-1, 0.02, 1.5}, {1.2, 0.02, 1.8}, {0.1, 0.02, 3.5}});
}
TEST(PathSampling, FloorUnderRectangleLightMatchesLambert) {
  floorUnderLight("rectangle", {{-1, 0.02, 1.5}, {1.2, 0.02, 1.5}, {1.2, 0.02, 3.2}, {-1, 0.02, 3.2}});
}
// Lights 1.0 above the floor, about 1.5 bounding radii: the floor under them is near (solid-angle
// sampling), and the switch to area sampling at 2 radii runs through well-lit floor, where MIS
// weights that disagree between the two sides would show as a bias.
TEST(PathSampling, FloorUnderRaisedRectangleLightMatchesLambert) {
  floorUnderLight("raised-rectangle", {{-0.5, 1, 2}, {0.6, 1, 2}, {0.6, 1, 2.8}, {-0.5, 1, 2.8}});
}
TEST(PathSampling, FloorUnderRaisedTriangleLightMatchesLambert) {
  floorUnderLight("raised-triangle", {{-0.5, 1, 2}, {0.7, 1, 2.1}, {0.1, 1, 2.9}});
}

// ---- determinism -----------------------------------------------------------------------------
TEST(PathSampling, BitIdenticalForAnyThreadCount) {
  auto scene = render::loadScene(scenePath("cornell-box/cornell-box.json"));
  for (const Config& cf : newConfigs()) {
    RenderSettings a = settings(24, 16, 8, 3, "mis");
    cf.apply(a);
    a.threads = 1;
    RenderSettings b = a;
    b.threads = 2;
    const RenderOutput ra = render::render(*scene, a), rb = render::render(*scene, b);
    ASSERT_EQ(ra.image.rgb, rb.image.rgb) << cf.name();
    ASSERT_EQ(ra.variance.rgb, rb.variance.rgb) << cf.name();
    EXPECT_EQ(ra.metadata.at("pathSampler"), std::string(toString(cf.ps)));
  }
}

// The sobol-owen path sampler is not a relabelling of the independent one: at equal spp its
// Cornell box image is closer to the reference (the light's edges and the penumbrae, where the
// pixel jitter and light point dominate the error). 32 x 32 at 64 spp, 4 seeds each; the MSE
// against a 4096-spp reference must drop by at least 2x (measured: see docs/renderer.md). Slow
// (the reference is 4 million paths).
TEST(PathSamplingSlow, SobolOwenLowersTheCornellBoxError) {
  auto scene = render::loadScene(scenePath("cornell-box/cornell-box.json"));
  RenderSettings rs = settings(32, 32, 4096, 2000, "mis");
  rs.sampler = "cosine", rs.rng = "pcg32";
  const RenderOutput ref = render::render(*scene, rs);
  double mse[2] = {0, 0};
  for (int k = 0; k < 2; ++k)
    for (int seed = 0; seed < 4; ++seed) {
      RenderSettings st = settings(32, 32, 64, 50 + seed, "mis");
      st.sampler = "cosine", st.rng = "mt19937";
      st.pathSampler = k == 0 ? PathSamplerKind::Independent : PathSamplerKind::SobolOwen;
      const RenderOutput out = render::render(*scene, st);
      for (size_t i = 0; i < out.image.rgb.size(); ++i) {
        const double d = double(out.image.rgb[i]) - ref.image.rgb[i];
        mse[k] += d * d / double(out.image.rgb.size()) / 4;
      }
    }
  std::printf("Cornell box 32x32, 64 spp, 4 seeds: MSE independent %.4g, sobol-owen %.4g (ratio %.2f)\n", mse[0], mse[1],
              mse[0] / mse[1]);
  EXPECT_GT(mse[0] / mse[1], 2.0);
}

}  // namespace
}  // namespace sph::test::physics
