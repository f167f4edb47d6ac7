// Test integrands: exact integrals against brute-force product quadrature, and spec parsing.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "tools/quadrature/functions.h"
#include "tests/support/support.h"

namespace sph::test::quadrature {
using namespace sph::quad;
namespace {
using sph::test::support::kPi;
using disc::Measure;

// int f dmu by a midpoint rule in (z, phi) with n x 2n cells (z split at 0).
double bruteForce(const FunctionSpec& f, Measure mu, int n) {
  double sum = 0;
  for (int half = 0; half < 2; ++half) {
    if (half == 0 && mu != Measure::Sphere) continue;
    for (int i = 0; i < n; ++i) {
      const double z = half == 0 ? -(i + 0.5) / n : (i + 0.5) / n;
      const double r = std::sqrt(1 - z * z);
      for (int j = 0; j < 2 * n; ++j) {
        const double phi = kPi * (j + 0.5) / n;
        const Vec3 x{r * std::cos(phi), r * std::sin(phi), z};
        sum += evaluate(f, x) * disc::measureDensity(mu, x) * (1.0 / n) * (kPi / n);
      }
    }
  }
  return sum;
}

TEST(Functions, ExactIntegralsMatchBruteForce) {
  const Vec3 axis = normalize(Vec3{0.4, -0.3, 0.5});
  struct Case {
    const char* spec;
    double tol;  // brute-force accuracy: smooth ~1e-7, kinks ~1e-6, jumps ~1e-4 at n = 1000
  };
  for (const Case& c : {Case{"harmonic:l=5", 1e-6}, Case{"vmf:kappa=8", 1e-6}, Case{"clamped-cos", 1e-6},
                        Case{"cos-ggx:alpha=0.3", 1e-5}, Case{"cap:h=0.5", 3e-4}, Case{"cos-cap:h=0.8", 3e-4},
                        Case{"vmf:kappa=2", 1e-6}, Case{"cap:h=-0.3", 3e-4}})
    for (Measure mu : {Measure::Sphere, Measure::Hemisphere, Measure::Cosine}) {
      FunctionSpec f = parseFunction(c.spec);
      f.axis = axis;
      const double exact = exactIntegral(f, mu), bf = bruteForce(f, mu, 1000);
      EXPECT_NEAR(exact, bf, c.tol) << c.spec << " " << disc::toString(mu);
    }
}

TEST(Functions, KnownClosedForms) {
  // Normal axis: int z dmu = 1/2 (hemisphere), 2/3 (cosine), 1/4 (sphere).
  const FunctionSpec f = parseFunction("clamped-cos");
  EXPECT_NEAR(exactIntegral(f, Measure::Sphere), 0.25, 1e-15);
  EXPECT_NEAR(exactIntegral(f, Measure::Hemisphere), 0.5, 1e-14);
  EXPECT_NEAR(exactIntegral(f, Measure::Cosine), 2.0 / 3.0, 1e-14);
  // GGX normalization: int D(h.n) (h.n) dh = 1 over the hemisphere about the axis: cos-ggx with the
  // axis at the normal is that integral / (2 pi) against the hemisphere measure.
  for (double a : {0.1, 0.3, 1.0})
    EXPECT_NEAR(exactIntegral(parseFunction("cos-ggx:alpha=" + std::to_string(a)), Measure::Hemisphere) * 2 * kPi, 1.0, 1e-12)
        << a;
  // Down to the narrowest accepted lobe, on the sphere measure too (1/(4 pi) for the normal axis).
  for (const char* a : {"0.01", "0.001"}) {
    const FunctionSpec g = parseFunction(std::string("cos-ggx:alpha=") + a);
    EXPECT_NEAR(exactIntegral(g, Measure::Hemisphere) * 2 * kPi, 1.0, 1e-10) << a;
    EXPECT_NEAR(exactIntegral(g, Measure::Sphere) * 4 * kPi, 1.0, 1e-10) << a;
  }
  // Cap about the pole against the hemisphere: (1 - h) for h >= 0.
  EXPECT_NEAR(exactIntegral(parseFunction("cap:h=0.3"), Measure::Hemisphere), 0.7, 1e-14);
}

TEST(Functions, BadSpecsNameTheProblem) {
  auto msg = [](const char* s) {
    try {
      parseFunction(s);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg("gaussian").find("unknown function 'gaussian'"), std::string::npos);
  EXPECT_NE(msg("vmf").find("needs kappa"), std::string::npos);
  EXPECT_NE(msg("vmf:kappa=abc").find("kappa='abc' is not a number"), std::string::npos);
  EXPECT_NE(msg("cap:h=2").find("h must be in [-1, 1]"), std::string::npos);
  EXPECT_NE(msg("harmonic:l=2.5").find("l must be an integer"), std::string::npos);
  EXPECT_NE(msg("clamped-cos:h=1").find("unknown parameter 'h'"), std::string::npos);
  EXPECT_NE(msg("cap:h=0:axis=0/0/0").find("zero vector"), std::string::npos);
  EXPECT_NE(msg("cap:h=0:axis=1/2").find("X/Y/Z"), std::string::npos);
  // Narrower than the exact integral resolves: refused, not a wrong value or a Boost error.
  for (const char* s : {"cos-ggx:alpha=1e-4", "cos-ggx:alpha=1e-8", "cos-ggx:alpha=1e-9", "cos-ggx:alpha=0"})
    EXPECT_NE(msg(s).find("alpha must be in [0.001, 1]"), std::string::npos) << s << ": " << msg(s);
}

}  // namespace
}  // namespace sph::test::quadrature
