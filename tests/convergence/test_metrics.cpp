#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "tools/study/metrics.h"

#ifdef SPH_HAVE_OIIO
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#endif

namespace sph::test::convergence {
using namespace sph::conv;

namespace {

struct Img {
  int w, h;
  std::vector<float> rgb;
  Image view(std::string name = "img") const { return {w, h, rgb, std::move(name)}; }
};

// Values on a 1/1024 grid so that adding a power-of-two offset is exact in float.
Img gridImage(int w, int h, uint64_t seed) {
  std::mt19937_64 rng(seed);
  Img im{w, h, std::vector<float>(size_t(w) * h * 3)};
  for (float& v : im.rgb) v = float(rng() % 4096) / 1024.0f;
  return im;
}

// Standard normal by Box–Muller from mt19937_64 bits (std::normal_distribution is not specified
// bit-for-bit, this is, so the statistical tests below are deterministic everywhere).
struct Normal {
  std::mt19937_64 rng;
  explicit Normal(uint64_t s) : rng(s) {}
  double operator()() {
    const double u1 = (double(rng() >> 11) + 1.0) * 0x1.0p-53;
    const double u2 = double(rng() >> 11) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
};

}  // namespace

TEST(ConvergenceMetrics, RmseOfImageAgainstItselfIsZero) {
  const Img a = gridImage(17, 9, 1);
  EXPECT_EQ(rmse(a.view(), a.view()), 0.0);
  EXPECT_EQ(mse(a.view(), a.view()), 0.0);
  EXPECT_EQ(relMse(a.view(), a.view()), 0.0);
}

TEST(ConvergenceMetrics, RmseAgainstOffsetImageIsTheOffset) {
  const Img ref = gridImage(16, 12, 2);
  for (float c : {0.25f, -0.5f, 1.0f / 64}) {
    Img a = ref;
    for (float& v : a.rgb) v += c;
    EXPECT_DOUBLE_EQ(rmse(a.view(), ref.view("ref")), std::fabs(c)) << "offset " << c;
  }
  // Offset on one channel only: one third of the values differ by c.
  Img a = ref;
  for (size_t i = 0; i < a.rgb.size(); i += 3) a.rgb[i] += 0.5f;
  EXPECT_NEAR(rmse(a.view(), ref.view()), 0.5 / std::sqrt(3.0), 1e-15);
}

TEST(ConvergenceMetrics, RelMseOfConstantImagesMatchesFormula) {
  Img ref{4, 3, std::vector<float>(36, 0.5f)};
  Img a{4, 3, std::vector<float>(36, 0.75f)};
  EXPECT_NEAR(relMse(a.view(), ref.view()), 0.0625 / (0.25 + kRelMseEpsilon), 1e-15);
  EXPECT_NEAR(relMse(a.view(), ref.view(), 0.5), 0.0625 / 0.75, 1e-15);
  EXPECT_THROW(relMse(a.view(), ref.view(), 0.0), std::invalid_argument);
}

#ifdef SPH_HAVE_OIIO
TEST(ConvergenceMetrics, RmseMatchesOpenImageIOCompare) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 5.0f);
  const int w = 31, h = 23;
  std::vector<float> a(size_t(w) * h * 3), b(a.size());
  for (size_t i = 0; i < a.size(); ++i) a[i] = u(rng), b[i] = u(rng);
  OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::FLOAT);
  OIIO::ImageBuf A(spec, a.data()), B(spec, b.data());
  const auto cmp = OIIO::ImageBufAlgo::compare(A, B, 1e9f, 1e9f);
  EXPECT_NEAR(rmse(Image{w, h, a, "a"}, Image{w, h, b, "b"}), cmp.rms_error, 1e-6 * cmp.rms_error);
}
#endif

TEST(ConvergenceMetrics, ReferenceOfAnotherSizeIsAClearError) {
  const Img a = gridImage(64, 64, 4), ref = gridImage(64, 48, 4);
  try {
    rmse(a.view("run.exr"), ref.view("ref.exr"));
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("64x64"), std::string::npos) << m;
    EXPECT_NE(m.find("64x48"), std::string::npos) << m;
    EXPECT_NE(m.find("ref.exr"), std::string::npos) << m;
  }
  // A buffer that does not match its stated size.
  Img bad = a;
  bad.rgb.pop_back();
  EXPECT_THROW(rmse(bad.view(), a.view()), std::invalid_argument);
}

TEST(ConvergenceMetrics, NaNOrInfInReferenceIsAClearError) {
  const Img a = gridImage(8, 8, 5);
  for (float badValue : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    Img ref = a;
    ref.rgb[3 * (2 * 8 + 5) + 1] = badValue;  // pixel (5, 2), channel G
    ref.rgb[3 * (7 * 8 + 7) + 2] = badValue;
    try {
      rmse(a.view(), ref.view("ref.exr"));
      FAIL() << "no exception";
    } catch (const std::invalid_argument& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("ref.exr"), std::string::npos) << m;
      EXPECT_NE(m.find("2 non-finite"), std::string::npos) << m;
      EXPECT_NE(m.find("(5, 2) channel G"), std::string::npos) << m;
    }
    EXPECT_THROW(checkFinite(ref.view()), std::invalid_argument);
  }
}

TEST(ConvergenceMetrics, StudentAndNormalTails) {
  // Normal: two-sided p of 4 sigma is 6.334e-5.
  EXPECT_NEAR(twoSidedPStudent(4.0, std::numeric_limits<double>::infinity()), 6.3342e-5, 1e-8);
  EXPECT_NEAR(sigmaOfTwoSidedP(6.334248e-5), 4.0, 1e-5);
  EXPECT_NEAR(sigmaOfTwoSidedP(0.05), 1.959964, 1e-6);
  EXPECT_EQ(sigmaOfTwoSidedP(1.0), 0.0);
  // Student t with 3 dof has the closed-form CDF 1/2 + (1/π)(x/(√3(1 + x²/3)) + atan(x/√3)).
  for (double t : {0.5, 2.0, 4.0, 10.0}) {
    const double cdf = 0.5 + (t / (std::sqrt(3.0) * (1 + t * t / 3)) + std::atan(t / std::sqrt(3.0))) / std::numbers::pi;
    EXPECT_NEAR(twoSidedPStudent(t, 3.0), 2 * (1 - cdf), 1e-12) << t;
  }
  EXPECT_EQ(twoSidedPStudent(std::numeric_limits<double>::infinity(), 3.0), 0.0);
  EXPECT_GT(sigmaOfTwoSidedP(0.0), 30.0);  // clamped, finite
}

// Synthetic runs: per pixel truth + N(0, sd²) noise, K seeds. Deterministic seeds; under no bias
// the flag (σ > 4) has probability 6.3e-5, so a failure of the first test means a broken test.
TEST(ConvergenceMetrics, BiasTestDoesNotFlagUnbiasedRunsAndFlagsBiasedOnes) {
  const int w = 32, h = 32, K = 4;
  const Img truth = gridImage(w, h, 6);
  auto makeRuns = [&](double scale, uint64_t seed) {
    Normal n(seed);
    std::vector<Img> runs(K, truth);
    for (Img& r : runs)
      for (size_t i = 0; i < r.rgb.size(); ++i) r.rgb[i] = float(scale * truth.rgb[i] + 0.3 * n());
    return runs;
  };
  auto views = [](const std::vector<Img>& rs) {
    std::vector<Image> v;
    for (const Img& r : rs) v.push_back(r.view("run"));
    return v;
  };
  for (uint64_t seed : {10u, 11u, 12u}) {
    const auto runs = makeRuns(1.0, seed);
    const BiasResult b = biasTest(views(runs), truth.view("ref"));
    EXPECT_FALSE(b.flagged) << "sigma " << b.sigma;
    EXPECT_LT(b.sigma, 4.0);
    EXPECT_EQ(b.runs, K);
    EXPECT_TRUE(b.pooled) << "independent pixels must pass the independence check, p " << b.correlationP;
    EXPECT_GT(b.dof, 1000.0);  // pooled over 1024 pixels × 3 seed-dof
    EXPECT_EQ(b.pixelsTested, size_t(w * h));
    // Per-pixel |t| > 4 fraction near its t_3 expectation (0.028): 1024 pixels, binomial sd 0.005.
    EXPECT_NEAR(double(b.pixelsOver4) / b.pixelsTested, b.expectedFracOver4, 0.03);
  }
  // A 2% multiplicative bias: image-mean difference ≈ 0.02·mean(Y) ≈ 0.04 against an SE of about
  // 0.22/sqrt(1024·4) ≈ 0.0035 (luminance noise 0.75·0.3): t ≈ 11, far beyond 4σ.
  const BiasResult biased = biasTest(views(makeRuns(1.02, 13)), truth.view("ref"));
  EXPECT_TRUE(biased.flagged) << "sigma " << biased.sigma;
  EXPECT_NEAR(biased.relBias, 0.02, 0.005);
}

TEST(ConvergenceMetrics, BiasTestUsesReferenceVariance) {
  const int w = 8, h = 8;
  const Img truth = gridImage(w, h, 7);
  Normal n(20);
  std::vector<Img> runs(3, truth);
  for (Img& r : runs)
    for (float& v : r.rgb) v += float(0.1 * n());
  std::vector<Image> v;
  for (const Img& r : runs) v.push_back(r.view());
  Img var{w, h, std::vector<float>(size_t(w) * h * 3, 0.01f)};
  const BiasResult without = biasTest(v, truth.view());
  const Image varView = var.view("ref-variance");
  const BiasResult with = biasTest(v, truth.view(), &varView);
  EXPECT_GT(with.stdError, without.stdError);
  EXPECT_THROW(biasTest({v[0]}, truth.view()), std::invalid_argument);
  Img nanRun = runs[0];
  nanRun.rgb[0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW(biasTest({nanRun.view(), v[1]}, truth.view()), std::invalid_argument);
}

TEST(ConvergenceMetrics, IdenticalRunsWithAnOffsetAreCertainlyBiased) {
  const Img truth = gridImage(4, 4, 8);
  Img off = truth;
  for (float& v : off.rgb) v += 0.25f;
  const BiasResult b = biasTest({off.view(), off.view()}, truth.view());
  EXPECT_TRUE(b.flagged);
  EXPECT_EQ(b.pixelsConstantMismatch, 16u);
  const BiasResult same = biasTest({truth.view(), truth.view()}, truth.view());
  EXPECT_FALSE(same.flagged);
  EXPECT_EQ(same.sigma, 0.0);
}

// Runs whose pixels share one random offset per run (correlated pixels) must not be judged with
// the pixel-pooled variance: the independence check switches to the seeds-only variance.
TEST(ConvergenceMetrics, CorrelatedPixelsFallBackToSeedVariance) {
  const int w = 32, h = 32, K = 4;
  const Img truth = gridImage(w, h, 9);
  Normal n(30);
  std::vector<Img> runs(K, truth);
  for (Img& r : runs) {
    const double common = 0.2 * n();
    for (float& v : r.rgb) v = float(v + common + 0.01 * n());
  }
  std::vector<Image> v;
  for (const Img& r : runs) v.push_back(r.view());
  const BiasResult b = biasTest(v, truth.view());
  EXPECT_FALSE(b.pooled);
  EXPECT_LT(b.correlationP, 1e-3);
  EXPECT_DOUBLE_EQ(b.dof, K - 1.0);
  EXPECT_FALSE(b.flagged) << "sigma " << b.sigma;
}

}  // namespace sph::test::convergence
