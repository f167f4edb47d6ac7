// The fade study end to end on a tiny image: rows and summaries for every step and sampler, the
// exact zero of the other dimensions where a pixel is one quadrature, the closed-form pixels and
// the reference's agreement with them, and the CSV/markdown outputs.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tools/fade/fade.h"

namespace sph::test::fade {
using namespace sph::fade;
namespace {

Options tiny() {
  Options o;
  o.scenes = {"hemisphere-ao"};
  o.depths = {1, 2};
  o.methods = {"cosine", "quad-sep", "uniform", "tri-sep"};
  o.rngs = {"halton"};
  o.ns = {96};
  o.width = 8, o.height = 6;
  o.refSpp = 1024;
  o.dumpPixels = 2;
  o.threads = 2;
  return o;
}

TEST(FadeRun, TinyStudy) {
  const Options o = tiny();
  const Results r = run(o);
  ASSERT_EQ(r.rows.size(), size_t(2 * 2 * 2 * 4));  // depths x pixel samples x integrators x methods
  ASSERT_EQ(r.steps.size(), size_t(2 * 2 * 2));
  for (const SamplerRow& x : r.rows) {
    SCOPED_TRACE(x.step.label() + " " + x.method);
    EXPECT_GT(x.mse, 0);
    EXPECT_GE(x.other, 0);
    for (double d : x.d) EXPECT_GT(d, 0);
    // Sphere set scored against the sphere: hemisphere sets sit near their plateaus 0.100 / 0.136.
    EXPECT_GT(x.d[0], 0.09);
    EXPECT_LT(x.d[0], 0.14);
    // A direction set whose rule is one pixel's quadrature: nothing else varies.
    if (x.step.depth == 1 && x.step.integrator == render::Integrator::Bsdf &&
        x.step.pixelSample == render::PixelSample::Center) {
      EXPECT_EQ(x.other, 0.0);
      EXPECT_DOUBLE_EQ(x.variance, x.sphere);
    }
    // Every sampler is unbiased: the squared bias estimate is noise (fixed seeds: within 30 %).
    EXPECT_LT(std::fabs(x.bias2), 0.3 * x.mse);
  }
  // The cosine sampler against the cosine measure has the lowest D_cos, and the highest D_sphere.
  const SamplerRow& cosine = r.rows[0];
  ASSERT_EQ(cosine.method, "cosine");
  for (size_t i = 1; i < 4; ++i) {
    EXPECT_LT(cosine.d[2], r.rows[i].d[2]);
    EXPECT_GT(cosine.d[0], r.rows[i].d[0]);
  }
  for (const StepSummary& s : r.steps) {
    SCOPED_TRACE(s.step.label());
    EXPECT_EQ(s.samplers, 4);
    EXPECT_EQ(s.pixels, 48);
    const bool closed = s.step.depth == 1 && s.step.pixelSample == render::PixelSample::Center;
    if (closed) {
      EXPECT_GT(s.exactPixels, 10);
      // The reference halves agree with the closed form to within their own noise (a wrong closed
      // form is off by far more than the 2 x 1024-spp noise).
      EXPECT_GT(s.exactCheckZ2, 0.2);
      EXPECT_LT(s.exactCheckZ2, 5.0);
    } else {
      EXPECT_EQ(s.exactPixels, 0);
    }
  }
  const std::string csv = rowsCsv(r), steps = stepsCsv(r), md = markdown(r, o);
  EXPECT_EQ(csv.rfind("scene,depth,integrator,pixel_sample,method,rng,n,mse,", 0), 0u);
  EXPECT_NE(csv.find("\nhemisphere-ao,2,mis,jitter,tri-sep,halton,96,"), std::string::npos);
  EXPECT_NE(steps.find("rho_mse_D_cos"), std::string::npos);
  EXPECT_NE(md.find("| hemisphere-ao d1 bsdf center | 96 |"), std::string::npos);
}

TEST(FadeRun, BadOptionsNameTheOption) {
  Options o = tiny();
  o.scenes = {"teapot"};
  EXPECT_THROW(
      try { validate(o); } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("--scenes: unknown scene 'teapot'"), std::string::npos);
        throw;
      },
      std::invalid_argument);
  o = tiny();
  o.pathSeeds = 1;
  EXPECT_THROW(validate(o), std::invalid_argument);
  o = tiny();
  o.methods = {"nosuch"};
  EXPECT_THROW(validate(o), std::invalid_argument);
}

}  // namespace
}  // namespace sph::test::fade
