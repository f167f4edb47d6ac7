// The light BVH's choice probabilities (renderer/light_bvh.h): from random shading points the pmf
// of every light sums to 1 (with the probability of no light), sample() reports the pmf that
// pmf() recomputes, and stratified numbers u land on each light in proportion to its pmf. A scene of every light kind with random
// positions, orientations and powers (fixed seed).
#include <random>
#include <sstream>

#include "renderer/light_bvh.h"
#include "renderer/lights.h"
#include "renderer/rays.h"
#include "renderer/scene.h"
#include "samplers/registry.h"
#include "tests/renderer/test_support.h"

namespace sph::test::renderer {
using namespace sph::render;
using sph::render::LightSampling;  // not sph::LightSampling of the samplers
namespace {

// 60 quads (120 triangles) of random orientation and size, 12 spheres, 10 point, 10 spot and 2
// distant lights and an environment, in the box [-10, 10]^3 with powers over four decades.
std::string manyLightsScene(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-10, 10), unit(0, 1);
  auto v3 = [](double x, double y, double z) {
    std::ostringstream os;
    os.precision(9);
    os << "[" << x << ", " << y << ", " << z << "]";
    return os.str();
  };
  auto power = [&] { return std::pow(10.0, 4 * unit(rng) - 2); };
  std::ostringstream js;
  js << R"({"camera": {"position": [0, 0, -30], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov": 40}, "materials": {)";
  for (int i = 0; i < 8; ++i) js << (i ? ", " : "") << "\"e" << i << "\": {\"emission\": " << power() << "}";
  js << R"(}, "meshes": [)";
  for (int i = 0; i < 60; ++i) {
    const double cx = pos(rng), cy = pos(rng), cz = pos(rng), s = 0.05 + unit(rng);
    // Two random edges (not parallel in practice), the quad spanned by them.
    const double ax = s * (unit(rng) - 0.5), ay = s * (unit(rng) - 0.5), az = s * (unit(rng) - 0.5);
    const double bx = s * (unit(rng) - 0.5), by = s * (unit(rng) - 0.5), bz = s * (unit(rng) - 0.5);
    js << (i ? ", " : "") << R"({"name": "q)" << i << R"(", "material": "e)" << i % 8 << R"(", "vertices": [)"
       << v3(cx, cy, cz) << ", " << v3(cx + ax, cy + ay, cz + az) << ", " << v3(cx + ax + bx, cy + ay + by, cz + az + bz)
       << ", " << v3(cx + bx, cy + by, cz + bz) << R"(], "triangles": [[0, 1, 2, 3]]})";
  }
  js << R"(], "spheres": [)";
  for (int i = 0; i < 12; ++i)
    js << (i ? ", " : "") << R"({"center": )" << v3(pos(rng), pos(rng), pos(rng)) << R"(, "radius": )"
       << 0.01 + unit(rng) << R"(, "material": "e)" << i % 8 << "\"}";
  js << R"(], "lights": [)";
  for (int i = 0; i < 10; ++i)
    js << R"({"type": "point", "position": )" << v3(pos(rng), pos(rng), pos(rng)) << R"(, "intensity": )" << power() << "}, ";
  for (int i = 0; i < 10; ++i)
    js << R"({"type": "spot", "from": )" << v3(pos(rng), pos(rng), pos(rng)) << R"(, "to": )" << v3(pos(rng), pos(rng), pos(rng))
       << R"(, "intensity": )" << power() << R"(, "coneangle": )" << 5 + 100 * unit(rng) << R"(, "conedelta": 3}, )";
  js << R"({"type": "distant", "from": [1, 2, 3], "to": [0, 0, 0], "radiance": 0.5}, )"
     << R"({"type": "distant", "from": [-1, 0, 0], "to": [0, 0, 0], "radiance": 2}, )"
     << R"({"type": "environment", "radiance": 0.1}]})";
  return js.str();
}

std::shared_ptr<const Scene> manyLights() {
  static const auto scene = [] {
    const auto d = tempDir();
    writeText(d / "many.json", manyLightsScene(7));
    return loadScene((d / "many.json").string());
  }();
  return scene;
}

V3 randomUnit(std::mt19937& rng) {
  std::normal_distribution<float> g;
  for (;;) {
    const V3 v{g(rng), g(rng), g(rng)};
    if (dot(v, v) > 1e-6f) return normalize(v);
  }
}

// From each point the pmf of the lights and the probability that sample() finds none sum to 1.
// pbrt-v4's traversal finds none where a node's bounds admit light at p and neither child's
// does (the lights below cannot reach p, so nothing is lost but the sample); that probability is
// measured with stratified u (the count of a light is N pmf up to its interval's two ends).
TEST(LightBvh, PmfSumsToOneAndMatchesSampleFromRandomPoints) {
  const auto s = manyLights();
  ASSERT_EQ(s->lights.size(), 120u + 12 + 10 + 10 + 2 + 1);
  const LightBvh bvh(*s);
  EXPECT_EQ(bvh.nodeCount(), 2 * (120u + 12 + 10 + 10) - 1);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> pos(-14, 14), unit(0, 1);
  const int N = 1 << 14;
  double worstSum = 0, worstPmf = 0, worstNone = 0;
  for (int k = 0; k < 500; ++k) {
    const V3 p{pos(rng), pos(rng), pos(rng)}, n = randomUnit(rng);
    double sum = 0;
    for (uint32_t i = 0; i < s->lights.size(); ++i) {
      const float pm = bvh.pmf(i, p, n);
      ASSERT_TRUE(pm >= 0 && pm <= 1) << pm;
      sum += pm;
    }
    int none = 0;
    for (int i = 0; i < N; ++i) {
      const LightBvh::Choice c = bvh.sample(p, n, (float(i) + 0.5f) / float(N));
      if (!(c.pmf > 0)) {
        ++none;
        continue;
      }
      if (i % 512 != 0) continue;
      const float again = bvh.pmf(c.light, p, n);
      worstPmf = std::max(worstPmf, std::fabs(double(c.pmf) / again - 1));
      EXPECT_NEAR(c.pmf, again, 1e-5 * again) << "light " << c.light << " point " << k;
    }
    const double pNone = double(none) / N;
    worstSum = std::max(worstSum, std::fabs(sum + pNone - 1));
    worstNone = std::max(worstNone, pNone);
    EXPECT_NEAR(sum + pNone, 1.0, 3.0 * (s->lights.size() + 1) / N + 1e-4) << "point " << k;
  }
  std::printf("light BVH: max |sum of pmf + P(none) - 1| = %.3g, max P(none) = %.3g, max sample/pmf mismatch %.3g\n",
              worstSum, worstNone, worstPmf);
}

// Stratified u = (k + 1/2) / N: the traversal maps an interval of u of length pmf to each light,
// so its count is N pmf up to the interval's two ends (and float rounding of u deep in the tree).
TEST(LightBvh, StratifiedNumbersLandOnEachLightInProportionToItsPmf) {
  const auto s = manyLights();
  const LightBvh bvh(*s);
  const int N = 1 << 20;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> pos(-14, 14);
  for (int k = 0; k < 4; ++k) {
    const V3 p{pos(rng), pos(rng), pos(rng)}, n = randomUnit(rng);
    std::vector<int> count(s->lights.size(), 0);
    for (int i = 0; i < N; ++i) {
      const LightBvh::Choice c = bvh.sample(p, n, (float(i) + 0.5f) / float(N));
      if (c.pmf > 0) ++count[c.light];
    }
    for (uint32_t l = 0; l < s->lights.size(); ++l) {
      const double expected = double(N) * bvh.pmf(l, p, n);
      EXPECT_LE(std::fabs(count[l] - expected), 3 + 1e-3 * expected) << "light " << l << " point " << k;
    }
  }
}

// Degenerate trees: one light (the root is its leaf), only infinite lights, and the infinite
// lights' fixed share next to a tree.
TEST(LightBvh, SingleAndInfiniteLightsTakeTheirFixedShares) {
  const auto d = tempDir();
  writeText(d / "one.json", R"({"camera": {"position": [0, 0, -3], "look_at": [0, 0, 0], "up": [0, 1, 0]},
    "materials": {"m": {"diffuse": 0.5}}, "spheres": [{"center": [0, 0, 0], "radius": 1, "material": "m"}],
    "lights": [{"type": "point", "position": [0, 3, 0], "intensity": 1}]})");
  const auto one = loadScene((d / "one.json").string());
  const LightBvh b1(*one);
  EXPECT_EQ(b1.sample({0, 1, 0}, {0, 1, 0}, 0.7f).pmf, 1.0f);
  EXPECT_EQ(b1.pmf(0, {0, 1, 0}, {0, 1, 0}), 1.0f);
  writeText(d / "inf.json", R"({"camera": {"position": [0, 0, -3], "look_at": [0, 0, 0], "up": [0, 1, 0]},
    "materials": {"m": {"diffuse": 0.5}}, "spheres": [{"center": [0, 0, 0], "radius": 1, "material": "m"}],
    "lights": [{"type": "distant", "from": [0, 1, 0], "to": [0, 0, 0], "radiance": 1}, {"type": "environment", "radiance": 1}]})");
  const auto inf = loadScene((d / "inf.json").string());
  const LightBvh b2(*inf);
  EXPECT_EQ(b2.nodeCount(), 0u);
  EXPECT_EQ(b2.sample({0, 1, 0}, {0, 1, 0}, 0.2f).light, 0u);
  EXPECT_EQ(b2.sample({0, 1, 0}, {0, 1, 0}, 0.7f).light, 1u);
  EXPECT_EQ(b2.pmf(1, {0, 1, 0}, {0, 1, 0}), 0.5f);
  // Three infinite lights next to a tree: each 1/4, the tree 1/4.
  const auto many = manyLights();
  const LightBvh b3(*many);
  EXPECT_FLOAT_EQ(b3.pmf(uint32_t(many->lights.size() - 1), {0, 0, 0}, {0, 1, 0}), 0.25f);
}

// MIS needs the density of a light sample twice: from sample() at the shading point, and from
// emitterPdf / envPdf when a BSDF ray from that point hits the same emitter point. For every
// selection and light sampling, random points and numbers: the two agree (float rounding).
TEST(LightBvh, EmitterPdfOfAHitRepeatsTheSampledDensity) {
  const auto s = manyLights();
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> pos(-12, 12), unit(0, 1);
  for (LightSelection sel : {LightSelection::Power, LightSelection::Uniform, LightSelection::Bvh})
    for (LightSampling mode : {LightSampling::Area, LightSampling::SolidAngle}) {
      // The constant environment's directions come from the sphere method: uniform here.
      const Method& uniform = findMethod("uniform");
      const LightSampler<kAllEffects> ls(*s, uniform, mode, sel);
      const auto envDir = [&] {
        const Vec3 w = uniform.map(0, {unit(rng), unit(rng)}, Domain::Sphere, 1);
        return DirectionSample{{float(w.x), float(w.y), float(w.z)}, uniform.pdf(w, Domain::Sphere), {0, 0}, 0};
      };
      int checked = 0;
      double worst = 0;
      for (int k = 0; k < 4000; ++k) {
        const V3 p{pos(rng), pos(rng), pos(rng)}, n = randomUnit(rng);
        const LightSample x = ls.sample(p, n, unit(rng), unit(rng), unit(rng), envDir);
        if (!(x.pdf > 0) || x.delta) continue;
        float again;
        const LightRef& l = s->lights[x.index];
        if (l.kind == LightRef::Env) {
          again = ls.envPdf(x.wi, p, n);
        } else {
          Hit hit;
          hit.p = x.q, hit.t = x.dist, hit.ng = x.nL;
          uint32_t material;
          if (l.kind == LightRef::Triangle) {
            hit.face = &s->meshes[l.a].faces[l.b];
            material = s->meshes[l.a].materials[l.b];
          } else {
            hit.sphere = &s->spheres[l.a];
            material = hit.sphere->material;
          }
          again = ls.emitterPdf(s->materials[material], hit, x.wi, p, n);
        }
        worst = std::max(worst, std::fabs(double(again) / x.pdf - 1));
        EXPECT_NEAR(again, x.pdf, 2e-3 * x.pdf) << toString(sel) << " " << toString(mode) << " light " << x.index;
        ++checked;
      }
      EXPECT_GT(checked, 1000);
      std::printf("%s, %s: %d samples, max relative pdf difference %.3g\n", std::string(toString(sel)).c_str(),
                  std::string(toString(mode)).c_str(), checked, worst);
    }
}

}  // namespace
}  // namespace sph::test::renderer
