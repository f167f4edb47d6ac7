#include <gtest/gtest.h>

#include <cmath>

#include "tools/study/analysis.h"

namespace sph::test::convergence {
using namespace sph::conv;

namespace {

// A series following RMSE = c · spp^slope exactly, with time = t0 · spp.
RunRow powerRow(const std::string& sampler, int spp, uint64_t seed, double c, double slope, double t0) {
  RunRow r;
  r.key.sceneHash = "h1";
  r.key.sampler = sampler;
  r.key.rng = "mt19937";
  r.key.spp = spp;
  r.key.seed = seed;
  r.key.width = r.key.height = 8;
  r.key.maxDepth = 8;
  r.key.integrator = "mis";
  r.key.effects = "auto";
  r.key.reference = "ref";
  r.scene = "cornell";
  r.rmse = c * std::pow(double(spp), slope);
  r.mse = r.rmse * r.rmse;
  r.seconds = t0 * spp;
  r.cpuSeconds = 2 * t0 * spp;  // two busy render threads
  r.pathsPerSec = 64 * spp / r.seconds;
  r.dnN = spp;
  r.dnDomain = "hemisphere";
  return r;
}

std::vector<RunRow> study() {
  std::vector<RunRow> rows;
  for (int spp = 1; spp <= 256; spp *= 4)
    for (uint64_t seed = 0; seed < 2; ++seed) {
      rows.push_back(powerRow("cosine", spp, seed, 0.8, -0.5, 0.01));
      rows.push_back(powerRow("quad-sep", spp, seed, 0.8, -0.75, 0.012));
    }
  return rows;
}

}  // namespace

TEST(ConvergenceAnalysis, LogLogFitRecoversPowerLaw) {
  const PowerFit f = fitLogLog({1, 2, 4, 8}, {3.0, 3.0 / std::sqrt(2.0), 1.5, 3.0 / std::sqrt(8.0)});
  EXPECT_NEAR(f.slope, -0.5, 1e-12);
  EXPECT_NEAR(std::exp(f.intercept), 3.0, 1e-12);
  EXPECT_EQ(f.n, 4);
  EXPECT_TRUE(std::isnan(fitLogLog({1}, {1}).slope));
  EXPECT_EQ(fitLogLog({1, 2, 0}, {1, 0, 2}).n, 1);  // non-positive values are skipped
}

TEST(ConvergenceAnalysis, AggregateGroupsSeedsAndFitsSlopes) {
  const std::vector<Series> s = aggregate(study(), 1, CostKind::Wall);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].sampler, "cosine");
  EXPECT_EQ(s[1].sampler, "quad-sep");
  ASSERT_EQ(s[0].points.size(), 5u);
  EXPECT_EQ(s[0].points[0].seeds, 2);
  EXPECT_NEAR(s[0].slope, -0.5, 1e-12);
  EXPECT_NEAR(s[1].slope, -0.75, 1e-12);
  const ConfigPoint& p = s[1].points.back();
  EXPECT_EQ(p.spp, 256);
  EXPECT_NEAR(p.efficiency, 1.0 / (p.mse * p.seconds), 1e-9 * p.efficiency);
  EXPECT_DOUBLE_EQ(p.seconds, p.wallSeconds);
  // The CPU cost is the default: seconds and efficiency follow it.
  const std::vector<Series> cpu = aggregate(study());
  const ConfigPoint& q = cpu[1].points.back();
  EXPECT_DOUBLE_EQ(q.seconds, q.cpuSeconds);
  EXPECT_DOUBLE_EQ(q.seconds, 2 * p.seconds);
  EXPECT_NEAR(q.efficiency, p.efficiency / 2, 1e-9 * p.efficiency);
}

TEST(ConvergenceAnalysis, TimeToRmseInterpolatesLogLog) {
  const std::vector<Series> s = aggregate(study(), 1, CostKind::Wall);
  const Series& cos = s[0];
  // RMSE = 0.8 spp^-1/2 → spp = (0.8/T)², time = 0.01 spp; exact between measured points.
  const double T = 0.8 / std::sqrt(32.0);
  const TimeToRmse t = timeToReach(cos, T);
  ASSERT_EQ(t.kind, TimeToRmse::Kind::Interpolated);
  EXPECT_NEAR(t.spp, 32.0, 1e-9);
  EXPECT_NEAR(t.seconds, 0.32, 1e-9);
  // Exactly on a measured point.
  EXPECT_NEAR(timeToReach(cos, 0.8 / 8.0).seconds, 0.64, 1e-12);
  EXPECT_EQ(timeToReach(cos, 1.0).kind, TimeToRmse::Kind::AtFirstPoint);
  // Slightly below the last point (0.05 at 256 spp): extrapolated along the power law, exact here.
  const TimeToRmse ex = timeToReach(cos, 0.045);
  ASSERT_EQ(ex.kind, TimeToRmse::Kind::Extrapolated);
  EXPECT_NEAR(ex.spp, std::pow(0.8 / 0.045, 2), 1e-9);
  EXPECT_NEAR(ex.seconds, 0.01 * std::pow(0.8 / 0.045, 2), 1e-9);
  EXPECT_EQ(timeToReach(cos, 0.039).kind, TimeToRmse::Kind::NotReached);  // beyond 1.25x
  const TimeToRmse nr = timeToReach(cos, 0.001);
  EXPECT_EQ(nr.kind, TimeToRmse::Kind::NotReached);
  EXPECT_NEAR(nr.bestRmse, 0.05, 1e-12);
}

TEST(ConvergenceAnalysis, ReportHasTablePerSceneTimesAndFlags) {
  std::vector<Series> s = aggregate(study());
  BiasResult flagged;
  flagged.runs = 2;
  flagged.sigma = 7.5;
  flagged.flagged = true;
  s[1].points.back().bias = flagged;
  BiasResult fine;
  fine.runs = 2;
  fine.sigma = 0.7;
  for (ConfigPoint& p : s[0].points) p.bias = fine;
  ReportContext ctx;
  ctx.command = "convergence scenes/cornell.json --spp 1,4,16,64,256";
  ctx.scenes.push_back({"cornell", "h1", "opaque", "cosine × pcg32, 4096 spp", 0.001});
  ctx.plots.push_back("plots/cornell.png");
  const std::vector<double> targets = defaultTargets(s, ctx);
  ASSERT_EQ(targets.size(), 2u);
  EXPECT_NEAR(targets[0], 0.8 / 4.0, 1e-12);   // cosine at 16 spp
  EXPECT_NEAR(targets[1], 0.8 / 16.0, 1e-12);  // cosine at 256 spp
  const std::string md = markdownReport(s, ctx);
  EXPECT_NE(md.find("## Scene `cornell`"), std::string::npos);
  EXPECT_NE(md.find("![cornell](plots/cornell.png)"), std::string::npos);
  EXPECT_NE(md.find("**BIASED?**"), std::string::npos);
  EXPECT_NE(md.find("| quad-sep | mt19937 | -0.75 |"), std::string::npos) << md;
  EXPECT_NE(md.find("ε = 0.01"), std::string::npos);
  const std::string csv = summaryCsv(s);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 10);
}

}  // namespace sph::test::convergence
