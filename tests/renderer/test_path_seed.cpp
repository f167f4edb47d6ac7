// RenderSettings::pathSeed (render --path-seed): seeds the path sampler's numbers alone, so the
// fade study can vary the direction sets and the other dimensions apart. Unset it is --seed.
#include <gtest/gtest.h>

#include <string>

#include "renderer/render.h"

namespace sph::test::renderer {
using namespace sph::render;
using sph::render::render;  // the function, not the namespace
namespace {

std::string scene(const char* rel) { return std::string(SPH_SOURCE_DIR) + "/scenes/" + rel; }

RenderSettings small(const char* sampler, const char* rng, int depth, Integrator integ, PixelSample ps) {
  RenderSettings s;
  s.sampler = sampler, s.rng = rng, s.spp = 24, s.seed = 7;
  s.width = 16, s.height = 12, s.maxDepth = depth, s.integrator = integ, s.pixelSample = ps, s.threads = 2;
  return s;
}

TEST(PathSeed, UnsetIsTheSeedBitForBit) {
  const auto sc = loadScene(scene("cornell-box/cornell-box.json"));
  for (const char* rng : {"halton", "mt19937"}) {
    RenderSettings a = small("quad-sep", rng, 5, Integrator::Mis, PixelSample::Jitter);
    RenderSettings b = a;
    b.pathSeed = a.seed;
    const RenderOutput ra = render(*sc, a), rb = render(*sc, b);
    EXPECT_EQ(ra.image.rgb, rb.image.rgb) << rng;
    EXPECT_EQ(ra.metadata.count("pathSeed"), 0u);  // files of renders without it keep their bytes
    EXPECT_EQ(rb.metadata.at("pathSeed"), "7");
  }
}

// Ambient occlusion at depth 1 with centred pixels and BSDF sampling uses no path-sampler number:
// another path seed gives the same image, another seed another one.
TEST(PathSeed, OneQuadraturePerPixelDoesNotSeeIt) {
  const auto sc = loadScene(scene("hemisphere/hemisphere-ao.json"));
  RenderSettings a = small("quad-sep", "halton", 1, Integrator::Bsdf, PixelSample::Center);
  a.pathSeed = 100;
  RenderSettings b = a, c = a;
  b.pathSeed = 101;
  c.seed = 8;
  const RenderOutput ra = render(*sc, a), rb = render(*sc, b), rc = render(*sc, c);
  EXPECT_EQ(ra.image.rgb, rb.image.rgb);
  EXPECT_NE(ra.image.rgb, rc.image.rgb);
}

// With jitter and MIS the path seed moves the camera rays and the light samples but leaves every
// direction the pixel's direction source deals where it was; the seed does the opposite.
TEST(PathSeed, ChangesOnlyThePathSamplersStream) {
  const auto sc = loadScene(scene("hemisphere/hemisphere-sun.json"));
  RenderSettings a = small("quad-sep", "halton", 1, Integrator::Mis, PixelSample::Jitter);
  a.pathSeed = 100;
  RenderSettings b = a, c = a;
  b.pathSeed = 101;
  c.seed = 8;
  const RenderOutput ra = render(*sc, a), rb = render(*sc, b), rc = render(*sc, c);
  EXPECT_NE(ra.image.rgb, rb.image.rgb);
  EXPECT_NE(ra.image.rgb, rc.image.rgb);
  for (RenderSettings* s : {&a, &b, &c}) s->debugX = 8, s->debugY = 11;  // a plane pixel
  const RenderOutput da = render(*sc, a), db = render(*sc, b), dc = render(*sc, c);
  ASSERT_EQ(da.debugFirstBounces.size(), 24u);
  ASSERT_EQ(db.debugFirstBounces.size(), 24u);
  ASSERT_EQ(dc.debugFirstBounces.size(), 24u);
  int samePoint = 0, sameDirC = 0, samePointC = 0;
  for (size_t i = 0; i < 24; ++i) {
    ASSERT_TRUE(da.debugFirstBounces[i].found && db.debugFirstBounces[i].found && dc.debugFirstBounces[i].found);
    EXPECT_EQ(da.debugFirstBounces[i].w, db.debugFirstBounces[i].w) << "sample " << i;
    samePoint += da.debugFirstBounces[i].p == db.debugFirstBounces[i].p;
    sameDirC += da.debugFirstBounces[i].w == dc.debugFirstBounces[i].w;
    samePointC += da.debugFirstBounces[i].p == dc.debugFirstBounces[i].p;
  }
  EXPECT_EQ(samePoint, 0);    // the jitter follows the path seed
  EXPECT_EQ(sameDirC, 0);     // the directions follow the seed
  EXPECT_EQ(samePointC, 24);  // ... and the jitter does not
}

// With --diffuse-points path-sampler the sets' points come from the path sampler, and still
// from --seed: another path seed keeps them.
TEST(PathSeed, PathSamplerPointsOfTheSetsStayOnTheSeed) {
  const auto sc = loadScene(scene("hemisphere/hemisphere-ao.json"));
  RenderSettings a = small("quad-sep", "halton", 1, Integrator::Bsdf, PixelSample::Jitter);
  a.diffusePoints = DiffusePoints::PathSampler, a.pathSampler = PathSamplerKind::SobolOwen;
  a.pathSeed = 100, a.debugX = 8, a.debugY = 11;
  RenderSettings b = a, c = a;
  b.pathSeed = 101;
  c.seed = 8;
  const RenderOutput da = render(*sc, a), db = render(*sc, b), dc = render(*sc, c);
  ASSERT_EQ(da.debugFirstBounces.size(), 24u);
  int sameC = 0;
  for (size_t i = 0; i < 24; ++i) {
    EXPECT_EQ(da.debugFirstBounces[i].w, db.debugFirstBounces[i].w) << "sample " << i;
    EXPECT_NE(da.debugFirstBounces[i].p, db.debugFirstBounces[i].p) << "sample " << i;
    sameC += da.debugFirstBounces[i].w == dc.debugFirstBounces[i].w;
  }
  EXPECT_EQ(sameC, 0);
}

}  // namespace
}  // namespace sph::test::renderer
