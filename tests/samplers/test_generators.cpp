// Every registry generator: outputs in [0, 1), determinism per (seed, stream), distinct streams
// and seeds, and basic statistics (moments and a 2-D chi-square on a grid). Pseudo-random
// streams must also look independent of each other (a chi-square of pairs across two streams).
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "tests/common/chi2.h"
#include "tests/samplers/params.h"
#include "samplers/registry.h"

namespace sph::test::samplers {
using sph::GeneratorInfo;
using sph::Point2;

namespace {

constexpr double kAlpha = 0.01;

class GeneratorTest : public ::testing::TestWithParam<const GeneratorInfo*> {
 protected:
  const GeneratorInfo& g() const { return *GetParam(); }
  std::vector<Point2> draw(uint64_t seed, uint64_t stream, int n) const {
    auto gen = g().make(seed, stream);
    std::vector<Point2> out(static_cast<size_t>(n));
    gen->fill(out);
    return out;
  }
};

int numGenerators() { return int(sph::allGenerators().size()); }

TEST_P(GeneratorTest, OutputsAreInTheHalfOpenUnitSquare) {
  for (uint64_t seed : {uint64_t(0), uint64_t(1), ~uint64_t(0)})
    for (uint64_t stream : {0ull, 1ull, 123456789ull}) {
      for (const Point2& p : draw(seed, stream, 20000)) {
        ASSERT_TRUE(p.u >= 0 && p.u < 1) << p.u << " (seed " << seed << ", stream " << stream << ")";
        ASSERT_TRUE(p.v >= 0 && p.v < 1) << p.v << " (seed " << seed << ", stream " << stream << ")";
      }
    }
}

TEST_P(GeneratorTest, SameSeedAndStreamGiveTheSamePoints) {
  const auto a = draw(7, 3, 1000), b = draw(7, 3, 1000);
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].u, b[i].u) << i;
    ASSERT_EQ(a[i].v, b[i].v) << i;
  }
  // And through the registry by name.
  auto x = sph::makeGenerator(g().name, 7, 3);
  for (size_t i = 0; i < a.size(); ++i) {
    const Point2 p = x->next();
    ASSERT_EQ(p.u, a[i].u);
    ASSERT_EQ(p.v, a[i].v);
  }
}

// Different streams (and seeds) give different points: of the first 1000, almost none may
// coincide, for many stream pairs.
TEST_P(GeneratorTest, DifferentStreamsAndSeedsGiveDifferentPoints) {
  const auto base = draw(7, 0, 1000);
  auto differs = [&](const std::vector<Point2>& o) {
    int same = 0;
    for (size_t i = 0; i < o.size(); ++i) same += (o[i].u == base[i].u && o[i].v == base[i].v);
    return same;
  };
  for (uint64_t s = 1; s <= 32; ++s) EXPECT_LE(differs(draw(7, s, 1000)), 2) << "stream " << s;
  for (uint64_t seed : {8ull, 0ull, 1ull << 40}) EXPECT_LE(differs(draw(seed, 0, 1000)), 2) << "seed " << seed;
  // Streams are not shifted copies of each other: the first point of 256 streams is unique.
  std::set<std::pair<double, double>> first;
  for (uint64_t s = 0; s < 256; ++s) {
    const Point2 p = draw(99, s, 1)[0];
    first.insert({p.u, p.v});
  }
  EXPECT_EQ(first.size(), 256u);
}

// Moments of u and v, and their covariance: |mean - 1/2| and |var - 1/12| within 5 standard
// errors of an iid uniform sample (quasi-random sequences are far closer).
TEST_P(GeneratorTest, MomentsOfAUniformSquare) {
  const int n = 1 << 16;
  const auto pts = draw(2024, 5, n);
  double su = 0, sv = 0, suu = 0, svv = 0, suv = 0;
  for (const Point2& p : pts) {
    su += p.u, sv += p.v, suu += p.u * p.u, svv += p.v * p.v, suv += p.u * p.v;
  }
  const double mu = su / n, mv = sv / n;
  const double vu = suu / n - mu * mu, vv = svv / n - mv * mv, cov = suv / n - mu * mv;
  const double seMean = std::sqrt(1.0 / 12 / n);
  const double seVar = std::sqrt(1.0 / 180 / n);  // Var of (U - 1/2)^2 for U ~ U(0,1) is 1/180
  const double seCov = std::sqrt(1.0 / 144 / n);
  EXPECT_LT(std::abs(mu - 0.5), 5 * seMean);
  EXPECT_LT(std::abs(mv - 0.5), 5 * seMean);
  EXPECT_LT(std::abs(vu - 1.0 / 12), 5 * seVar);
  EXPECT_LT(std::abs(vv - 1.0 / 12), 5 * seVar);
  EXPECT_LT(std::abs(cov), 5 * seCov);
}

// Pearson chi-square of a 16 x 16 grid (256 expected per cell), alpha = 0.01 Sidak-corrected
// over the generators; for pseudo-random ones also the pairs (u_i, u_{i+1}) of successive points.
TEST_P(GeneratorTest, GridChiSquare) {
  const int n = 1 << 16, k = 16;
  const auto pts = draw(77, 9, n + 1);
  auto pearson = [&](auto coordA, auto coordB) {
    std::vector<double> count(size_t(k * k), 0);
    for (int i = 0; i < n; ++i) {
      const int a = std::min(int(coordA(i) * k), k - 1), b = std::min(int(coordB(i) * k), k - 1);
      count[size_t(a * k + b)] += 1;
    }
    const double e = double(n) / (k * k);
    double stat = 0;
    for (double c : count) stat += (c - e) * (c - e) / e;
    return sph::test::common::chiSquareSurvival(k * k - 1, stat);
  };
  const double thr = sph::test::common::sidak(kAlpha, 2 * numGenerators());
  EXPECT_GE(pearson([&](int i) { return pts[size_t(i)].u; }, [&](int i) { return pts[size_t(i)].v; }), thr);
  // Successive points of a low-discrepancy sequence are correlated by design (van der Corput:
  // u_{i+1} - u_i is almost always 1/2 mod 1), so the serial test is for pseudo-random streams.
  if (!g().quasiRandom) {
    EXPECT_GE(pearson([&](int i) { return pts[size_t(i)].u; }, [&](int i) { return pts[size_t(i + 1)].u; }), thr);
  }
}

// Pseudo-random generators: stream s and stream s+1 look independent (pairs of their u values
// pass the grid chi-square). Quasi-random sequences are skipped: their streams are scrambles of
// one sequence, independent only in the randomised-QMC sense (tested through the samplers).
TEST_P(GeneratorTest, NeighbouringStreamsAreIndependent) {
  if (g().quasiRandom) GTEST_SKIP() << g().name << " is a low-discrepancy sequence";
  const int n = 1 << 16, k = 16;
  const auto a = draw(5, 100, n), b = draw(5, 101, n);
  std::vector<double> count(size_t(k * k), 0);
  for (int i = 0; i < n; ++i)
    count[size_t(std::min(int(a[size_t(i)].u * k), k - 1) * k + std::min(int(b[size_t(i)].u * k), k - 1))] += 1;
  const double e = double(n) / (k * k);
  double stat = 0;
  for (double c : count) stat += (c - e) * (c - e) / e;
  EXPECT_GE(sph::test::common::chiSquareSurvival(k * k - 1, stat), sph::test::common::sidak(kAlpha, numGenerators()));
}

// Quasi-random sequences must actually be low-discrepancy: a 2^12-point prefix puts exactly
// or nearly 16 points in every cell of a 16 x 16 grid (iid points scatter with sd 4).
TEST_P(GeneratorTest, QuasiRandomSequencesAreStratified) {
  if (!g().quasiRandom) GTEST_SKIP() << g().name << " is pseudo-random";
  const int n = 1 << 12, k = 16;
  for (uint64_t stream : {0ull, 1ull, 77ull}) {
    const auto pts = draw(stream == 0 ? 0 : 3, stream, n);
    std::vector<int> count(size_t(k * k), 0);
    for (const Point2& p : pts) ++count[size_t(std::min(int(p.u * k), k - 1) * k + std::min(int(p.v * k), k - 1))];
    int worst = 0;
    for (int c : count) worst = std::max(worst, std::abs(c - 16));
    EXPECT_LE(worst, 4) << g().name << " stream " << stream;
  }
}

INSTANTIATE_TEST_SUITE_P(AllGenerators, GeneratorTest, ::testing::ValuesIn(sph::allGenerators()),
                         [](const auto& i) { return sph::test::samplers::safeName(i.param->name); });

}  // namespace
}  // namespace sph::test::samplers
