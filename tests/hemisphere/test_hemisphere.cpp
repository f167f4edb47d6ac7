// hemisphere/hemisphere-ao.json at --pixel-sample center --max-depth 1 --integrator bsdf: each
// plane pixel is rho E times the weighted quadrature of the visible-direction indicator against
// the cosine measure. The render's pixel must equal `quadrature eval` on that pixel's dumped
// direction set, and the image's error against the closed form must be the quadrature's error.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "image/image.h"
#include "tests/renderer/test_support.h"

namespace sph::test::hemisphere {
namespace {

using sph::test::renderer::runCommand;
using sph::test::renderer::scenePath;
using sph::test::renderer::tempDir;

constexpr double kRho = 0.8, kEnv = 1.0;   // the plane's albedo, the environment's radiance
const std::array<double, 3> kCentre{0, 1, 0};  // the occluder
constexpr double kRadius = 0.5;
// The renderer sums float radiances (each f cos / p in float, a few ulps) into a double mean,
// stored as float: a pixel near 0.5 agrees with the double quadrature to ~1e-7; 1e-6 relative
// leaves room and is still far below any quadrature error at these N (> 1e-4).
constexpr double kRelTol = 1e-6;

struct Dump {
  double value = 0;
  std::array<double, 3> p{}, t{}, b{}, n{};
};

Dump readDump(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  Dump d;
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(std::sscanf(line.c_str(), "# pixel %*d,%*d value %lf", &d.value), 1) << line;
  std::getline(in, line);
  EXPECT_EQ(std::sscanf(line.c_str(), "# point %lf %lf %lf frame t %lf %lf %lf b %lf %lf %lf n %lf %lf %lf", &d.p[0],
                        &d.p[1], &d.p[2], &d.t[0], &d.t[1], &d.t[2], &d.b[0], &d.b[1], &d.b[2], &d.n[0], &d.n[1],
                        &d.n[2]),
            12)
      << line;
  return d;
}

double dot(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

struct Quad {
  double estimate = 0, exact = 0, error = 0;
};

struct PixelCase {
  Dump dump;
  Quad quad;
  double closedForm = 0;  // rho E (1 - mu_cos(occluded cap))
};

// Renders one pixel with its directions dumped, then evaluates the visible-cap indicator on them.
PixelCase runPixel(const std::filesystem::path& dir, const std::string& common, const std::string& method, int x, int y) {
  const std::string dirs = (dir / ("dirs-" + method + "-" + std::to_string(x) + "-" + std::to_string(y) + ".csv")).string();
  const auto r = runCommand(std::string(SPH_RENDER_EXE) + " " + common + " --debug-pixel " + std::to_string(x) + "," +
                            std::to_string(y) + " --dump-directions " + dirs + " 2>&1");
  EXPECT_EQ(r.status, 0) << r.out;
  PixelCase c;
  c.dump = readDump(dirs);
  const Dump& d = c.dump;
  EXPECT_EQ(d.p[1], 0.0) << "pixel " << x << "," << y << " is not on the plane";
  // The occluder's cap seen from p, in the shading frame.
  std::array<double, 3> w{kCentre[0] - d.p[0], kCentre[1] - d.p[1], kCentre[2] - d.p[2]};
  const double dist = std::sqrt(dot(w, w));
  for (double& v : w) v /= dist;
  const std::array<double, 3> a{dot(w, d.t), dot(w, d.b), dot(w, d.n)};
  const double h = std::sqrt(1 - kRadius * kRadius / (dist * dist));
  // The cap lies above the horizon (radius 0.5 < height 1), so mu_cos(cap) = a_z (1 - h^2).
  EXPECT_LE(std::acos(a[2]) + std::acos(h), M_PI / 2);
  c.closedForm = kRho * kEnv * (1 - a[2] * (1 - h * h));
  // The visible directions: the complementary cap, axis -a and height -h.
  char fn[256];
  std::snprintf(fn, sizeof fn, "cap:h=%.17g:axis=%.17g/%.17g/%.17g", -h, -a[0], -a[1], -a[2]);
  const auto q = runCommand(std::string(SPH_QUADRATURE_EXE) + " eval " + dirs + " --function " + fn +
                            " --measure cosine --weights pdf:" + method + " 2>&1");
  EXPECT_EQ(q.status, 0) << q.out;
  const size_t at = q.out.find("estimate");
  EXPECT_NE(at, std::string::npos) << q.out;
  if (at != std::string::npos) {
    EXPECT_EQ(std::sscanf(q.out.c_str() + at, "estimate %lf exact %lf error %lf", &c.quad.estimate, &c.quad.exact,
                          &c.quad.error),
              3)
        << q.out;
  }
  return c;
}

class HemisphereRender : public ::testing::TestWithParam<std::pair<const char*, const char*>> {};

// For every listed plane pixel: the image's pixel, the dump's value and rho E times the
// quadrature estimate agree to float rounding; the image's error against the closed form is rho E
// times the quadrature error; and the quadrature's exact integral is the closed form.
TEST_P(HemisphereRender, PixelIsTheQuadratureOfItsDirectionSet) {
  const auto [method, rng] = GetParam();
  const auto dir = tempDir();
  const std::string scene = scenePath("hemisphere/hemisphere-ao.json");
  // 96 = a full set of both methods (set mode: the pixel's directions are one point set).
  const std::string common = scene + " --pixel-sample center --max-depth 1 --integrator bsdf --spp 96 --seed 7 --threads 2" +
                             " --sampler " + method + " --rng " + rng;
  const std::string exr = (dir / "ao.exr").string();
  const auto r = runCommand(std::string(SPH_RENDER_EXE) + " " + common + " -o " + exr + " 2>&1");
  ASSERT_EQ(r.status, 0) << r.out;
  const sph::image::Image img = sph::image::readExr(exr);
  int checked = 0;
  double maxQuadError = 0;
  for (const auto& [x, y] : {std::pair{5, 40}, {32, 40}, {60, 44}, {32, 30}, {20, 25}, {45, 20}, {10, 15}}) {
    SCOPED_TRACE("pixel " + std::to_string(x) + "," + std::to_string(y));
    const PixelCase c = runPixel(dir, common, method, x, y);
    const double pixel = img.rgb[3 * (size_t(y) * img.width + x)];
    const double tol = kRelTol * std::fabs(pixel);
    EXPECT_EQ(float(pixel), float(c.dump.value));  // the dump reports the image's own pixel (%.9g: float exactly)
    EXPECT_NEAR(pixel, kRho * kEnv * c.quad.estimate, tol);
    EXPECT_NEAR(kRho * kEnv * c.quad.exact, c.closedForm, 1e-12);
    EXPECT_NEAR(pixel - c.closedForm, kRho * kEnv * c.quad.error, tol);
    maxQuadError = std::max(maxQuadError, std::fabs(c.quad.error));
    ++checked;
  }
  EXPECT_EQ(checked, 7);
  // The pixels do carry a quadrature error well above the agreement tolerance (the check is not vacuous).
  EXPECT_GT(maxQuadError, 1e3 * kRelTol);
}

// A sample with no first-bounce direction (here the camera ray misses the scene) makes the set no
// quadrature of the pixel: an error and no file. The option needs a debug pixel; the pixel-sample
// policy takes only its two names.
TEST(HemisphereRenderInput, BadRequestsAreErrors) {
  const auto dir = tempDir();
  const std::string scene = scenePath("hemisphere/hemisphere-ao.json"), dirs = (dir / "dirs.csv").string();
  const std::string exe = std::string(SPH_RENDER_EXE) + " " + scene;
  auto r = runCommand(exe + " --spp 2 --debug-pixel 32,0 --dump-directions " + dirs + " 2>&1");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("sample 0 of pixel 32,0 drew no first-bounce direction"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dirs));
  r = runCommand(exe + " --dump-directions " + dirs + " -o " + (dir / "x.exr").string() + " 2>&1");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("--dump-directions needs --debug-pixel"), std::string::npos) << r.out;
  r = runCommand(exe + " --pixel-sample centre -o " + (dir / "x.exr").string() + " 2>&1");
  EXPECT_NE(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("--pixel-sample"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.exr"));
}

INSTANTIATE_TEST_SUITE_P(Methods, HemisphereRender,
                         ::testing::Values(std::pair{"quad-sep", "halton"}, std::pair{"cosine", "sobol-owen"}),
                         [](const auto& info) {
                           std::string s = std::string(info.param.first);
                           for (char& ch : s)
                             if (ch == '-') ch = '_';
                           return s;
                         });

}  // namespace
}  // namespace sph::test::hemisphere
