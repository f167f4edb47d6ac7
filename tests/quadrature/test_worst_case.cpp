// Worst-case errors: the fused and separate pair-sum passes against the reference, the paper's D(N), weighted vs equal
// rules, the spectral vs kernel forms of the truncated error, and reference values of the cosine paradox.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "discrepancy/cap.h"
#include "discrepancy/worst_case.h"
#include "tools/quadrature/experiments.h"
#include "discrepancy/discrepancy.h"
#include "samplers/pointset.h"
#include "samplers/registry.h"
#include "tests/quadrature/gauss_legendre.h"
#include "tests/support/support.h"

namespace sph::test::quadrature {
using namespace sph::disc;
namespace {
using sph::test::support::kPi;

std::vector<Vec3> iid(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i) p.push_back(normalize(Vec3{g(rng), g(rng), g(rng)}));
  return p;
}

TEST(PairSums, FusedAndSeparatePassesMatchLongDoubleReference) {
  const auto p = iid(700, 3);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0.2, 2);
  std::vector<std::vector<double>> ws{equalWeights(p.size()), std::vector<double>(p.size()), std::vector<double>(p.size())};
  for (size_t i = 0; i < p.size(); ++i) ws[1][i] = u(rng) / 700, ws[2][i] = -u(rng) / 700;
  const auto fused = pairSumsBothKernels(p, ws, PairPasses::Fused);
  const auto separate = pairSumsBothKernels(p, ws, PairPasses::Separate);
  for (BaseKernel k : {BaseKernel::CuiFreeden, BaseKernel::Distance}) {
    const auto& f = k == BaseKernel::CuiFreeden ? fused.cuiFreeden : fused.distance;
    const auto& s = k == BaseKernel::CuiFreeden ? separate.cuiFreeden : separate.distance;
    const auto one = pairSums(p, ws, k);
    for (size_t q = 0; q < ws.size(); ++q) {
      const long double ref = pairSumReference(p, ws[q], k);
      EXPECT_NEAR(f[q], double(ref), 1e-12 * std::fabs(double(ref)) + 1e-17) << toString(k) << " q=" << q;
      EXPECT_NEAR(s[q], double(ref), 1e-12 * std::fabs(double(ref)) + 1e-17) << toString(k) << " q=" << q;
      // Each sum has the same tile and task order in every grouping: the same bits.
      EXPECT_EQ(f[q], s[q]) << toString(k) << " q=" << q;
      EXPECT_EQ(one[q], f[q]) << toString(k) << " q=" << q;
    }
  }
  // Equal weights, Cui-Freeden: the D(N) engine's S / N^2.
  const double eng = discrepancyKernelSum(p) / (700.0 * 700.0);
  EXPECT_NEAR(fused.cuiFreeden[0], eng, 1e-17);
  EXPECT_NEAR(pairSum(p, ws[0], BaseKernel::CuiFreeden), eng, 1e-17);
}

TEST(WorstCase, SphereEqualIsSqrtFourPiTimesPaperD) {
  for (const char* m : {"fibonacci", "tri-sep", "cosine"}) {
    const auto p = generatePoints(m, "halton", 768, 0, Domain::Sphere);
    const auto w = equalWeights(p.size());
    // The long-double reference pair sum (not the engine) on this path: an independent computation of D(N).
    const double pair = double(pairSumReference(p, w, BaseKernel::CuiFreeden));
    const WorstCase wc = worstCaseFromTerms(kernelTerms(p, w, Measure::Sphere, BaseKernel::CuiFreeden, pair));
    EXPECT_NEAR(wc.wce, std::sqrt(4 * kPi) * discrepancy(p), 1e-12) << m;
    EXPECT_NEAR(wc.D, discrepancy(p), 1e-12) << m;
  }
}

TEST(WorstCase, WeightedAndEqualRulesAgreeOnUniformSets) {
  // Uniform methods: w_i = rho_mu / (N p) = 1/N exactly where mu matches the method's domain.
  const auto ps = generatePoints("uniform", "mt19937", 500, 1, Domain::Sphere);
  const auto ph = generatePoints("quad-sep-ea", "halton", 384, 0, Domain::Hemisphere);
  const auto ws = pdfWeights(ps, Measure::Sphere, findMethod("uniform"), Domain::Sphere);
  const auto wh = pdfWeights(ph, Measure::Hemisphere, findMethod("quad-sep-ea"), Domain::Hemisphere);
  EXPECT_NEAR(worstCase(ps, ws, Measure::Sphere).wce, worstCase(ps, equalWeights(ps.size()), Measure::Sphere).wce, 1e-13);
  EXPECT_NEAR(worstCase(ph, wh, Measure::Hemisphere).wce, worstCase(ph, equalWeights(ph.size()), Measure::Hemisphere).wce,
              1e-13);
  EXPECT_NEAR(capDiscrepancy2(ph, wh, Measure::Hemisphere), capDiscrepancy2(ph, equalWeights(ph.size()), Measure::Hemisphere),
              1e-14);
  // Cosine sampling scored against the cosine measure: pdf weights are 1/N as well.
  const auto pc = generatePoints("cosine", "halton", 384, 0, Domain::Hemisphere);
  const auto wc = pdfWeights(pc, Measure::Cosine, findMethod("cosine"), Domain::Hemisphere);
  for (double v : wc) EXPECT_NEAR(v * 384, 1.0, 1e-12);
}

TEST(WorstCase, ReferenceValuesOfTheParadox) {
  // Cosine-weighted Halton points: wce ~0.48 against the sphere, 0.033 -> 0.0079 against the cosine
  // measure; uniform hemisphere points 0.035 -> 0.0081 against the hemisphere, ~0.155 against cosine.
  auto wce = [](const char* m, int n, Measure mu) {
    const auto p = generatePoints(m, "halton", n, 0, Domain::Hemisphere);
    return worstCase(p, equalWeights(p.size()), mu).wce;
  };
  EXPECT_NEAR(wce("cosine", 768, Measure::Sphere), 0.48, 0.01);
  EXPECT_NEAR(wce("cosine", 96, Measure::Cosine), 0.033, 0.001);
  EXPECT_NEAR(wce("cosine", 768, Measure::Cosine), 0.0079, 0.0002);
  EXPECT_NEAR(wce("uniform", 96, Measure::Hemisphere), 0.035, 0.001);
  EXPECT_NEAR(wce("uniform", 768, Measure::Hemisphere), 0.0081, 0.0002);
  EXPECT_NEAR(wce("uniform", 768, Measure::Cosine), 0.155, 0.01);
}

TEST(WorstCase, StolarskyEqualSphereMatchesGeneralForm) {
  const auto p = generatePoints("fibonacci", "halton", 1000, 0, Domain::Sphere);
  EXPECT_NEAR(capDiscrepancy2(p, equalWeights(p.size()), Measure::Sphere), stolarskyCap2(p), 1e-15);
  // N copies of one point: mean distance 0, D_cap^2 = 1/3.
  const std::vector<Vec3> one(50, Vec3{0, 0, 1});
  EXPECT_NEAR(stolarskyCap2(one), 1.0 / 3.0, 1e-15);
}

TEST(WorstCase, TruncatedSpectralEqualsKernelForm) {
  const auto p = generatePoints("tri-sep", "sobol-owen", 384, 0, Domain::Hemisphere);
  const Method& m = findMethod("tri-sep");
  for (Measure mu : {Measure::Sphere, Measure::Hemisphere, Measure::Cosine}) {
    const auto w = mu == Measure::Sphere ? equalWeights(p.size()) : pdfWeights(p, mu, m, Domain::Hemisphere);
    for (int L : {0, 3, 16}) {
      const double spec = quad::truncatedWce2Spectral(quad::harmonicErrors(p, w, mu, L), L);
      const double kern = quad::truncatedWce2Kernel(p, w, mu, L);
      EXPECT_NEAR(spec, kern, 1e-12 + 1e-10 * kern) << toString(mu) << " L=" << L;
    }
    // The truncation converges to the full worst-case error (tail of sum 1/(n(n+1)) terms).
    const double full = worstCase(p, w, mu).wce2;
    const double l120 = quad::truncatedWce2Spectral(quad::harmonicErrors(p, w, mu, 120), 120);
    EXPECT_LT(l120, full * 1.0000001) << toString(mu);
    EXPECT_GT(l120, 0.8 * full) << toString(mu);
  }
}

TEST(Harmonics, OrthonormalOnTheSphere) {
  const int L = 8;
  const quad::HarmonicBasis b(L);
  const size_t nh = b.size();
  std::vector<double> gram(nh * nh, 0.0), y(nh);
  // Gauss-Legendre in z (40 nodes) x uniform in phi (40): exact for degree <= 2L.
  const int nz = 40, nphi = 40;
  std::vector<double> x, w;
  sph::test::quadrature::gaussLegendre(nz, x, w);
  for (int i = 0; i < nz; ++i)
    for (int j = 0; j < nphi; ++j) {
      const double phi = 2 * kPi * j / nphi, r = std::sqrt(1 - x[i] * x[i]);
      b.eval({r * std::cos(phi), r * std::sin(phi), x[i]}, y.data());
      for (size_t a = 0; a < nh; ++a)
        for (size_t c = 0; c < nh; ++c) gram[a * nh + c] += w[i] * (2 * kPi / nphi) * y[a] * y[c];
    }
  for (size_t a = 0; a < nh; ++a)
    for (size_t c = 0; c < nh; ++c) EXPECT_NEAR(gram[a * nh + c], a == c ? 1.0 : 0.0, 1e-12) << a << "," << c;
}

TEST(Weights, BadInputIsRejected) {
  const std::vector<Vec3> bad{{0, 0, 1}, {0.6, 0, 0.81}};
  EXPECT_THROW(worstCase(bad, equalWeights(2), Measure::Sphere), std::invalid_argument);
  const std::vector<Vec3> below{{0, 0, 1}, {0.6, 0, -0.8}};
  try {
    pdfWeights(below, Measure::Hemisphere, findMethod("cosine"), Domain::Hemisphere);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("point 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(pdfWeights(below, Measure::Sphere, findMethod("uniform"), Domain::Hemisphere), std::invalid_argument);
  EXPECT_THROW(parseMeasure("torus"), std::invalid_argument);
}

}  // namespace
}  // namespace sph::test::quadrature
