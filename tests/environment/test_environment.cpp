// The environment maps' pieces on their own: the two sphere <-> square mappings (round trips,
// known values, the equal-area property by chi-square), the piecewise-constant density, the
// sampling of a map against its pdf (chi-square, tests/common/chi2.h), the illuminance
// normalisation, and the header checks of image decoding.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "image/image.h"
#include "renderer/env.h"
#include "tests/common/chi2.h"
#include "tests/support/support.h"
#include "tests/environment/sky.h"

namespace sph::test::environment {
namespace {

using render::EnvironmentMap;
using render::EnvMapping;
using render::Uv;

constexpr double kAlpha = 0.01;  // significance of each chi-square test (fixed seeds)

Vec3 toVec3(V3 v) { return {v.x, v.y, v.z}; }
V3 toV3(const Vec3& v) { return {float(v.x), float(v.y), float(v.z)}; }

TEST(EnvMapping, EqualAreaRoundTripsAndStaysUnit) {
  for (int i = 0; i <= 64; ++i)
    for (int j = 0; j <= 64; ++j) {
      const Uv p{i / 64.0f, j / 64.0f};
      const V3 d = render::equalAreaSquareToSphere(p);
      ASSERT_NEAR(render::length(d), 1.0f, 2e-6f) << p.u << " " << p.v;
      const Uv q = render::equalAreaSphereToSquare(d);
      // The square's boundary is folded (its edges meet on the -z hemisphere): compare directions there.
      const V3 e = render::equalAreaSquareToSphere(q);
      EXPECT_LT(render::length(e - d), 1e-5f) << p.u << " " << p.v;
      if (i > 0 && i < 64 && j > 0 && j < 64) {
        EXPECT_NEAR(q.u, p.u, 2e-6f);
        EXPECT_NEAR(q.v, p.v, 2e-6f);
      }
    }
}

TEST(EnvMapping, EqualAreaKnownValues) {
  // Centre: +z; corners: -z; edge midpoints: the horizon on the axes (pbrt-v4's layout).
  auto near = [](V3 a, V3 b) { return render::length(a - b) < 1e-6f; };
  EXPECT_TRUE(near(render::equalAreaSquareToSphere({0.5f, 0.5f}), {0, 0, 1}));
  EXPECT_TRUE(near(render::equalAreaSquareToSphere({0, 0}), {0, 0, -1}));
  EXPECT_TRUE(near(render::equalAreaSquareToSphere({1, 1}), {0, 0, -1}));
  EXPECT_TRUE(near(render::equalAreaSquareToSphere({1, 0.5f}), {1, 0, 0}));
  EXPECT_TRUE(near(render::equalAreaSquareToSphere({0.5f, 1}), {0, 1, 0}));
  EXPECT_TRUE(near(render::equalAreaSquareToSphere({0, 0.5f}), {-1, 0, 0}));
}

TEST(EnvMapping, LatLongMatchesMitsubaConventions) {
  auto near = [](V3 a, V3 b) { return render::length(a - b) < 1e-6f; };
  EXPECT_TRUE(near(render::latLongToSphere({0.3f, 0}), {0, 1, 0}));      // v = 0: up (+y)
  EXPECT_TRUE(near(render::latLongToSphere({0, 0.5f}), {0, 0, -1}));     // u = 0: -z
  EXPECT_TRUE(near(render::latLongToSphere({0.25f, 0.5f}), {1, 0, 0}));  // u = 1/4: +x
  for (int i = 0; i < 32; ++i)
    for (int j = 1; j < 32; ++j) {
      const Uv p{(i + 0.5f) / 32, j / 32.0f};
      const Uv q = render::sphereToLatLong(render::latLongToSphere(p));
      EXPECT_NEAR(q.u, p.u, 1e-5f);
      EXPECT_NEAR(q.v, p.v, 1e-5f);
    }
}

// Uniform points of the square mapped by the equal-area map are uniform on the sphere.
TEST(EnvMapping, EqualAreaMapIsEqualAreaByChiSquare) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  sph::test::common::Options o;
  o.samples = 400000, o.alpha = kAlpha;
  const sph::test::common::Result r = sph::test::common::test(
      [&](int64_t) {
        sph::test::common::Sample s;
        s.valid = true, s.w = toVec3(render::equalAreaSquareToSphere({u01(rng), u01(rng)}));
        return s;
      },
      [](const Vec3&) { return 1 / (4 * M_PI); }, o);
  EXPECT_TRUE(r.passed) << r.message;
}

TEST(PiecewiseConstant2D, SamplesLandInCellsByTheirMassAndPdfIsTheDensity) {
  const std::vector<double> f = {0, 1, 3, 0, 2, 2};  // 3 x 2 cells, two of zero mass
  const render::PiecewiseConstant2D d(f, 3, 2);
  std::vector<int> count(6, 0);
  const int n = 80000;
  for (int k = 0; k < n; ++k) {
    float pdf = 0;
    const Uv p = d.sample((k + 0.5f) / n, float((k * 0.6180339887) - std::floor(k * 0.6180339887)), pdf);
    const int cell = std::min(int(p.v * 2), 1) * 3 + std::min(int(p.u * 3), 2);
    ++count[size_t(cell)];
    EXPECT_EQ(pdf, d.pdf(p));
    EXPECT_GT(pdf, 0);
  }
  for (int c = 0; c < 6; ++c) EXPECT_NEAR(count[size_t(c)] / double(n), f[size_t(c)] / 8.0, 0.002) << c;
  EXPECT_FLOAT_EQ(d.pdf({0.5f, 0.25f}), 1 / (8.0f / 6));  // density = f / mean(f)
  EXPECT_EQ(d.pdf({0.1f, 0.25f}), 0.0f);
  EXPECT_THROW(render::PiecewiseConstant2D({0, 0}, 2, 1), std::invalid_argument);
  EXPECT_THROW(render::PiecewiseConstant2D({1, -1}, 2, 1), std::invalid_argument);
}

// A rotation that is not an axis permutation, so that a frame mix-up cannot pass.
render::Frame tilted() {
  const float a = 0.7f, b = 0.4f;
  render::Frame f;
  f.t = {std::cos(a), std::sin(a), 0};
  f.b = {-std::sin(a) * std::cos(b), std::cos(a) * std::cos(b), std::sin(b)};
  f.n = render::cross(f.t, f.b);
  return f;
}

int mapHeight(EnvMapping m, int w) { return m == EnvMapping::EqualArea ? w : w / 2; }

V3 mapDirection(EnvMapping m, Uv p) {
  return tilted().toWorld(m == EnvMapping::EqualArea ? render::equalAreaSquareToSphere(p) : render::latLongToSphere(p));
}

V3 texelOf(const image::Image& img, int x, int y) { return {img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2)}; }

class MapSampling : public ::testing::TestWithParam<EnvMapping> {};

TEST_P(MapSampling, SampledDirectionsFollowThePdfByChiSquare) {
  const EnvironmentMap map(skyMap(GetParam(), 32, mapHeight(GetParam(), 32)), GetParam(), tilted());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  sph::test::common::Options o;
  o.samples = 1000000, o.alpha = kAlpha, o.thetaBins = 24, o.phiBins = 48;
  const sph::test::common::Result r = sph::test::common::test(
      [&](int64_t) {
        const float u1 = u01(rng), u2 = u01(rng);
        const EnvironmentMap::Sample s = map.sample(u1, u2);
        sph::test::common::Sample c;
        c.valid = s.pdf > 0, c.w = toVec3(s.wi), c.pdf = s.pdf;
        return c;
      },
      [&](const Vec3& w) { return double(map.pdf(toV3(w))); }, o);
  EXPECT_TRUE(r.passed) << r.message;
  EXPECT_NEAR(r.pdfIntegral, 1.0, 2e-3);
}

TEST_P(MapSampling, RadianceIsTheTexelAtItsPositionAndTheAverageIsBySolidAngle) {
  const EnvMapping m = GetParam();
  image::Image img = skyMap(m, 16, mapHeight(m, 16));
  const EnvironmentMap map(img, m, tilted());
  const bool grid = m == EnvMapping::MitsubaLatLong;
  // Each texel's position (a cell centre; a grid point for Mitsuba's lookup) returns that texel.
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Uv p{(x + 0.5f) / img.width, grid ? float(y) / float(img.height - 1) : (y + 0.5f) / img.height};
      const V3 L = map.radiance(mapDirection(m, p));
      for (int c = 0; c < 3; ++c) {
        if (grid)
          EXPECT_NEAR(L[c], img.at(x, y, c), 1e-4f * (1 + img.at(x, y, c))) << x << " " << y;
        else
          EXPECT_EQ(L[c], img.at(x, y, c)) << x << " " << y;
      }
    }
  if (grid) {
    // Mitsuba's lookup halfway between four grid points is their mean; past the last column it
    // wraps to the first.
    for (int y = 1; y + 1 < img.height; y += 3)
      for (int x : {2, img.width - 1}) {
        const int x1 = (x + 1) % img.width;
        const V3 want = (texelOf(img, x, y) + texelOf(img, x1, y) + texelOf(img, x, y + 1) + texelOf(img, x1, y + 1)) * 0.25f;
        const V3 L = map.radiance(mapDirection(m, {(x + 1.0f) / img.width, (y + 0.5f) / float(img.height - 1)}));
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(L[c], want[c], 1e-4f * (1 + want[c])) << x << " " << y;
      }
  }
  // A constant map: average = the constant, and the upward illuminance = pi (up to the texel-centre cosines).
  image::Image flat = img;
  std::fill(flat.rgb.begin(), flat.rgb.end(), 1.0f);
  const EnvironmentMap one(flat, m, tilted());
  EXPECT_FLOAT_EQ(one.average().x, 1.0f);
  EXPECT_NEAR(one.upIlluminance(), M_PI, 0.02 * M_PI);
}

INSTANTIATE_TEST_SUITE_P(Mappings, MapSampling,
                         ::testing::Values(EnvMapping::EqualArea, EnvMapping::LatLong, EnvMapping::MitsubaLatLong),
                         [](const auto& info) {
                           return info.param == EnvMapping::EqualArea ? "EqualArea"
                                  : info.param == EnvMapping::LatLong ? "LatLong"
                                                                       : "MitsubaLatLong";
                         });

TEST(EnvironmentMap, RefusesNegativeNonFiniteAndAllBlackMaps) {
  image::Image img;
  img.width = 2, img.height = 2, img.name = "m.exr";
  img.rgb.assign(12, 0.0f);
  EXPECT_THROW(EnvironmentMap(img, EnvMapping::EqualArea, zUpToYUp()), std::invalid_argument);
  img.rgb[4] = -1;
  EXPECT_THROW(EnvironmentMap(img, EnvMapping::EqualArea, zUpToYUp()), std::invalid_argument);
  img.rgb[4] = NAN;
  EXPECT_THROW(EnvironmentMap(img, EnvMapping::EqualArea, zUpToYUp()), std::invalid_argument);
  // Mitsuba's lookup needs two columns and three rows (its envmap's own limit), named with the file.
  img.rgb.assign(12, 1.0f);
  try {
    EnvironmentMap(img, EnvMapping::MitsubaLatLong, zUpToYUp());
    ADD_FAILURE() << "a 2 x 2 mitsuba-latlong map loaded";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("m.exr: a mitsuba-latlong map needs at least 2 x 3 texels"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------- image decoding for scene inputs

uint32_t crc32(const std::string& s) {
  uint32_t c = 0xffffffffu;
  for (unsigned char b : s) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}
std::string be32(uint32_t v) { return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)}; }

TEST(ImageDecoding, AHugeImageDeclaredInASmallFileIsAnErrorBeforeDecoding) {
  // A valid PNG signature and IHDR declaring 100000 x 100000 RGB pixels, in well under 1 KB.
  const std::string ihdr = "IHDR" + be32(100000) + be32(100000) + std::string("\x08\x02\x00\x00\x00", 5);
  const std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + be32(13) + ihdr + be32(crc32(ihdr)) + be32(0) + "IDAT" +
                          be32(crc32("IDAT")) + be32(0) + "IEND" + be32(crc32("IEND"));
  const auto dir = sph::test::support::tempDir("sph-env-");
  const std::string path = (dir / "huge.png").string();
  std::ofstream(path, std::ios::binary) << png;
  const image::ImageFileInfo info = image::readImageInfo(path);
  EXPECT_EQ(info.width, 100000);
  try {
    image::readLinearImage(path, uint64_t(1) << 40);
    FAIL() << "decoded a forged header";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("more than a file of"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  try {
    image::readLinearImage(path, 1000);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("above the limit"), std::string::npos) << e.what();
  }
}

TEST(ImageDecoding, PngIsDecodedFromSrgbAndExrIsKept) {
  EXPECT_FLOAT_EQ(image::srgbToLinear(0), 0);
  EXPECT_FLOAT_EQ(image::srgbToLinear(1), 1);
  EXPECT_NEAR(image::srgbToLinear(0.5f), 0.214041, 1e-6);      // ((0.5 + 0.055) / 1.055)^2.4
  EXPECT_NEAR(image::srgbToLinear(0.04f), 0.04 / 12.92, 1e-9);  // the linear segment
  const auto dir = sph::test::support::tempDir("sph-env-");
  image::Image img;
  img.width = 2, img.height = 1;
  img.rgb = {0.0f, 0.2140411f, 1.0f, 0.5f, 0.05f, 0.9f};
  image::writePng((dir / "a.png").string(), img);  // sRGB-encoded 8-bit
  const image::Image back = image::readLinearImage((dir / "a.png").string(), 100);
  for (size_t i = 0; i < img.rgb.size(); ++i) EXPECT_NEAR(back.rgb[i], img.rgb[i], 0.01f) << i;  // 8-bit steps
  const image::Image raw = image::readPng((dir / "a.png").string());  // the stored 8-bit codes / 255
  for (size_t i = 0; i < img.rgb.size(); ++i) EXPECT_EQ(back.rgb[i], image::srgbToLinear(raw.rgb[i])) << i;
  image::writeExr((dir / "a.exr").string(), img, {});
  EXPECT_EQ(image::readLinearImage((dir / "a.exr").string(), 100).rgb, img.rgb);
  EXPECT_THROW(image::readLinearImage((dir / "a.tga").string(), 100), std::runtime_error);
}

}  // namespace
}  // namespace sph::test::environment
