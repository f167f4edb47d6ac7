// Unbiasedness of every sampler at the render level: the mean of K seeds of the Cornell box at
// 16 x 16 pixels and low spp agrees with a high-spp reference (cosine + pcg32, next-event
// estimation, whose samples are i.i.d. so its variance image is exact).
//
// Statistic per 4 x 4 pixel block and channel: b_k = block mean of seed k (k = 1..K),
//   t = (mean_k b_k - ref) / sqrt(s_b^2 / K + var_ref),
// s_b the seed-to-seed standard deviation (valid whatever the correlation of samples inside a
// pixel, e.g. stratified sets). Threshold: the two-sided Student-t quantile with K - 1 degrees of
// freedom at the Šidák-corrected level of all blocks x channels x samplers of the test, with
// family-wise alpha 0.01 (the reference's share of the variance is small, ~K spp / ref spp, so
// its variance is simply added). A whole-image t of the same form is checked too: it is the most
// sensitive to a bias spread over the image.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "tests/physics/physics_util.h"
#include "samplers/registry.h"

namespace sph::test::physics {
namespace {

constexpr double kAlphaFamily = 0.01;
constexpr int kW = 16, kB = 4, kBlocks = (kW / kB) * (kW / kB);

struct BlockMeans {
  std::vector<double> m, v;  // per block x channel (+ one whole-image entry per channel at the end)
};

BlockMeans blockMeans(const RenderOutput& r) {
  BlockMeans b;
  b.m.assign((kBlocks + 1) * 3, 0), b.v.assign((kBlocks + 1) * 3, 0);
  for (int y = 0; y < kW; ++y)
    for (int x = 0; x < kW; ++x)
      for (int c = 0; c < 3; ++c) {
        const int blk = (y / kB) * (kW / kB) + x / kB;
        const size_t i = 3 * (size_t(y) * kW + x) + c;
        b.m[3 * blk + c] += r.image.rgb[i] / double(kB * kB);
        b.v[3 * blk + c] += r.variance.rgb[i] / double(kB * kB * kB * kB);
        b.m[3 * kBlocks + c] += r.image.rgb[i] / double(kW * kW);
        b.v[3 * kBlocks + c] += r.variance.rgb[i] / double(kW * kW * kW * kW);
      }
  return b;
}

const BlockMeans& reference() {
  static const BlockMeans ref = [] {
    auto scene = render::loadScene(scenePath("cornell-box/cornell-box.json"));
    RenderSettings st = settings(kW, kW, 4096, 1000, "mis");
    st.sampler = "cosine", st.rng = "pcg32";
    const RenderOutput out = render::render(*scene, st);
    EXPECT_TRUE(allFinite(out));
    return blockMeans(out);
  }();
  return ref;
}

struct Config {
  std::string method, rng, integrator;
};

void checkUnbiased(const std::vector<Config>& configs, int K, int spp) {
  auto scene = render::loadScene(scenePath("cornell-box/cornell-box.json"));
  const BlockMeans& ref = reference();
  const double tests = double(configs.size()) * (kBlocks + 1) * 3;
  const double tCrit = studentTwoSided(sidak(kAlphaFamily, tests), K - 1);
  double worst = 0;
  std::string worstWhere;
  for (const Config& cf : configs) {
    std::vector<double> s((kBlocks + 1) * 3, 0), s2((kBlocks + 1) * 3, 0);
    for (int k = 0; k < K; ++k) {
      RenderSettings st = settings(kW, kW, spp, 100 + k, cf.integrator);
      st.sampler = cf.method, st.rng = cf.rng;
      const RenderOutput out = render::render(*scene, st);
      ASSERT_TRUE(allFinite(out)) << cf.method << "/" << cf.rng << " " << cf.integrator << " seed " << 100 + k;
      const BlockMeans b = blockMeans(out);
      for (size_t i = 0; i < s.size(); ++i) s[i] += b.m[i], s2[i] += b.m[i] * b.m[i];
    }
    for (size_t i = 0; i < s.size(); ++i) {
      const double mean = s[i] / K, var = std::max(0.0, (s2[i] - K * mean * mean) / (K - 1));
      const double t = (mean - ref.m[i]) / std::sqrt(var / K + ref.v[i]);
      const std::string where = cf.method + "/" + cf.rng + " " + cf.integrator + (i / 3 == size_t(kBlocks) ? " image" : " block " + std::to_string(i / 3)) +
                                " channel " + std::to_string(i % 3);
      if (std::fabs(t) > worst) worst = std::fabs(t), worstWhere = where;
      EXPECT_LT(std::fabs(t), tCrit) << where << ": mean of " << K << " seeds " << mean << " vs reference " << ref.m[i];
    }
  }
  std::printf("unbiased: %zu samplers, K = %d seeds x %d spp, %g tests, t* = %.3f (dof %d), worst |t| = %.3f (%s)\n",
              configs.size(), K, spp, tests, tCrit, K - 1, worst, worstWhere.c_str());
}

// Every method with halton and mt19937, next-event estimator.
TEST(Unbiased, EveryMethodHaltonAndMt19937Mis) {
  std::vector<Config> cs;
  for (const Method* m : sph::allMethods())
    for (const char* g : {"halton", "mt19937"}) cs.push_back({std::string(m->name()), g, "mis"});
  checkUnbiased(cs, 24, 4);
}

// Every method x generator with more seeds (labelled slow). Next-event estimator only: with the
// bsdf estimator the Cornell box's small light is reached by rare paths, so at affordable spp the
// dark blocks' seed means are dominated by whether a rare hit occurred and the t statistic is
// far from its t distribution (seen: |t| up to 30 at 48 x 8 spp, while 16384 spp of cosine/pcg32
// bsdf agree with the mis reference within 1 sigma in those blocks). The bsdf estimator's
// unbiasedness per sampler is covered by the furnace tests.
TEST(UnbiasedSlow, EveryMethodEveryGeneratorMis) {
  std::vector<Config> cs;
  for (const Method* m : sph::allMethods())
    for (const GeneratorInfo* g : sph::allGenerators()) cs.push_back({std::string(m->name()), std::string(g->name), "mis"});
  checkUnbiased(cs, 48, 8);
}

}  // namespace
}  // namespace sph::test::physics
