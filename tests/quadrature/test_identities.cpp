// The exact identities for very different point sets: E[GP error^2] = wce_L^2 and
// E[cap error^2] = D_cap^2 / 2. Fixed seeds (deterministic); a correct implementation passes each
// check with probability > 0.999 (GP: chi-square with M degrees of freedom, 3.5 standard errors;
// caps: 4 empirical standard errors). A wrong potential, weight, constant or factor 2 moves the
// ratio by far more (e.g. a missing -2 sum w U term changes wce^2 by O(1)).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "discrepancy/cap.h"
#include "discrepancy/worst_case.h"
#include "tools/quadrature/experiments.h"
#include "samplers/pointset.h"
#include "samplers/registry.h"

namespace sph::test::quadrature {
using namespace sph::quad;
namespace {
using disc::Measure;

struct Set {
  const char* name;
  std::vector<Vec3> pts;
  Measure mu;
  const char* pdfMethod;  // nullptr: equal weights
  Domain domain;
};

std::vector<Set> sets() {
  std::vector<Vec3> iid(400);
  std::mt19937_64 rng(99);
  std::normal_distribution<double> g;
  for (Vec3& v : iid) v = normalize(Vec3{g(rng), g(rng), g(rng)});
  return {
      {"iid sphere, equal", iid, Measure::Sphere, nullptr, Domain::Sphere},
      {"fibonacci sphere, equal", generatePoints("fibonacci", "halton", 500, 0, Domain::Sphere), Measure::Sphere, nullptr,
       Domain::Sphere},
      {"tri-sep (plateaued paper map), equal", generatePoints("tri-sep", "halton", 768, 0, Domain::Sphere), Measure::Sphere,
       nullptr, Domain::Sphere},
      {"tri-sep, pdf weights", generatePoints("tri-sep", "halton", 768, 0, Domain::Sphere), Measure::Sphere, "tri-sep",
       Domain::Sphere},
      {"cosine hemisphere set vs sphere, equal", generatePoints("cosine", "halton", 384, 0, Domain::Hemisphere),
       Measure::Sphere, nullptr, Domain::Hemisphere},
      {"cosine hemisphere set vs cosine, pdf", generatePoints("cosine", "halton", 384, 0, Domain::Hemisphere), Measure::Cosine,
       "cosine", Domain::Hemisphere},
      {"uniform hemisphere set vs cosine, pdf", generatePoints("uniform", "mt19937", 384, 3, Domain::Hemisphere),
       Measure::Cosine, "uniform", Domain::Hemisphere},
      {"quad-sep hemisphere set vs hemisphere, pdf", generatePoints("quad-sep", "sobol-owen", 384, 0, Domain::Hemisphere),
       Measure::Hemisphere, "quad-sep", Domain::Hemisphere},
  };
}

std::vector<double> weights(const Set& s) {
  return s.pdfMethod ? disc::pdfWeights(s.pts, s.mu, findMethod(s.pdfMethod), s.domain) : disc::equalWeights(s.pts.size());
}

TEST(Identities, GaussianProcessMeanSquaredErrorIsTruncatedWce) {
  const int M = 4000, L = 20;
  uint64_t seed = 7;
  for (const Set& s : sets()) {
    const auto w = weights(s);
    const GpResult r = gpExperiment(harmonicErrors(s.pts, w, s.mu, L), L, M, seed++);
    EXPECT_NEAR(r.ratio, 1.0, 3.5 * r.ratioSe) << s.name << " mse=" << r.mse << " wce_L^2=" << r.wce2;
    // The kernel side computed independently (O(N^2 L) Legendre kernel, potentials, constant).
    EXPECT_NEAR(truncatedWce2Kernel(s.pts, w, s.mu, L), r.wce2, 1e-10 * r.wce2 + 1e-14) << s.name;
  }
}

TEST(Identities, CapMeanSquaredErrorIsHalfStolarskyCapDiscrepancy) {
  const int M = 40000;
  uint64_t seed = 70;
  for (const Set& s : sets()) {
    const auto w = weights(s);
    const CapResult r = capExperiment(s.pts, w, s.mu, M, seed++);
    EXPECT_NEAR(r.ratio, 1.0, 4 * r.ratioSe) << s.name << " mse=" << r.mse << " D_cap^2/2=" << r.dcap2 / 2;
    EXPECT_LT(r.ratioSe, 0.05) << s.name;  // the check is informative
  }
}

}  // namespace
}  // namespace sph::test::quadrature
