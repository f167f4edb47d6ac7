// Exactness of the discrepancy engine: long-double reference, closed forms, invariances, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "discrepancy/discrepancy.h"
#include "tests/discrepancy/test_points.h"

namespace sph::test::discrepancy {
namespace {

using sph::test::discrepancy::fibonacci;
using sph::test::discrepancy::randomSphere;

std::vector<DiscrepancyKernel> availableKernels() {
  std::vector<DiscrepancyKernel> ks;
  for (DiscrepancyKernel k : {DiscrepancyKernel::Auto, DiscrepancyKernel::Scalar, DiscrepancyKernel::Sse4,
                              DiscrepancyKernel::Avx2, DiscrepancyKernel::Avx512, DiscrepancyKernel::Log1p})
    if (kernelAvailable(k)) ks.push_back(k);
  return ks;
}

class PerKernel : public ::testing::TestWithParam<DiscrepancyKernel> {};
INSTANTIATE_TEST_SUITE_P(Kernels, PerKernel, ::testing::ValuesIn(availableKernels()),
                         [](const auto& info) {
                           return std::string(toString(info.param));
                         });

// Sizes around the SIMD widths (4, 8, 16) and the tile width (512).
TEST_P(PerKernel, MatchesLongDoubleReference) {
  const DiscrepancyOptions opt{GetParam(), true};
  for (int n : {1, 2, 3, 7, 8, 9, 15, 16, 17, 33, 96, 511, 512, 513, 1100}) {
    for (const auto& pts : {randomSphere(n, 1000 + n), fibonacci(n)}) {
      const long double ref = discrepancyReference(pts);
      const double d = sph::discrepancy(pts, opt);
      EXPECT_LE(std::fabs(d - ref) / ref, 1e-12L) << "n=" << n << " D=" << d << " ref=" << double(ref);
    }
  }
}

// Clustered points (pairwise distances ~1e-7): the difference form keeps them exact.
TEST_P(PerKernel, NearDuplicatesMatchReference) {
  const DiscrepancyOptions opt{GetParam(), true};
  auto base = randomSphere(300, 7);
  std::vector<Vec3> pts;
  std::mt19937_64 rng(8);
  std::normal_distribution<double> g;
  for (const Vec3& b : base)
    for (int k = 0; k < 3; ++k) pts.push_back(b + 1e-7 * Vec3{g(rng), g(rng), g(rng)});
  const long double ref = discrepancyReference(pts);
  EXPECT_LE(std::fabs(sph::discrepancy(pts, opt) - ref) / ref, 1e-12L);
}

TEST_P(PerKernel, OnePointRepeatedIsExactlyOneOverTwoSqrtPi) {
  const DiscrepancyOptions opt{GetParam(), true};
  for (int n : {1, 2, 5, 96, 1000, 4099}) {
    std::vector<Vec3> pts(static_cast<size_t>(n), normalize(Vec3{0.3, -0.5, 0.8}));
    EXPECT_EQ(sph::discrepancy(pts, opt), kDiscrepancyOnePoint) << "n=" << n;
  }
  EXPECT_DOUBLE_EQ(kDiscrepancyOnePoint, 0.5 / std::sqrt(std::numbers::pi));
}

TEST_P(PerKernel, AntipodalPairAndOctahedronClosedForms) {
  const DiscrepancyOptions opt{GetParam(), true};
  const double c = kDiscrepancyOnePoint;
  // N = 2 antipodes: S = 2 + 2 (1 - 2 ln 2).
  const std::vector<Vec3> pair = {{0, 0, 1}, {0, 0, -1}};
  EXPECT_NEAR(sph::discrepancy(pair, opt), c * std::sqrt((4 - 4 * std::log(2.0)) / 4), 1e-15);
  // Octahedron: each vertex has 4 neighbours at distance sqrt 2 and one antipode.
  const std::vector<Vec3> oct = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const double s = 6 + 6 * (4 * (1 - 2 * std::log1p(std::sqrt(0.5))) + (1 - 2 * std::log(2.0)));
  EXPECT_NEAR(sph::discrepancy(oct, opt), c * std::sqrt(s / 36), 1e-15);
}

// Duplicating every point k times leaves D unchanged (S scales by k^2, N^2 by k^2).
TEST_P(PerKernel, DuplicatesLeaveDUnchanged) {
  const DiscrepancyOptions opt{GetParam(), true};
  const auto base = fibonacci(700);
  std::vector<Vec3> twice = base, thrice;
  twice.insert(twice.end(), base.begin(), base.end());
  for (const Vec3& p : base) thrice.insert(thrice.end(), 3, p);
  const double d = sph::discrepancy(base, opt);
  EXPECT_NEAR(sph::discrepancy(twice, opt) / d, 1.0, 1e-12);
  EXPECT_NEAR(sph::discrepancy(thrice, opt) / d, 1.0, 1e-12);
}

TEST_P(PerKernel, InputsAreRenormalized) {
  const DiscrepancyOptions opt{GetParam(), true};
  auto pts = randomSphere(257, 3);
  const double d = sph::discrepancy(pts, opt);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> len(1e-3, 1e3);
  for (Vec3& p : pts) p = len(rng) * p;
  EXPECT_NEAR(sph::discrepancy(pts, opt) / d, 1.0, 1e-13);
}

TEST(Discrepancy, KernelsAgreeAndThreadingIsDeterministic) {
  const auto pts = randomSphere(5003, 11);
  const double ref = sph::discrepancy(pts, {DiscrepancyKernel::Scalar, false});
  for (DiscrepancyKernel k : availableKernels()) {
    const double par = sph::discrepancy(pts, {k, true}), seq = sph::discrepancy(pts, {k, false});
    EXPECT_EQ(par, seq) << toString(k);  // fixed task decomposition and summation order
    EXPECT_NEAR(par / ref, 1.0, 1e-13) << toString(k);
  }
  EXPECT_NEAR(discrepancyPlainLoop(pts) / ref, 1.0, 1e-10);
}

TEST(Discrepancy, RotationInvariant) {
  const auto pts = fibonacci(2000);
  const double a = 0.7, b = -1.3;
  std::vector<Vec3> rot;
  for (const Vec3& p : pts) {
    const Vec3 q{std::cos(a) * p.x - std::sin(a) * p.y, std::sin(a) * p.x + std::cos(a) * p.y, p.z};
    rot.push_back({q.x, std::cos(b) * q.y - std::sin(b) * q.z, std::sin(b) * q.y + std::cos(b) * q.z});
  }
  EXPECT_NEAR(sph::discrepancy(rot) / sph::discrepancy(pts), 1.0, 1e-10);
}

TEST(Discrepancy, RejectsBadInput) {
  EXPECT_THROW(sph::discrepancy(std::vector<Vec3>{}), std::invalid_argument);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (double bad : {nan, inf, -inf})
    for (int c = 0; c < 3; ++c) {
      auto pts = randomSphere(20, 5);
      pts[13][c] = bad;
      try {
        sph::discrepancy(pts);
        ADD_FAILURE() << "accepted a non-finite coordinate";
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("point 13"), std::string::npos) << e.what();
      }
      EXPECT_THROW(discrepancyReference(pts), std::invalid_argument);
      EXPECT_THROW(discrepancyPlainLoop(pts), std::invalid_argument);
    }
  auto pts = randomSphere(5, 6);
  pts[2] = {0, 0, 0};
  EXPECT_THROW(sph::discrepancy(pts), std::invalid_argument);
  EXPECT_THROW(parseDiscrepancyKernel("sse9"), std::invalid_argument);
  EXPECT_EQ(parseDiscrepancyKernel("log1p"), DiscrepancyKernel::Log1p);
  EXPECT_EQ(parseDiscrepancyKernel("avx512"), DiscrepancyKernel::Avx512);
}

TEST(Discrepancy, TinyCoordinatesDoNotUnderflow) {
  // Renormalization uses hypot, so vectors of length ~1e-300 are still valid directions.
  const auto pts = randomSphere(40, 9);
  std::vector<Vec3> tiny;
  for (const Vec3& p : pts) tiny.push_back(1e-300 * p);
  EXPECT_NEAR(sph::discrepancy(tiny) / sph::discrepancy(pts), 1.0, 1e-13);
}

}  // namespace
}  // namespace sph::test::discrepancy
