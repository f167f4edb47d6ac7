// The scenes of scenes/materials/ (one per lobe of renderer/lobes/conductor.h, rough_dielectric.h,
// coated_diffuse.h, coated_conductor.h): each loads with its lobe named in the effect summary,
// renders finite with both estimators, and the two estimators agree (next-event estimation with
// MIS against the lobes' densities -- for the layered lobes their stochastic pdf() estimate --
// against BSDF sampling alone): a density that disagreed with the sampling, or MIS weights that
// did not sum to one, would shift one of the two means. 5 sigma of the difference of the means,
// fixed seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tests/renderer/test_support.h"

namespace sph::test::renderer {
using namespace sph::render;
using sph::render::render;  // the function, not the namespace
namespace {

struct MaterialScene {
  const char* file;
  const char* lobe;  // in the effect summary
};
const MaterialScene kScenes[] = {
    {"materials/conductor.json", "R.specular-conductor"},
    {"materials/rough-conductor.json", "R.glossy-conductor"},
    {"materials/rough-dielectric.json", "RT.glossy"},
    {"materials/coated-diffuse.json", "R.coated-diffuse"},
    {"materials/coated-conductor.json", "R.coated-conductor"},
};

class MaterialScenes : public ::testing::TestWithParam<MaterialScene> {};

TEST_P(MaterialScenes, FiniteAndBothEstimatorsAgree) {
  const MaterialScene& c = GetParam();
  auto s = loadScene(scenePath(c.file));
  EXPECT_NE(effectsSummary(*s).find(c.lobe), std::string::npos) << effectsSummary(*s);
  RenderSettings st = tiny(24, 18, 256);
  st.rng = "pcg32";
  st.seed = 7;
  Mean means[2];
  int k = 0;
  for (const char* integ : {"bsdf", "mis"}) {
    st.integrator = parseIntegrator(integ);
    const RenderOutput r = render(*s, st);
    EXPECT_EQ(r.stats.nonFinite, 0u) << c.file << " " << integ;
    for (float v : r.image.rgb) ASSERT_TRUE(std::isfinite(v) && v >= 0) << c.file << " " << integ;
    means[k++] = imageMean(r);
  }
  const double sigma = std::hypot(means[0].sigma, means[1].sigma);
  EXPECT_NEAR(means[0].value, means[1].value, 5 * sigma) << c.file << ": bsdf " << means[0].value << " mis " << means[1].value;
  EXPECT_LT(5 * sigma, 0.1 * means[1].value) << c.file << ": the comparison lacks resolution";
}

INSTANTIATE_TEST_SUITE_P(Lobes, MaterialScenes, ::testing::ValuesIn(kScenes), [](const auto& info) {
  std::string n = info.param.file + std::string("materials/").size();
  n = n.substr(0, n.find('.'));
  for (char& ch : n)
    if (ch == '-') ch = '_';
  return n;
});

}  // namespace
}  // namespace sph::test::renderer
