// pairSum / pairSums: long-double reference for both kernels, unit / equal / distinct / mixed-sign
// weights and every SIMD target; several sums in one pass against one at a time; the tiles' log1p in
// ulps; closed forms, Stolarsky's bound, weights as multiplicities, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <tuple>
#include <vector>

#include "discrepancy/kernels.h"
#include "discrepancy/pair_sum.h"
#include "tests/discrepancy/test_points.h"

namespace sph::test::discrepancy {
namespace {

using sph::test::discrepancy::fibonacci;
using sph::test::discrepancy::randomSphere;

// Importance-like weights 1/(N p) with p varying over [0.2, 1.8].
std::vector<double> distinctWeights(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.2, 1.8);
  std::vector<double> w(static_cast<size_t>(n));
  for (double& v : w) v = 1.0 / (n * u(rng));
  return w;
}

std::vector<DiscrepancyKernel> availableKernels() {
  std::vector<DiscrepancyKernel> ks;
  for (DiscrepancyKernel k : {DiscrepancyKernel::Auto, DiscrepancyKernel::Scalar, DiscrepancyKernel::Sse4,
                              DiscrepancyKernel::Avx2, DiscrepancyKernel::Avx512, DiscrepancyKernel::Log1p})
    if (kernelAvailable(k)) ks.push_back(k);
  return ks;
}

class PairSumPerKernel : public ::testing::TestWithParam<DiscrepancyKernel> {};
INSTANTIATE_TEST_SUITE_P(Kernels, PairSumPerKernel, ::testing::ValuesIn(availableKernels()),
                         [](const auto& info) { return std::string(toString(info.param)); });

constexpr PairKernel kPairKernels[] = {PairKernel::CuiFreeden, PairKernel::Distance};

// Sizes around the SIMD widths and the tile width; relative error against the long-double sum.
TEST_P(PairSumPerKernel, MatchesLongDoubleReference) {
  const DiscrepancyOptions opt{GetParam(), true};
  for (int n : {1, 2, 3, 7, 9, 17, 96, 511, 513, 1100}) {
    for (int set = 0; set < 2; ++set) {
      const auto pts = set == 0 ? randomSphere(n, 2000 + n) : fibonacci(n);
      const std::vector<double> unit, equal(size_t(n), 1.0 / n), distinct = distinctWeights(n, 77 + n);
      for (PairKernel k : kPairKernels)
        for (const auto* w : {&unit, &equal, &distinct}) {
          // The O(N^2) long-double reference does not depend on the SIMD target: computed once.
          static std::map<std::tuple<int, int, int, int>, long double> cache;
          const int weightCase = w == &unit ? 0 : w == &equal ? 1 : 2;
          const auto key = std::make_tuple(n, set, int(k), weightCase);
          auto it = cache.find(key);
          if (it == cache.end()) it = cache.emplace(key, pairSumReference(pts, *w, k)).first;
          const long double ref = it->second;
          const double got = pairSum(pts, *w, k, opt);
          if (n == 1 && k == PairKernel::Distance) {
            EXPECT_EQ(got, 0.0);  // the diagonal of the distance kernel is exactly 0
            continue;
          }
          EXPECT_LE(std::fabs(got - ref) / std::fabs(ref), 1e-12L)
              << toString(k) << " n=" << n << " weights=" << (weightCase == 0 ? "unit" : weightCase == 1 ? "equal" : "distinct")
              << " got=" << got << " ref=" << double(ref);
        }
    }
  }
}

// Mixed-sign weights can cancel, so the error is measured against the sum of |terms|.
TEST_P(PairSumPerKernel, MixedSignWeightsMatchReference) {
  const DiscrepancyOptions opt{GetParam(), true};
  const auto pts = randomSphere(700, 5);
  auto w = distinctWeights(700, 6);
  for (size_t i = 0; i < w.size(); i += 3) w[i] = -w[i];
  std::vector<double> absW(w.size());
  for (size_t i = 0; i < w.size(); ++i) absW[i] = std::fabs(w[i]);
  for (PairKernel k : kPairKernels) {
    // |K| <= 1 on [-1, 1] for Cui-Freeden, 0 <= d <= 2: (sum |w|)^2 bounds sum |terms|.
    long double scale = 0;
    for (double v : absW) scale += v;
    scale = scale * scale * (k == PairKernel::Distance ? 2 : 1);
    const long double ref = pairSumReference(pts, w, k);
    EXPECT_LE(std::fabs(pairSum(pts, w, k, opt) - ref) / scale, 1e-14L) << toString(k);
  }
}

TEST_P(PairSumPerKernel, IntegerWeightsEqualRepeatedPoints) {
  // Weight m on a point is the same as m copies of it (the copies add pairs at distance 0). The
  // weighted sum goes through the per-pair kernels, the repeated set through the product algorithm.
  const DiscrepancyOptions opt{GetParam(), true};
  const auto base = fibonacci(333);
  std::vector<double> w;
  std::vector<Vec3> repeated;
  for (size_t i = 0; i < base.size(); ++i) {
    const int m = 1 + int(i % 3);
    w.push_back(m);
    repeated.insert(repeated.end(), size_t(m), base[i]);
  }
  for (PairKernel k : kPairKernels) {
    const double a = pairSum(base, w, k, opt), b = pairSum(repeated, {}, k, opt);
    EXPECT_NEAR(a / b, 1.0, 1e-12) << toString(k);
  }
}

// Several kernels and vectors in one call: 6 distinct vectors (two passes of up to 4 slots), a
// repeated one, constant ones and unit weights, kernels in either order. Each sum is formed in the
// same order whatever the grouping, so it equals the single-sum call bit for bit.
TEST_P(PairSumPerKernel, SeveralSumsInOnePassEqualSingleSums) {
  const DiscrepancyOptions opt{GetParam(), true};
  const int n = 1030;
  const auto pts = randomSphere(n, 31);
  std::vector<std::vector<double>> ws;
  for (int q = 0; q < 6; ++q) ws.push_back(distinctWeights(n, 400 + q));
  ws.push_back(ws[2]);
  ws.push_back(std::vector<double>(size_t(n), 1.0 / n));
  ws.push_back(std::vector<double>(size_t(n), 0.75));
  for (size_t i = 0; i < ws[5].size(); i += 4) ws[5][i] = -ws[5][i];
  std::vector<std::span<const double>> spans(ws.begin(), ws.end());
  spans.push_back({});  // unit weights
  for (const std::vector<PairKernel>& ks : {std::vector<PairKernel>{PairKernel::Distance, PairKernel::CuiFreeden},
                                            std::vector<PairKernel>{PairKernel::CuiFreeden}}) {
    const auto all = pairSums(pts, spans, ks, opt);
    ASSERT_EQ(all.size(), ks.size());
    for (size_t a = 0; a < ks.size(); ++a) {
      ASSERT_EQ(all[a].size(), spans.size());
      for (size_t q = 0; q < spans.size(); ++q)
        EXPECT_EQ(all[a][q], pairSum(pts, spans[q], ks[a], opt)) << toString(ks[a]) << " q=" << q;
    }
  }
  // Against the reference (sum of |terms| as the scale, since vector 5 has mixed signs).
  const PairKernel both[] = {PairKernel::CuiFreeden, PairKernel::Distance};
  const auto all = pairSums(pts, spans, both, opt);
  for (size_t q : {size_t(0), size_t(5), size_t(7)})
    for (size_t a = 0; a < 2; ++a) {
      long double scale = 0;
      for (double v : ws[q]) scale += std::fabs(v);
      scale *= scale * (a == 1 ? 2 : 1);
      EXPECT_LE(std::fabs(all[a][q] - pairSumReference(pts, ws[q], both[a])) / scale, 1e-14L) << a << " q=" << q;
    }
  // Serial and parallel runs give the same bits.
  EXPECT_EQ(all, pairSums(pts, spans, both, {GetParam(), false}));
}

// The tiles' division-free ln(1 + d/2) on every SIMD target against log1pl, in ulps of the result
// (< 1 ulp with FMA):
// random d in [0, 2], the bin edges of its table (1 + d/2 = 1 + k/128), tiny d, and d slightly above
// 2 (renormalized antipodes).
TEST(PairSum, TileLog1pIsWithinOneUlp) {
  std::vector<double> d;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 2);
  for (int k = 0; k < 200000; ++k) d.push_back(u(rng));
  for (int k = 0; k <= 128; ++k) {
    double e = 2 * (k / 128.0);
    for (int s = 0; s < 4; ++s) {
      d.push_back(e);
      e = std::nextafter(e, 0.0);
    }
    d.push_back(std::nextafter(2 * (k / 128.0), 3.0));
  }
  for (double t = 1e-300; t < 1e-2; t *= 1.7) d.push_back(t);
  d.push_back(2.0);
  d.push_back(std::nextafter(2.0, 3.0));
  d.push_back(2.0 + 8e-16);
  for (auto t : {detail::SimdTarget::Best, detail::SimdTarget::Sse4, detail::SimdTarget::Avx2,
                 detail::SimdTarget::Avx512}) {
    if (!detail::simdAvailable(t)) continue;
    std::vector<double> got(d.size());
    detail::simdLog1pHalf(d.data(), got.data(), int(d.size()), t);
    double worst = 0;
    for (size_t k = 0; k < d.size(); ++k) {
      const long double ref = std::log1p(0.5L * d[k]);
      const double r = double(ref);
      const double ulp = std::nextafter(std::fabs(r), 1e300) - std::fabs(r);
      worst = std::max(worst, double(std::fabs(got[k] - ref) / ulp));
    }
    // Without FMA (SSE4) r = invc u + (invc - 1) and the polynomial round twice per step.
    const bool fma = std::string(detail::simdTargetName(t)) != "SSE4";
    EXPECT_LT(worst, fma ? 1.0 : 1.5) << detail::simdTargetName(t);
    std::vector<double> zero{0.0}, z(1);
    detail::simdLog1pHalf(zero.data(), z.data(), 1, t);
    EXPECT_EQ(z[0], 0.0);
    std::printf("[ info ] tile log1p on %s: max error %.3f ulp over %zu arguments\n", detail::simdTargetName(t), worst,
                d.size());
  }
}

TEST(PairSum, UnitWeightsGiveTheDiscrepancySum) {
  const auto pts = randomSphere(2049, 9);
  const double s = pairSum(pts, {}, PairKernel::CuiFreeden);
  EXPECT_EQ(s, discrepancyKernelSum(pts));
  const double n = double(pts.size());
  EXPECT_NEAR(std::sqrt(s / (n * n)) * kDiscrepancyOnePoint / sph::discrepancy(pts), 1.0, 1e-15);
  // Equal weights c: c^2 times the unit sum.
  const std::vector<double> c(pts.size(), 0.25);
  EXPECT_NEAR(pairSum(pts, c, PairKernel::CuiFreeden) / s, 0.0625, 1e-16);
}

TEST(PairSum, ClosedForms) {
  const std::vector<Vec3> pair = {{0, 0, 1}, {0, 0, -1}};
  // Antipodes: d = 2, K = 1 - 2 ln 2.
  EXPECT_NEAR(pairSum(pair, {}, PairKernel::Distance), 4.0, 1e-15);
  EXPECT_NEAR(pairSum(pair, {}, PairKernel::CuiFreeden), 2 + 2 * (1 - 2 * std::log(2.0)), 1e-15);
  const std::vector<double> w = {0.5, 3.0};
  EXPECT_NEAR(pairSum(pair, w, PairKernel::Distance), 2 * 0.5 * 3.0 * 2, 1e-15);
  EXPECT_NEAR(pairSum(pair, w, PairKernel::CuiFreeden),
              0.25 + 9.0 + 2 * 1.5 * (1 - 2 * std::log(2.0)), 1e-14);
  // Octahedron: each vertex has 4 neighbours at distance sqrt 2 and one antipode at 2.
  const std::vector<Vec3> oct = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  EXPECT_NEAR(pairSum(oct, {}, PairKernel::Distance), 6 * (4 * std::sqrt(2.0) + 2), 1e-13);
}

// Stolarsky's invariance principle: (1/N^2) sum_ij |x_i - x_j| + 4 D_cap^2 = 4/3, so the mean
// distance never exceeds 4/3 (the mean over the uniform measure) and approaches it as the set
// fills the sphere; for spherical Fibonacci points the gap 4 D_cap^2 shrinks like N^{-3/2}.
TEST(PairSum, StolarskyMeanDistanceApproachesFourThirds) {
  double prevGap = 1;
  for (int n : {100, 800, 6400}) {
    const auto pts = fibonacci(n);
    const double mean = pairSum(pts, {}, PairKernel::Distance) / (double(n) * n);
    const double gap = 4.0 / 3.0 - mean;
    EXPECT_GT(gap, 0) << "n=" << n;
    EXPECT_LT(gap, prevGap / 16) << "n=" << n;  // 8x more points: 8^{1.5} = 22.6x smaller
    prevGap = gap;
  }
  // Half the sphere is far from uniform: the gap is large.
  std::vector<Vec3> half = fibonacci(800);
  for (Vec3& p : half) p.z = std::fabs(p.z);
  EXPECT_GT(4.0 / 3.0 - pairSum(half, {}, PairKernel::Distance) / (800.0 * 800.0), 0.05);
}

TEST(PairSum, WeightScalingAndDeterministicThreading) {
  const auto pts = randomSphere(3001, 12);
  const auto w = distinctWeights(3001, 13);
  std::vector<double> w3(w.size());
  for (size_t i = 0; i < w.size(); ++i) w3[i] = 3 * w[i];
  for (PairKernel k : kPairKernels) {
    const double par = pairSum(pts, w, k, {DiscrepancyKernel::Auto, true});
    EXPECT_EQ(par, pairSum(pts, w, k, {DiscrepancyKernel::Auto, false})) << toString(k);
    EXPECT_NEAR(pairSum(pts, w3, k) / par, 9.0, 9e-13) << toString(k);
    EXPECT_NEAR(pairSum(pts, w, k, {DiscrepancyKernel::Scalar, false}) / par, 1.0, 1e-13) << toString(k);
  }
}

TEST(PairSum, RejectsBadInput) {
  const auto pts = randomSphere(10, 3);
  auto expectMessage = [&](std::span<const Vec3> p, std::span<const double> w, const std::string& what) {
    for (PairKernel k : kPairKernels) {
      try {
        pairSum(p, w, k);
        ADD_FAILURE() << "accepted: " << what;
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
      }
      EXPECT_THROW(pairSumReference(p, w, k), std::invalid_argument);
    }
  };
  expectMessage(pts, std::vector<double>(9, 1.0), "9 weights for 10 points");
  {
    const std::vector<double> good(10, 1.0), shortW(9, 1.0);
    const std::span<const double> ws[] = {good, shortW};
    const PairKernel ks[] = {PairKernel::CuiFreeden};
    EXPECT_THROW(pairSums(pts, ws, ks), std::invalid_argument);
  }
  std::vector<double> w(10, 1.0);
  w[4] = std::numeric_limits<double>::quiet_NaN();
  expectMessage(pts, w, "weight 4 is not finite");
  w[4] = std::numeric_limits<double>::infinity();
  expectMessage(pts, w, "weight 4 is not finite");
  auto bad = pts;
  bad[7] = {0, 0, 0};
  expectMessage(bad, {}, "point 7 is the zero vector");
  expectMessage(std::vector<Vec3>{}, {}, "empty");
  EXPECT_EQ(toString(PairKernel::CuiFreeden), "cui-freeden");
  EXPECT_EQ(toString(PairKernel::Distance), "distance");
}

}  // namespace
}  // namespace sph::test::discrepancy
