// The fade study's statistics: Spearman with ties, and the law-of-total-variance split on cases
// with a known answer (exact arithmetic on a small grid, and a synthetic random-effects model).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "tools/fade/stats.h"

namespace sph::test::fade {
using namespace sph::fade;
namespace {

TEST(FadeStats, TiesShareTheirMeanRank) {
  const std::vector<double> x{3, 1, 3, 2, 3};
  EXPECT_EQ(averageRanks(x), (std::vector<double>{4, 1, 4, 2, 4}));
}

TEST(FadeStats, SpearmanWithTiesByHand) {
  // ranks of y: 1, 2, 3.5, 5, 3.5; against 1..5: sxy = 8, sxx = 10, syy = 9.5.
  const std::vector<double> x{1, 2, 3, 4, 5}, y{5, 6, 7, 8, 7};
  EXPECT_NEAR(spearman(x, y), 8 / std::sqrt(95.0), 1e-15);
  EXPECT_NEAR(spearman(y, x), 8 / std::sqrt(95.0), 1e-15);
}

TEST(FadeStats, SpearmanIsAboutOrderOnly) {
  const std::vector<double> x{0.3, 0.1, 0.7, 0.2, 0.9, 0.5};
  std::vector<double> up, down;
  for (double v : x) up.push_back(std::exp(10 * v)), down.push_back(-v * v * v);
  EXPECT_DOUBLE_EQ(spearman(x, up), 1.0);
  EXPECT_DOUBLE_EQ(spearman(x, down), -1.0);
  EXPECT_TRUE(std::isnan(spearman(x, std::vector<double>(6, 2.0))));  // constant side
  EXPECT_TRUE(std::isnan(spearman(std::vector<double>{1, 2}, std::vector<double>{2, 1})));  // too few
  EXPECT_THROW(spearman(x, std::vector<double>{1, 2, 3}), std::invalid_argument);
}

TEST(FadeStats, DecompositionOfASmallGridByHand) {
  // A = 3, B = 2: row means 2, 3, 7 (grand 4), each row's variance 2:
  // other = 2, sphere = ((4 + 1 + 9) / 2) - 2 / 2 = 6.
  const std::vector<double> x{1, 3, 2, 4, 6, 8};
  const VarianceParts p = decompose(x, 3, 2);
  EXPECT_DOUBLE_EQ(p.other, 2.0);
  EXPECT_DOUBLE_EQ(p.sphere, 6.0);
  // Rows constant in t: nothing from the other dimensions, exactly.
  const VarianceParts q = decompose(std::vector<double>{1, 1, 5, 5, 2, 2}, 3, 2);
  EXPECT_EQ(q.other, 0.0);
  EXPECT_DOUBLE_EQ(q.sphere, 13.0 / 3.0);  // the sample variance of the row means 1, 5, 2
  EXPECT_THROW(decompose(x, 6, 1), std::invalid_argument);
  EXPECT_THROW(decompose(x, 2, 2), std::invalid_argument);
}

// X_st = mu + a_s + e_st with Var a = 4 (the direction sets' part) and Var e = 1 (the other
// dimensions'), on a 4 x 2 grid, over 20000 independent scalars (fixed seed). Standard errors of
// the means: other sqrt(2 / 4 / 20000) = 0.005, sphere about sqrt(2 (4 + 1/2)^2 / 3 / 20000) =
// 0.026, mse and bias2 about 0.025; the bounds are 5 standard errors (0.03 for the last two).
TEST(FadeStats, DecompositionRecoversKnownVariances) {
  std::mt19937_64 rng(20261215);
  std::normal_distribution<double> z;
  const int A = 4, B = 2, P = 20000;
  const double mu = 3, sa = 2, se = 1;
  ImageErrors exact(A, B), shifted(A, B), noisyRef(A, B);
  std::vector<double> x(size_t(A) * B);
  for (int p = 0; p < P; ++p) {
    for (int s = 0; s < A; ++s) {
      const double a = sa * z(rng);
      for (int t = 0; t < B; ++t) x[size_t(s) * B + t] = mu + a + se * z(rng);
    }
    exact.add(x, mu, 0);
    shifted.add(x, mu + 1, 0);  // a reference off by 1: a squared bias of 1
    noisyRef.add(x, mu, 0.25);
  }
  EXPECT_EQ(exact.count(), size_t(P));
  EXPECT_NEAR(exact.other(), se * se, 5 * 0.005);
  EXPECT_NEAR(exact.sphere(), sa * sa, 5 * 0.026);
  EXPECT_NEAR(exact.mse(), sa * sa + se * se, 5 * 0.03);
  EXPECT_NEAR(exact.bias2(), 0, 5 * 0.03);
  EXPECT_NEAR(shifted.bias2(), 1, 5 * 0.03);
  // The reference's own variance is subtracted from the squared error and from nothing else.
  EXPECT_NEAR(noisyRef.mse(), exact.mse() - 0.25, 1e-12);
  EXPECT_DOUBLE_EQ(noisyRef.variance(), exact.variance());
  EXPECT_DOUBLE_EQ(noisyRef.referenceVariance(), 0.25);
}

}  // namespace
}  // namespace sph::test::fade
