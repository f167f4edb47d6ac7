// Chi-square goodness-of-fit test for direction samplers (sphere or hemisphere).
//
// The approach follows the one used by Mitsuba 3 (`mitsuba.chi2`) and pbrt-v4's BSDF sampling
// tests: bin many sampled directions into a (theta, phi) histogram, compute the expected count of
// every bin as N times the pdf integrated over the bin, pool the bins whose expected count is
// small, and compare the Pearson statistic with the chi-square distribution. Bins are uniform in
// cos(theta) and phi, so every bin has the same solid angle and no pole is favoured.
//
// Written for the sampler library, reusable for BSDF lobes: the sampler is a callback that returns
// a direction (or a failure) and optionally its own pdf value; the pdf is a second callback.
#pragma once
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "samplers/vec3.h"  // sph::Vec3, header only

namespace sph::test::common {
// Region the histogram covers. Hemisphere means z >= 0: a sample with z < 0 counts as lying
// outside, where the pdf callback is not integrated.
enum class Region { Sphere, Hemisphere };

struct Sample {
  bool valid = false;  // false: the sampler failed (e.g. a BSDF absorbed); counted, not binned
  Vec3 w{};
  // The sampler's own pdf for w, if it reports one; NaN means "not reported". When reported it
  // is compared with the pdf callback at w (a mismatch fails the test, as in pbrt-v4).
  double pdf = std::numeric_limits<double>::quiet_NaN();
};

// `index` runs 0..samples-1, so a callback can derive its random numbers from the index
// (deterministic and order independent) or simply advance its own seeded generator.
using SampleFn = std::function<Sample(int64_t index)>;
using PdfFn = std::function<double(const Vec3& w)>;

struct Options {
  Region region = Region::Sphere;
  int thetaBins = 0;  // bins in cos(theta); 0 = default (sphere 20, hemisphere 10)
  int phiBins = 0;    // bins in phi; 0 = default (40)
  int64_t samples = 1'000'000;
  double alpha = 0.01;  // family-wise significance
  int numTests = 1;     // tests in the family, for the Sidak correction
  double minExpected = 5.0;  // bins expecting fewer samples are pooled
  // Whether the sampler may fail or leave the region (a BSDF lobe that absorbs or transmits):
  // such samples then form one more cell, expecting the mass 1 - (integral of the pdf over the
  // region). When false, any such sample fails the test.
  bool allowFailures = false;
  // Accuracy of the per-bin integration, as a fraction of the bin's Poisson standard deviation
  // sqrt(expected): the bias this adds to the statistic is about accuracy^2 per bin.
  double integrationAccuracy = 0.02;
  int maxRegions = 4000;  // per-bin limit of the adaptive cubature
  // Relative tolerance when a sampler-reported pdf is compared with the pdf callback.
  double pdfTolerance = 1e-6;
  // Samples whose norm differs from 1 by more than this are malformed (the test fails).
  double normTolerance = 1e-6;
};

struct Result {
  bool passed = false;
  double statistic = 0;  // Pearson chi-square
  int dof = 0;
  double pValue = 1;
  double threshold = 0;  // per-test significance after the Sidak correction
  double pdfIntegral = 0;  // integral of the pdf callback over the region
  int64_t invalid = 0;     // sampler failures
  int64_t outside = 0;     // valid samples outside the region
  int64_t malformed = 0;   // non-finite or non-unit directions
  int64_t pdfMismatch = 0;  // sampler pdf != pdf callback
  int64_t inZeroBins = 0;   // samples in bins whose expected count is (numerically) zero
  int64_t pdfNonFinite = 0;  // NaN/Inf pdf values met by the cubature
  double maxPdfRelError = 0;
  int pooledBins = 0;  // bins merged into the pooled cell
  int thetaBins = 0, phiBins = 0;
  std::vector<double> observed, expected;  // per bin, index = theta * phiBins + phi
  std::string message;  // one-paragraph summary; names the worst bins when the test fails
};

// Sidak-corrected per-test significance: 1 - (1 - alpha)^(1/m).
double sidak(double alpha, int numTests);

// Upper tail Q(k/2, x/2) of the chi-square distribution with k degrees of freedom.
double chiSquareSurvival(double dof, double statistic);

struct IntegrationStats {
  int binsAtLimit = 0;    // bins whose cubature stopped at maxRegions
  int64_t nonFinite = 0;  // pdf evaluations that returned NaN/Inf (left out of the sums)
};

// Probability of every bin: the pdf integrated over it by adaptive Gauss-Legendre cubature in
// (cos theta, phi), where the solid-angle element is exactly dz dphi. `tolerance` maps a first
// estimate of a bin's probability to the absolute error allowed for it.
std::vector<double> integrateBins(const PdfFn& pdf, Region region, int thetaBins, int phiBins,
                                  const std::function<double(double estimate)>& tolerance,
                                  int maxRegions, IntegrationStats* stats = nullptr);

// Integral of the pdf over the whole region (sum of integrateBins at a fine resolution); NaN if
// the pdf returned a non-finite value anywhere.
double integrate(const PdfFn& pdf, Region region, double absTolerance = 1e-9, int thetaBins = 32,
                 int phiBins = 64, int maxRegions = 20000);

// Bin of a direction, or -1 if it lies outside the region.
int binOf(const Vec3& w, Region region, int thetaBins, int phiBins);

// Runs the whole test. `expectedProbabilities` (from integrateBins with the same region and
// resolution) may be passed to reuse an integration across several tests of one pdf.
Result test(const SampleFn& sampler, const PdfFn& pdf, const Options& options,
            const std::vector<double>* expectedProbabilities = nullptr);

// Resolution that test() uses for these options (fills in the defaults).
void resolution(const Options& options, int& thetaBins, int& phiBins);

// Expected probabilities exactly as test() computes them (for reuse across tests).
std::vector<double> expectedProbabilities(const PdfFn& pdf, const Options& options,
                                          IntegrationStats* stats = nullptr);

}  // namespace sph::test::common
