// Path sampler: the independent kind reproduces the hash streams written out below bit for bit; sobol-owen and zsobol give (0,k,2)-nets in every 2-D pair of a pixel's first 2^k samples
// and stratified 1-D dimensions; all kinds are uniform, independent across dimensions (and
// across pixels where they are meant to be), deterministic and order independent.
// Statistical tests: fixed seeds, Pearson chi-square, family-wise level 0.01 per test (Šidák
// over the cases inside one test).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/common/chi2.h"
#include "samplers/hash.h"
#include "samplers/path_sampler.h"

namespace sph::test::samplers {
using sph::Float2;
using sph::PathDim1;
using sph::PathDim2;
using sph::PathSampler;
using sph::PathSamplerKind;
using sph::kPathDims1;
using sph::kPathDims2;

namespace {

constexpr double kAlpha = 0.01;
constexpr PathSamplerKind kAll[] = {PathSamplerKind::Independent, PathSamplerKind::SobolOwen, PathSamplerKind::ZSobol};
constexpr PathDim1 kDims1[] = {PathDim1::LightChoice, PathDim1::LobeChoice, PathDim1::RussianRoulette, PathDim1::Fresnel};
constexpr PathDim2 kDims2[] = {PathDim2::LightPoint, PathDim2::BsdfDirection};

std::string name(PathSamplerKind k) { return std::string(sph::toString(k)); }

// The renderer's hash streams as they were written before the path sampler existed: pixel key
// hashWords({seed, y * width + x}); sample key one splitmix64 step per sample; bounce key
// mix64(sample ^ depth * 0xd1b54a32d192ed03) with the camera at depth -1; dimension k one more
// step; 24 bits. Dimensions: lobe 0, glossy u/v 1/2, light 3, light u/v 4/5, RR 6, Fresnel 7,
// camera u/v 8/9.
float hashStream(uint64_t seed, int width, int x, int y, int i, int depth, uint32_t dim) {
  const uint64_t pixKey = sph::hashWords({seed, uint64_t(y) * uint64_t(width) + uint64_t(x)});
  const uint64_t sampleKey = sph::mix64(pixKey + uint64_t(i) * 0x9e3779b97f4a7c15ull);
  const uint64_t bounceKey = sph::mix64(sampleKey ^ (uint64_t(depth) * 0xd1b54a32d192ed03ull));
  return float(sph::mix64(bounceKey + uint64_t(dim) * 0x9e3779b97f4a7c15ull) >> 40) * 0x1.0p-24f;
}

TEST(PathSampler, IndependentReproducesTheHistoricalHashStreams) {
  for (uint64_t seed : {uint64_t(0), uint64_t(1), uint64_t(0xfeedface12345ull)}) {
    const int w = 37, h = 23, spp = 20;
    PathSampler ps(PathSamplerKind::Independent, seed, w, h, spp);
    for (int y = 0; y < h; y += 5)
      for (int x = 0; x < w; x += 4)
        for (int i = 0; i < spp; i += 3) {
          ps.startPixelSample(x, y, uint32_t(i));
          const Float2 px = ps.getPixel2D();
          ASSERT_EQ(px.u, hashStream(seed, w, x, y, i, -1, 8));
          ASSERT_EQ(px.v, hashStream(seed, w, x, y, i, -1, 9));
          for (int d = 0; d < 70; d += 7) {
            ASSERT_EQ(ps.get1D(d, PathDim1::LobeChoice), hashStream(seed, w, x, y, i, d, 0));
            ASSERT_EQ(ps.get1D(d, PathDim1::LightChoice), hashStream(seed, w, x, y, i, d, 3));
            ASSERT_EQ(ps.get1D(d, PathDim1::RussianRoulette), hashStream(seed, w, x, y, i, d, 6));
            ASSERT_EQ(ps.get1D(d, PathDim1::Fresnel), hashStream(seed, w, x, y, i, d, 7));
            const Float2 l = ps.get2D(d, PathDim2::LightPoint), b = ps.get2D(d, PathDim2::BsdfDirection);
            ASSERT_EQ(l.u, hashStream(seed, w, x, y, i, d, 4));
            ASSERT_EQ(l.v, hashStream(seed, w, x, y, i, d, 5));
            ASSERT_EQ(b.u, hashStream(seed, w, x, y, i, d, 1));
            ASSERT_EQ(b.v, hashStream(seed, w, x, y, i, d, 2));
          }
        }
  }
}

// Every value of every kind, for a fixed list of queries.
std::vector<double> allValues(PathSampler& ps, int x, int y, int i, bool reversed) {
  std::vector<double> out;
  ps.startPixelSample(x, y, uint32_t(i));
  std::vector<int> bounces = {0, 1, 2, 5, 63};
  if (reversed) bounces = {63, 5, 2, 1, 0};
  if (reversed) {
    for (int d : bounces) {
      for (int k = 3; k >= 0; --k) out.push_back(ps.get1D(d, kDims1[k]));
      for (int k = 1; k >= 0; --k) {
        const Float2 f = ps.get2D(d, kDims2[k]);
        const sph::Point2 p = ps.get2DPrecise(d, kDims2[k]);
        out.insert(out.end(), {f.u, f.v, p.u, p.v});
      }
    }
    const Float2 px = ps.getPixel2D();
    out.insert(out.end(), {px.u, px.v});
  } else {
    const Float2 px = ps.getPixel2D();
    out.insert(out.end(), {px.u, px.v});
    for (int d : bounces) {
      for (int k = 0; k < 4; ++k) out.push_back(ps.get1D(d, kDims1[k]));
      for (int k = 0; k < 2; ++k) {
        const Float2 f = ps.get2D(d, kDims2[k]);
        const sph::Point2 p = ps.get2DPrecise(d, kDims2[k]);
        out.insert(out.end(), {f.u, f.v, p.u, p.v});
      }
    }
  }
  return out;
}

TEST(PathSampler, DeterministicAndIndependentOfCallOrder) {
  for (PathSamplerKind k : kAll) {
    PathSampler a(k, 42, 64, 48, 16), b(k, 42, 64, 48, 16);
    for (auto [x, y, i] : {std::tuple{0, 0, 0}, {63, 47, 15}, {17, 9, 5}, {17, 10, 5}}) {
      const auto va = allValues(a, x, y, i, false);
      allValues(b, 5, 5, 3, false);  // b has just been used for another pixel and sample
      auto vb = allValues(b, x, y, i, true);
      // Same multiset in the reverse query order: compare after sorting.
      auto sa = va;
      std::sort(sa.begin(), sa.end()), std::sort(vb.begin(), vb.end());
      ASSERT_EQ(sa, vb) << name(k) << " pixel " << x << "," << y << " sample " << i;
      // Same query order again on a fresh copy: identical sequence.
      PathSampler c(k, 42, 64, 48, 16);
      ASSERT_EQ(va, allValues(c, x, y, i, false)) << name(k);
    }
  }
}

TEST(PathSampler, ValuesInTheHalfOpenUnitIntervalAndPreciseMatchesFloat) {
  for (PathSamplerKind k : kAll) {
    PathSampler ps(k, 7, 16, 16, 64);
    for (int p = 0; p < 256; p += 7)
      for (int i = 0; i < 64; ++i) {
        ps.startPixelSample(p % 16, p / 16, uint32_t(i));
        for (int d = 0; d < 4; ++d) {
          for (PathDim1 dim : kDims1) {
            const float u = ps.get1D(d, dim);
            ASSERT_TRUE(u >= 0 && u < 1) << name(k) << " " << u;
          }
          for (PathDim2 dim : kDims2) {
            const Float2 f = ps.get2D(d, dim);
            const sph::Point2 q = ps.get2DPrecise(d, dim);
            ASSERT_TRUE(q.u >= 0 && q.u < 1 && q.v >= 0 && q.v < 1) << name(k);
            // The float is the 24-bit truncation of the precise value.
            ASSERT_EQ(double(f.u), std::floor(q.u * 0x1p24) * 0x1p-24) << name(k);
            ASSERT_EQ(double(f.v), std::floor(q.v * 0x1p24) * 0x1p-24) << name(k);
          }
        }
      }
  }
}

TEST(PathSampler, RejectsOutOfRangeArguments) {
  EXPECT_THROW(PathSampler(PathSamplerKind::SobolOwen, 0, 0, 4, 4), std::invalid_argument);
  EXPECT_THROW(PathSampler(PathSamplerKind::SobolOwen, 0, 4, 40000, 4), std::invalid_argument);
  EXPECT_THROW(PathSampler(PathSamplerKind::ZSobol, 0, 4, 4, 0), std::invalid_argument);
  for (PathSamplerKind k : kAll) {
    PathSampler ps(k, 0, 8, 4, 5);
    EXPECT_THROW(ps.startPixelSample(8, 0, 0), std::out_of_range);
    EXPECT_THROW(ps.startPixelSample(0, -1, 0), std::out_of_range);
    EXPECT_THROW(ps.startPixelSample(0, 0, 5), std::out_of_range);
    ps.startPixelSample(7, 3, 4);
    EXPECT_THROW(ps.get1D(-1, PathDim1::LightChoice), std::out_of_range);
    EXPECT_THROW(ps.get2D(PathSampler::kMaxBounce + 1, PathDim2::LightPoint), std::out_of_range);
    EXPECT_NO_THROW(ps.get2D(PathSampler::kMaxBounce, PathDim2::LightPoint));
  }
  EXPECT_EQ(sph::parsePathSamplerKind("zsobol"), PathSamplerKind::ZSobol);
  try {
    sph::parsePathSamplerKind("sobol");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("independent, sobol-owen, zsobol"), std::string::npos) << e.what();
  }
}

// Whether pts (24-bit values) hold exactly one point in every elementary interval
// [a 2^-j, (a+1) 2^-j) x [b 2^-(m-j), (b+1) 2^-(m-j)) of volume 2^-m, for every j (a (0,m,2)-net).
::testing::AssertionResult isNet(const std::vector<Float2>& pts, int m) {
  if (pts.size() != size_t(1) << m) return ::testing::AssertionFailure() << "size " << pts.size();
  for (int j = 0; j <= m; ++j) {
    std::vector<int> count(size_t(1) << m, 0);
    for (const Float2& p : pts) {
      const uint32_t a = uint32_t(p.u * float(1u << j)), b = uint32_t(p.v * float(1u << (m - j)));
      if (++count[(size_t(a) << (m - j)) | b] > 1)
        return ::testing::AssertionFailure() << "two points in interval (" << a << ", " << b << ") of shape 2^-" << j
                                             << " x 2^-" << (m - j);
    }
  }
  return ::testing::AssertionSuccess();
}
::testing::AssertionResult isStratified1D(const std::vector<float>& xs, int m) {
  std::vector<int> count(size_t(1) << m, 0);
  for (float x : xs)
    if (++count[size_t(x * float(1u << m))] > 1) return ::testing::AssertionFailure() << "two points in a stratum";
  return ::testing::AssertionSuccess();
}

// The first 2^k samples of a pixel: every 2-D pair a (0,k,2)-net, every 1-D dimension one point
// per stratum of width 2^-k, for k = minK..maxK, many pixels, bounces and seeds.
void expectPixelNets(PathSamplerKind kind, int spp, int minK, int maxK) {
  for (uint64_t seed : {uint64_t(3), uint64_t(991)}) {
    PathSampler ps(kind, seed, 13, 11, spp);
    for (auto [x, y] : {std::pair{0, 0}, {12, 10}, {5, 7}, {6, 7}}) {
      for (int k = minK; k <= maxK; ++k) {
        const int n = 1 << k;
        for (int d : {-1, 0, 1, 7, 200}) {
          std::vector<Float2> p2[kPathDims2 + 1];
          std::vector<float> p1[kPathDims1];
          for (int i = 0; i < n; ++i) {
            ps.startPixelSample(x, y, uint32_t(i));
            if (d < 0) {
              p2[0].push_back(ps.getPixel2D());
              continue;
            }
            for (int j = 0; j < kPathDims2; ++j) p2[j].push_back(ps.get2D(d, kDims2[j]));
            for (int j = 0; j < kPathDims1; ++j) p1[j].push_back(ps.get1D(d, kDims1[j]));
          }
          for (int j = 0; j < (d < 0 ? 1 : kPathDims2); ++j)
            ASSERT_TRUE(isNet(p2[j], k)) << name(kind) << " seed " << seed << " pixel " << x << "," << y << " bounce " << d
                                          << (d < 0 ? " pixel jitter" : " 2-D dim " + std::to_string(j)) << ", 2^" << k;
          if (d >= 0) {
            for (int j = 0; j < kPathDims1; ++j)
              ASSERT_TRUE(isStratified1D(p1[j], k)) << name(kind) << " bounce " << d << " 1-D dim " << j << ", 2^" << k;
          }
        }
      }
    }
  }
}

TEST(PathSampler, SobolOwenFirstPowerOfTwoSamplesOfAPixelAreNetsInEveryPair) {
  expectPixelNets(PathSamplerKind::SobolOwen, 1 << 10, 0, 10);
}
// zsobol: a pixel's 2^k samples are a net when spp = 2^k (even and odd k: the last digit is base
// 2). Its first 2^j < spp samples need not be (a base-4 digit permutation splits a block of two).
TEST(PathSampler, ZSobolPixelSamplesAreNetsForPowerOfTwoSpp) {
  for (int k = 0; k <= 9; ++k) expectPixelNets(PathSamplerKind::ZSobol, 1 << k, k, k);
}
// The independent kind is not stratified: its 2^8 samples are not a net (a check that the net
// test can fail).
TEST(PathSampler, IndependentSamplesAreNotNets) {
  PathSampler ps(PathSamplerKind::Independent, 3, 4, 4, 256);
  std::vector<Float2> p;
  for (int i = 0; i < 256; ++i) {
    ps.startPixelSample(1, 2, uint32_t(i));
    p.push_back(ps.get2D(0, PathDim2::LightPoint));
  }
  EXPECT_FALSE(isNet(p, 8));
}

// zsobol orders the whole image: over a 2^r x 2^r image at spp = 2^k, each dimension's points of
// all pixels form one (0, 2r+k, 2)-net, and neighbouring pixels' blocks are adjacent.
TEST(PathSampler, ZSobolWholeImageIsOneNet) {
  for (auto [r, k] : {std::pair{3, 2}, {2, 3}, {4, 0}, {3, 4}}) {
    const int side = 1 << r, spp = 1 << k;
    PathSampler ps(PathSamplerKind::ZSobol, 5, side, side, spp);
    for (int d = 0; d < 3; ++d) {
      std::vector<Float2> pts;
      for (int y = 0; y < side; ++y)
        for (int x = 0; x < side; ++x)
          for (int i = 0; i < spp; ++i) {
            ps.startPixelSample(x, y, uint32_t(i));
            pts.push_back(ps.get2D(d, PathDim2::BsdfDirection));
          }
      ASSERT_TRUE(isNet(pts, 2 * r + k)) << "r " << r << " k " << k << " bounce " << d;
    }
  }
}

// spp not a power of two: zsobol's pixel samples are distinct members of a 2^ceil(log2 spp) net
// block (at most one per elementary interval of that size).
TEST(PathSampler, ZSobolNonPowerOfTwoSppStaysInItsBlock) {
  PathSampler ps(PathSamplerKind::ZSobol, 11, 10, 10, 48);
  for (int d = 0; d < 4; ++d) {
    std::set<std::pair<uint32_t, uint32_t>> seen;
    for (int i = 0; i < 48; ++i) {
      ps.startPixelSample(3, 8, uint32_t(i));
      const Float2 p = ps.get2D(d, PathDim2::LightPoint);
      // Intervals 2^-3 x 2^-3 of the 64-point net hold at most one point.
      ASSERT_TRUE(seen.insert({uint32_t(p.u * 8), uint32_t(p.v * 8)}).second) << "bounce " << d << " sample " << i;
    }
  }
}

// Pearson chi-square of n pairs on a b x b grid against the uniform distribution.
double pairPValue(const std::vector<std::pair<double, double>>& pairs, int b) {
  std::vector<double> count(size_t(b) * b, 0);
  for (auto [u, v] : pairs) count[size_t(int(u * b)) * b + size_t(int(v * b))] += 1;
  const double e = double(pairs.size()) / (b * b);
  double x2 = 0;
  for (double c : count) x2 += (c - e) * (c - e) / e;
  return sph::test::common::chiSquareSurvival(b * b - 1, x2);
}

// Uniform marginals and independence between the dimensions of one sample: pairs of different
// dimensions (same bounce, different bounces, pixel jitter against bounce dimensions) pooled
// over 4096 pixels x 16 samples, 16 x 16 grid.
TEST(PathSampler, DimensionsAreUniformAndMutuallyIndependent) {
  struct Pick {
    const char* what;
    double (*get)(PathSampler&);
  };
  const Pick picks[] = {
      {"pixel.u", [](PathSampler& p) { return double(p.getPixel2D().u); }},
      {"pixel.v", [](PathSampler& p) { return double(p.getPixel2D().v); }},
      {"b0.light", [](PathSampler& p) { return double(p.get1D(0, PathDim1::LightChoice)); }},
      {"b0.lobe", [](PathSampler& p) { return double(p.get1D(0, PathDim1::LobeChoice)); }},
      {"b0.rr", [](PathSampler& p) { return double(p.get1D(0, PathDim1::RussianRoulette)); }},
      {"b0.lightpt.u", [](PathSampler& p) { return double(p.get2D(0, PathDim2::LightPoint).u); }},
      {"b0.lightpt.v", [](PathSampler& p) { return double(p.get2D(0, PathDim2::LightPoint).v); }},
      {"b0.bsdf.u", [](PathSampler& p) { return double(p.get2D(0, PathDim2::BsdfDirection).u); }},
      {"b1.bsdf.u", [](PathSampler& p) { return double(p.get2D(1, PathDim2::BsdfDirection).u); }},
      {"b1.light", [](PathSampler& p) { return double(p.get1D(1, PathDim1::LightChoice)); }},
  };
  constexpr int nPick = int(std::size(picks));
  const int tests = 3 * (nPick * (nPick - 1) / 2 - 2);  // the two within-pair (u, v) tuples are nets, left out
  const double level = sph::test::common::sidak(kAlpha, tests);
  for (PathSamplerKind k : kAll) {
    PathSampler ps(k, 2024, 64, 64, 16);
    std::vector<std::vector<double>> v(nPick);
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x)
        for (int i = 0; i < 16; ++i) {
          ps.startPixelSample(x, y, uint32_t(i));
          for (int j = 0; j < nPick; ++j) v[j].push_back(picks[j].get(ps));
        }
    for (int a = 0; a < nPick; ++a)
      for (int b = a + 1; b < nPick; ++b) {
        if ((a == 0 && b == 1) || (a == 5 && b == 6)) continue;
        std::vector<std::pair<double, double>> pairs;
        for (size_t s = 0; s < v[a].size(); ++s) pairs.push_back({v[a][s], v[b][s]});
        const double p = pairPValue(pairs, 16);
        EXPECT_GT(p, level) << name(k) << ": " << picks[a].what << " vs " << picks[b].what;
      }
  }
}

// The same dimension in two pixels (same sample index) is independent for independent and
// sobol-owen (each pixel has its own scramble). zsobol is meant to correlate neighbouring pixels
// (their blocks are adjacent pieces of one net: ZSobolWholeImageIsOneNet), so it is left out.
TEST(PathSampler, PixelsAreIndependent) {
  const double level = sph::test::common::sidak(kAlpha, 2 * 3);
  for (PathSamplerKind k : {PathSamplerKind::Independent, PathSamplerKind::SobolOwen}) {
    PathSampler ps(k, 77, 128, 128, 8);
    for (auto [dx, dy] : {std::pair{1, 0}, {0, 1}, {64, 64}}) {
      std::vector<std::pair<double, double>> pairs;
      for (int y = 0; y + dy < 128; y += 1)
        for (int x = 0; x + dx < 128; x += 2)
          for (int i = 0; i < 8; ++i) {
            ps.startPixelSample(x, y, uint32_t(i));
            const double a = ps.get2D(0, PathDim2::LightPoint).u;
            ps.startPixelSample(x + dx, y + dy, uint32_t(i));
            pairs.push_back({a, ps.get2D(0, PathDim2::LightPoint).u});
          }
      EXPECT_GT(pairPValue(pairs, 16), level) << name(k) << " offset " << dx << "," << dy;
    }
  }
}

// The chi-square above can fail: two dimensions that are equal are rejected.
TEST(PathSampler, PairTestRejectsDependentDimensions) {
  PathSampler ps(PathSamplerKind::SobolOwen, 1, 32, 32, 16);
  std::vector<std::pair<double, double>> pairs;
  for (int p = 0; p < 1024; ++p)
    for (int i = 0; i < 16; ++i) {
      ps.startPixelSample(p % 32, p / 32, uint32_t(i));
      const double u = ps.get1D(0, PathDim1::LightChoice);
      pairs.push_back({u, std::fmod(u + 0.03 * ps.get1D(0, PathDim1::LobeChoice), 1.0)});
    }
  EXPECT_LT(pairPValue(pairs, 16), 1e-10);
}

// Over many pixels, a stratified sampler's error in estimating a smooth integral of one 2-D pair
// is far below that of independent numbers (the point of the exercise), and zero-mean.
TEST(PathSampler, StratifiedKindsIntegrateASmoothFunctionWithLowerError) {
  auto f = [](double u, double v) { return std::exp(u * v) * std::cos(3 * u) + v * v; };
  // Exact integral over [0,1]^2 by 64-point Gauss-Legendre would be overkill: use a 4096^2 midpoint
  // rule (error ~1e-8, far below the Monte Carlo errors compared here).
  double exact = 0;
  for (int a = 0; a < 4096; ++a)
    for (int b = 0; b < 4096; ++b) exact += f((a + 0.5) / 4096, (b + 0.5) / 4096);
  exact /= 4096.0 * 4096.0;
  double mse[3] = {0, 0, 0};
  const int pixels = 1024, spp = 64;
  for (int k = 0; k < 3; ++k) {
    PathSampler ps(kAll[k], 9, 32, 32, spp);
    double sumErr = 0;
    for (int p = 0; p < pixels; ++p) {
      double s = 0;
      for (int i = 0; i < spp; ++i) {
        ps.startPixelSample(p % 32, p / 32, uint32_t(i));
        const sph::Point2 q = ps.get2DPrecise(2, PathDim2::BsdfDirection);
        s += f(q.u, q.v);
      }
      const double err = s / spp - exact;
      mse[k] += err * err / pixels;
      sumErr += err;
    }
    // Zero mean: |mean error| within 4.4 standard errors (two-sided 1e-5).
    EXPECT_LT(std::fabs(sumErr / pixels), 4.4 * std::sqrt(mse[k] / pixels)) << name(kAll[k]);
  }
  EXPECT_LT(mse[1], mse[0] / 20) << "sobol-owen MSE " << mse[1] << " vs independent " << mse[0];
  EXPECT_LT(mse[2], mse[0] / 20) << "zsobol MSE " << mse[2] << " vs independent " << mse[0];
}

}  // namespace
}  // namespace sph::test::samplers
