// Self-tests of the chi-square framework: the distribution tail against tabulated values, the
// cubature against closed forms (smooth, singular and discontinuous pdfs), and the test itself
// against samplers that are right, slightly wrong, or wrong in the bookkeeping.
#include "tests/common/chi2.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include "tests/support/support.h"

namespace sph::test::common {
using sph::Vec3;
namespace c2 = sph::test::common;

namespace {
using sph::test::support::kPi;

// Independent reference generator for the tests (not the library under test).
struct Rng {
  std::mt19937_64 e;
  explicit Rng(uint64_t seed) : e(seed) {}
  double operator()() { return double(e() >> 11) * 0x1.0p-53; }
};

Vec3 uniformSphere(double u, double v) {
  const double z = 1 - 2 * u, s = std::sqrt(std::max(0.0, 1 - z * z));
  return {s * std::cos(2 * kPi * v), s * std::sin(2 * kPi * v), z};
}
Vec3 cosineHemisphere(double u, double v) {
  const double z = std::sqrt(1 - u), s = std::sqrt(u);
  return {s * std::cos(2 * kPi * v), s * std::sin(2 * kPi * v), z};
}
}  // namespace

TEST(Chi2Distribution, MatchesTabulatedQuantiles) {
  // Upper quantiles from standard chi-square tables.
  EXPECT_NEAR(c2::chiSquareSurvival(1, 3.841458820694124), 0.05, 1e-12);
  EXPECT_NEAR(c2::chiSquareSurvival(10, 23.209251158954356), 0.01, 1e-12);
  EXPECT_NEAR(c2::chiSquareSurvival(100, 135.80672317102676), 0.01, 1e-11);
  // dof 2: Q = exp(-x/2) exactly.
  EXPECT_NEAR(c2::chiSquareSurvival(2, 7.3), std::exp(-3.65), 1e-15);
  EXPECT_DOUBLE_EQ(c2::chiSquareSurvival(5, 0.0), 1.0);
  EXPECT_EQ(c2::chiSquareSurvival(5, INFINITY), 0.0);
}

TEST(Chi2Distribution, SidakCorrection) {
  EXPECT_NEAR(c2::sidak(0.01, 1), 0.01, 1e-16);
  EXPECT_NEAR(c2::sidak(0.01, 10), 1 - std::pow(0.99, 0.1), 1e-15);
  EXPECT_THROW(c2::sidak(0.0, 3), std::invalid_argument);
}

TEST(Chi2Integration, ConstantAndCosine) {
  EXPECT_NEAR(c2::integrate([](const Vec3&) { return 1 / (4 * kPi); }, c2::Region::Sphere), 1.0, 1e-12);
  EXPECT_NEAR(c2::integrate([](const Vec3& w) { return std::max(0.0, w.z) / kPi; }, c2::Region::Hemisphere),
              1.0, 1e-9);
}

TEST(Chi2Integration, SingularAtThePole) {
  // p = 1 / (4 pi sqrt(1 - z)) on the hemisphere: integral 1, unbounded at the pole.
  auto p = [](const Vec3& w) { return 1 / (4 * kPi * std::sqrt(std::max(1e-300, 1 - w.z))); };
  EXPECT_NEAR(c2::integrate(p, c2::Region::Hemisphere, 1e-10, 16, 32), 1.0, 1e-6);
}

TEST(Chi2Integration, DiscontinuousAcrossAGreatCircleNotOnBinEdges) {
  // Weight 1.5 on the side n.w > 0 and 0.5 on the other: integral 1 for any plane through 0.
  const Vec3 n = {0.3, -0.5, 0.81};
  auto p = [&](const Vec3& w) { return (sph::dot(n, w) > 0 ? 1.5 : 0.5) / (4 * kPi); };
  EXPECT_NEAR(c2::integrate(p, c2::Region::Sphere, 1e-8, 32, 64), 1.0, 1e-5);
}

TEST(Chi2Integration, BinsOfCellsAreEqualArea) {
  // Constant pdf: each of the T*P bins has probability 1/(T*P) (bins are uniform in cos theta).
  auto bins = c2::integrateBins([](const Vec3&) { return 1 / (2 * kPi); }, c2::Region::Hemisphere, 7, 13,
                                [](double) { return 1e-14; }, 100);
  for (double b : bins) EXPECT_NEAR(b, 1.0 / 91, 1e-14);
}

TEST(Chi2Binning, EdgesAndOutside) {
  EXPECT_EQ(c2::binOf({0, 0, 1}, c2::Region::Sphere, 4, 8), 3 * 8 + 0);
  EXPECT_EQ(c2::binOf({0, 0, -1}, c2::Region::Sphere, 4, 8), 0);
  EXPECT_EQ(c2::binOf({1, 0, 0}, c2::Region::Hemisphere, 4, 8), 0);
  EXPECT_EQ(c2::binOf({0, -1, 0}, c2::Region::Hemisphere, 4, 8), 6);  // phi = 270 deg
  EXPECT_EQ(c2::binOf({0, 0, -1e-9}, c2::Region::Hemisphere, 4, 8), -1);
}

TEST(Chi2Test, AcceptsCorrectUniformSphereSampler) {
  Rng rng(1);
  c2::Options o;
  o.samples = 400'000;
  auto r = c2::test([&](int64_t) { return c2::Sample{true, uniformSphere(rng(), rng())}; },
                    [](const Vec3&) { return 1 / (4 * kPi); }, o);
  EXPECT_TRUE(r.passed) << r.message;
  EXPECT_EQ(r.dof, 20 * 40 - 1);
}

TEST(Chi2Test, AcceptsCosineSamplerWithReportedPdf) {
  Rng rng(2);
  c2::Options o;
  o.region = c2::Region::Hemisphere;
  o.samples = 400'000;
  auto pdf = [](const Vec3& w) { return std::max(0.0, w.z) / kPi; };
  auto r = c2::test(
      [&](int64_t) {
        const Vec3 w = cosineHemisphere(rng(), rng());
        return c2::Sample{true, w, w.z / kPi};
      },
      pdf, o);
  EXPECT_TRUE(r.passed) << r.message;
  EXPECT_EQ(r.pdfMismatch, 0);
}

TEST(Chi2Test, RejectsCosineSamplesAgainstUniformPdf) {
  Rng rng(3);
  c2::Options o;
  o.region = c2::Region::Hemisphere;
  o.samples = 100'000;
  auto r = c2::test([&](int64_t) { return c2::Sample{true, cosineHemisphere(rng(), rng())}; },
                    [](const Vec3&) { return 1 / (2 * kPi); }, o);
  EXPECT_FALSE(r.passed) << r.message;
}

TEST(Chi2Test, RejectsAFivePercentTilt) {
  // Samples from p ~ (1 + 0.05 z) tested against the uniform pdf: the expected excess of the
  // statistic is N * E[(0.05 z)^2] = 833 over dof = 800 (standard deviation 40).
  Rng rng(4);
  c2::Options o;
  o.samples = 1'000'000;
  auto r = c2::test(
      [&](int64_t) {
        // Inverse CDF of z on [-1, 1] for density (1 + a z) / 2.
        const double a = 0.05, u = rng();
        const double z = (-1 + std::sqrt(1 - 2 * a + a * a + 4 * a * u)) / a;
        const double s = std::sqrt(std::max(0.0, 1 - z * z)), phi = 2 * kPi * rng();
        return c2::Sample{true, {s * std::cos(phi), s * std::sin(phi), z}};
      },
      [](const Vec3&) { return 1 / (4 * kPi); }, o);
  EXPECT_FALSE(r.passed) << r.message;
}

TEST(Chi2Test, FailuresAreAccountedByThePdfMass) {
  // 10% of the samples fail: correct when the pdf integrates to 0.9, wrong when it claims 1.
  c2::Options o;
  o.samples = 300'000;
  o.allowFailures = true;
  auto run = [&](double scale) {
    Rng rng(5);
    return c2::test(
        [&](int64_t) {
          if (rng() < 0.1) return c2::Sample{};
          return c2::Sample{true, uniformSphere(rng(), rng())};
        },
        [scale](const Vec3&) { return scale / (4 * kPi); }, o);
  };
  const auto good = run(0.9), bad = run(1.0);
  EXPECT_TRUE(good.passed) << good.message;
  EXPECT_NEAR(good.invalid, 30'000, 600);
  EXPECT_FALSE(bad.passed) << bad.message;
  o.allowFailures = false;
  Rng rng(5);
  const auto strict = c2::test(
      [&](int64_t) { return rng() < 0.1 ? c2::Sample{} : c2::Sample{true, uniformSphere(rng(), rng())}; },
      [](const Vec3&) { return 0.9 / (4 * kPi); }, o);
  EXPECT_FALSE(strict.passed) << "failures must fail when not allowed: " << strict.message;
}

TEST(Chi2Test, RejectsMismatchedReportedPdf) {
  Rng rng(6);
  c2::Options o;
  o.samples = 10'000;
  o.thetaBins = 4;
  o.phiBins = 4;
  auto r = c2::test(
      [&](int64_t) { return c2::Sample{true, uniformSphere(rng(), rng()), 1.001 / (4 * kPi)}; },
      [](const Vec3&) { return 1 / (4 * kPi); }, o);
  EXPECT_FALSE(r.passed) << r.message;
  EXPECT_EQ(r.pdfMismatch, 10'000);
}

TEST(Chi2Test, RejectsSamplesOutsideTheHemisphere) {
  Rng rng(7);
  c2::Options o;
  o.region = c2::Region::Hemisphere;
  o.samples = 50'000;
  o.allowFailures = true;  // even so, the out-of-region mass the pdf denies is caught
  auto r = c2::test([&](int64_t) { return c2::Sample{true, uniformSphere(rng(), rng())}; },
                    [](const Vec3& w) { return w.z >= 0 ? 1 / (2 * kPi) : 0.0; }, o);
  EXPECT_FALSE(r.passed) << r.message;
  EXPECT_GT(r.outside, 20'000);
}

TEST(Chi2Test, RejectsNonUnitDirections) {
  c2::Options o;
  o.samples = 1000;
  o.thetaBins = 2;
  o.phiBins = 2;
  auto r = c2::test([](int64_t) { return c2::Sample{true, {0, 0, 1.01}}; },
                    [](const Vec3&) { return 1 / (4 * kPi); }, o);
  EXPECT_FALSE(r.passed);
  EXPECT_EQ(r.malformed, 1000);
}

TEST(Chi2Integration, ExpectedCountsAreAccurateEnoughForTheStatistic) {
  // The bias the cubature adds to the statistic, sum (delta_b)^2 / E_b, must be far below the
  // statistic's standard deviation sqrt(2 dof) ~ 40: here it is required to be < 1.
  const Vec3 n = {0.3, -0.5, 0.81};
  auto p = [&](const Vec3& w) {
    const double base = (sph::dot(n, w) > 0 ? 1.5 : 0.5) / (4 * kPi);
    return base / std::sqrt(1 - w.z) * std::sqrt(2.0) / 2;  // also singular at +z
  };
  c2::Options o;
  o.samples = 1'000'000;
  const auto fast = c2::expectedProbabilities(p, o);
  const auto ref = c2::integrateBins(p, o.region, 20, 40, [](double) { return 2e-8; }, 200000);
  double bias = 0;
  for (size_t b = 0; b < ref.size(); ++b) {
    const double d = (fast[b] - ref[b]) * 1e6;
    bias += d * d / std::max(ref[b] * 1e6, 1e-3);
  }
  EXPECT_LT(bias, 1.0);
}

}  // namespace sph::test::common
