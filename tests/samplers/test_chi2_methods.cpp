// Chi-square tests (tests/common/chi2.h) of every registry method on both domains:
//  - MatchesPdf: samples of sets (fresh iid points per sample, random slot offset, random sample
//    index, several set sizes and both fills) follow pdf(); the marginal the renderer relies on.
//  - Uniformity: methods claiming uniform() pass against the constant density; every other
//    method (the paper's maps included) is REJECTED against it; the test documents that the
//    paper's "uniform separation" maps are not uniform.
//  - WithGenerators: sets built from each registry generator's independent streams (the
//    renderer's use: one stream per pixel and dimension) follow pdf().
// Significance: alpha = 0.01 for each family, Sidak-corrected over the family's tests. Seeds are
// fixed, so every outcome is deterministic.
#include <map>
#include <mutex>

#include <gtest/gtest.h>

#include "tests/common/chi2.h"
#include "tests/samplers/params.h"
#include "tests/support/support.h"

namespace sph::test::samplers {
using sph::Domain;
using sph::Method;
using sph::Point2;
using sph::Vec3;
namespace c2 = sph::test::common;

namespace {

using sph::test::support::kPi;
constexpr double kAlpha = 0.01;

c2::Region regionOf(Domain d) { return d == Domain::Sphere ? c2::Region::Sphere : c2::Region::Hemisphere; }

// Expected bin probabilities depend only on (pdf, region, resolution, sample count); the
// parameterized tests share them.
const std::vector<double>& cachedExpected(const std::string& key, const c2::PdfFn& pdf, const c2::Options& o) {
  static std::map<std::string, std::vector<double>> cache;
  static std::mutex mu;
  std::lock_guard<std::mutex> lock(mu);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, c2::expectedProbabilities(pdf, o)).first;
  return it->second;
}

std::string optionsKey(const c2::Options& o) {
  return std::to_string(o.thetaBins) + "x" + std::to_string(o.phiBins) + "/" + std::to_string(o.samples) + "/" +
         std::to_string(int(o.region));
}

// One sample per set: fresh iid points, a uniformly random slot offset and sample index.
struct IidSetSampler {
  const Method& m;
  Domain d;
  int n;
  sph::Fill fill;
  sph::test::samplers::Rng rng;
  std::vector<Point2> pts;
  IidSetSampler(const Method& m_, Domain d_, int n_, sph::Fill f, uint64_t seed)
      : m(m_), d(d_), n(n_), fill(f), rng(seed), pts(size_t(n_)) {}
  c2::Sample operator()(int64_t) {
    for (Point2& p : pts) p = rng.point();
    const int off = rng.below(m.slots(d, n));
    const int i = rng.below(n);
    return {true, m.setSample(i, n, d, pts, off, fill)};
  }
};

// ---------------------------------------------------------------------------------------------
struct PdfCase {
  sph::test::samplers::MethodDomain md;
  int n;
  sph::Fill fill;
};

std::vector<PdfCase> pdfCases() {
  std::vector<PdfCase> out;
  for (const auto& md : sph::test::samplers::allMethodDomains()) {
    for (int n : sph::test::samplers::setSizes()) out.push_back({md, n, sph::Fill::Independent});
    out.push_back({md, 96, sph::Fill::Symmetric});
  }
  return out;
}

std::string pdfCaseName(const ::testing::TestParamInfo<PdfCase>& i) {
  return sph::test::samplers::methodDomainName(i.param.md) + "_n" + std::to_string(i.param.n) + "_" +
         std::string(sph::toString(i.param.fill));
}

class MatchesPdf : public ::testing::TestWithParam<PdfCase> {};

TEST_P(MatchesPdf, ChiSquare) {
  const auto& p = GetParam();
  const Method& m = *p.md.method;
  const Domain d = p.md.domain;
  c2::Options o;
  o.region = regionOf(d);
  // Sets of 96 cost 96 fresh points per sample: fewer samples (125 per sphere bin) keep it short.
  o.samples = p.n >= 96 ? 100'000 : 200'000;
  o.alpha = kAlpha;
  o.numTests = int(pdfCases().size());
  int T, P;
  c2::resolution(o, T, P);
  o.thetaBins = T, o.phiBins = P;
  auto pdf = [&](const Vec3& w) { return m.pdf(w, d); };
  const auto& expected = cachedExpected(std::string(m.name()) + "/" + optionsKey(o), pdf, o);
  IidSetSampler s(m, d, p.n, p.fill, 1000 + uint64_t(p.n));
  const auto r = c2::test(std::ref(s), pdf, o, &expected);
  EXPECT_TRUE(r.passed) << m.name() << " on the " << sph::toString(d) << ": " << r.message;
}

INSTANTIATE_TEST_SUITE_P(AllMethods, MatchesPdf, ::testing::ValuesIn(pdfCases()), pdfCaseName);

// ---------------------------------------------------------------------------------------------
class Uniformity : public ::testing::TestWithParam<sph::test::samplers::MethodDomain> {};

TEST_P(Uniformity, ChiSquareAgainstConstantDensity) {
  const Method& m = *GetParam().method;
  const Domain d = GetParam().domain;
  c2::Options o;
  o.region = regionOf(d);
  o.samples = 100'000;
  o.alpha = kAlpha;
  o.numTests = int(sph::test::samplers::allMethodDomains().size());
  const double density = 1 / (d == Domain::Sphere ? 4 * kPi : 2 * kPi);
  auto constant = [&](const Vec3& w) { return d == Domain::Hemisphere && w.z < 0 ? 0.0 : density; };
  IidSetSampler s(m, d, 7, sph::Fill::Independent, 77);
  const auto r = c2::test(std::ref(s), constant, o);
  if (m.uniform()) {
    EXPECT_TRUE(r.passed) << m.name() << " claims to be uniform: " << r.message;
  } else {
    // Documented result: not uniform (for the paper's separation maps, because their maps are
    // not equal-area within each cell; see docs/samplers.md and data/paper/facts.md).
    EXPECT_FALSE(r.passed) << m.name() << " is not equal-area, yet passes as uniform: " << r.message;
    RecordProperty("chi2", std::to_string(r.statistic));
    RecordProperty("dof", std::to_string(r.dof));
  }
}

INSTANTIATE_TEST_SUITE_P(AllMethods, Uniformity, ::testing::ValuesIn(sph::test::samplers::allMethodDomains()),
                         [](const auto& i) { return sph::test::samplers::methodDomainName(i.param); });

// ---------------------------------------------------------------------------------------------
struct GenCase {
  const sph::Method* method;
  const sph::GeneratorInfo* gen;
};

std::vector<GenCase> genCases() {
  std::vector<GenCase> out;
  for (const sph::GeneratorInfo* g : sph::allGenerators())
    for (const Method* m : sph::allMethods()) out.push_back({m, g});
  return out;
}

class WithGenerators : public ::testing::TestWithParam<GenCase> {};

// Hemisphere (the renderer's reflection domain), sets of n = 16 from stream k; sample k mod n of
// set k with a slot offset from the stream index, so samples of different streams are
// independent and each is marginally distributed as pdf().
TEST_P(WithGenerators, StreamsFollowThePdf) {
  const Method& m = *GetParam().method;
  const sph::GeneratorInfo& g = *GetParam().gen;
  const Domain d = Domain::Hemisphere;
  const int n = 16;
  c2::Options o;
  o.region = c2::Region::Hemisphere;
  o.samples = 20'000;
  o.thetaBins = 5, o.phiBins = 16;  // 250 expected per bin
  o.alpha = kAlpha;
  o.numTests = int(genCases().size());
  auto pdf = [&](const Vec3& w) { return m.pdf(w, d); };
  const auto& expected = cachedExpected(std::string(m.name()) + "/gen/" + optionsKey(o), pdf, o);
  std::vector<Point2> pts(static_cast<size_t>(n));
  sph::test::samplers::Rng rng(4242);
  auto sampler = [&](int64_t k) {
    auto gen = g.make(31337, uint64_t(k));
    gen->fill(pts);
    const int off = rng.below(m.slots(d, n));
    return c2::Sample{true, m.setSample(int(k % n), n, d, pts, off)};
  };
  const auto r = c2::test(sampler, pdf, o, &expected);
  EXPECT_TRUE(r.passed) << m.name() << " with " << g.name << ": " << r.message;
}

INSTANTIATE_TEST_SUITE_P(AllGenerators, WithGenerators, ::testing::ValuesIn(genCases()), [](const auto& i) {
  return sph::test::samplers::safeName(i.param.gen->name) + "_" + sph::test::samplers::safeName(i.param.method->name());
});

}  // namespace
}  // namespace sph::test::samplers
