// The same scene in pbrt-v4's and Mitsuba 3's formats renders the same image within noise: the
// field's Cornell box (bitterli/cornell-box: scene-v4.pbrt and mitsuba/scene_v3.xml, skipped when
// the field folder is absent) and scenes/pbrt/thin-gold.pbrt with its twin
// scenes/mitsuba/thin-gold.xml (thin dielectric, named and reflectance-given conductors, distant,
// spot and point lights). Each pair renders with independent seeds at the same settings and is
// compared by imgcheck's per-pixel z-test of the two means with both variances: alpha = 0.01 per
// pixel (Sidak over the channels), at least 99% of the pixels passing; fixed seeds.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "renderer/render.h"
#include "tests/readers/scene_files.h"

namespace sph::test::readers {
using namespace sph::render;
namespace {

namespace fs = std::filesystem;

void expectSameImage(const Scene& a, const Scene& b, const RenderSettings& st) {
  sph::test::readers::expectSameImage(a, b, st, 1, 2, 0.02);
}

TEST(CrossFormat, FieldCornellBoxPbrtMatchesMitsuba) {
  const std::string dir = std::string(SPH_SOURCE_DIR) + "/../shared/scenes/field/bitterli/cornell-box/";
  if (!fs::exists(dir + "scene-v4.pbrt") || !fs::exists(dir + "mitsuba/scene_v3.xml"))
    GTEST_SKIP() << "field scenes not present: " << dir << " (scene-v4.pbrt, mitsuba/scene_v3.xml)";
  auto pbrt = loadScene(dir + "scene-v4.pbrt");
  auto xml = loadScene(dir + "mitsuba/scene_v3.xml");
  // Both files: triangle (tent) filter of radius 1, maxdepth 65 / max_depth 65; rendered smaller.
  RenderSettings st;
  st.width = 40, st.height = 40, st.spp = 256, st.maxDepth = 6;
  expectSameImage(*pbrt, *xml, st);
}

TEST(CrossFormat, ThinGoldPbrtMatchesMitsuba) {
  const std::string dir = std::string(SPH_SOURCE_DIR) + "/scenes/";
  auto pbrt = loadScene(dir + "pbrt/thin-gold.pbrt");
  auto xml = loadScene(dir + "mitsuba/thin-gold.xml");
  const SceneFileSettings fp = sceneFileSettings(*pbrt), fx = sceneFileSettings(*xml);
  ASSERT_EQ(fp.maxDepth, 5);
  ASSERT_EQ(fx.maxDepth, 5);
  ASSERT_EQ(fp.lightSelection, LightSelection::Power);
  RenderSettings st;
  st.spp = 128, st.maxDepth = 5;
  expectSameImage(*pbrt, *xml, st);
}

}  // namespace
}  // namespace sph::test::readers
