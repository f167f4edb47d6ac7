// The spot and distant lights of the JSON scene: parameters, errors, effect names, and pbrt-v4's
// power of a spot light (the light-selection weight) against a numerical integral.
#include <map>

#include "renderer/scene.h"
#include "tests/renderer/test_support.h"

namespace sph::test::renderer {
using namespace sph::render;
namespace {

std::string sceneWith(const std::string& lights) {
  return R"({"camera": {"position": [0, 0, -3], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov": 40},
"materials": {"m": {"diffuse": 0.5}},
"spheres": [{"center": [0, 0, 0], "radius": 1, "material": "m"}],
"lights": [)" + lights + "]}";
}

std::string loadError(const std::string& lights) {
  const auto d = tempDir();
  writeText(d / "s.json", sceneWith(lights));
  try {
    loadScene((d / "s.json").string());
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(SceneLights, SpotAndDistantLoadWithPbrtDefaultsAndNameTheirEffects) {
  const auto d = tempDir();
  writeText(d / "s.json", sceneWith(R"({"type": "spot", "from": [0, 2, 0], "to": [0, 0, 0], "intensity": 3},
{"type": "distant", "from": [0, 0, -1], "to": [0, 0, 0], "radiance": [1, 2, 3]})"));
  const auto s = loadScene((d / "s.json").string());
  EXPECT_EQ(effectsSummary(*s).find("lights=spot+distant"), effectsSummary(*s).find("lights=")) << effectsSummary(*s);
  EXPECT_TRUE(sceneHasPointLight(*s));
  ASSERT_EQ(s->spotLights.size(), 1u);
  const SpotLight& sl = s->spotLights[0];
  EXPECT_NEAR(sl.cosFalloffEnd, std::cos(30 * M_PI / 180), 1e-7);  // pbrt-v4: coneangle 30, conedelta 5
  EXPECT_NEAR(sl.cosFalloffStart, std::cos(25 * M_PI / 180), 1e-7);
  EXPECT_EQ(sl.falloff({0, -1, 0}), 1.0f);
  EXPECT_EQ(sl.falloff(normalize(V3{0, -1, 0.7f})), 0.0f);  // 35 degrees off the axis
  // Smoothstep in cos theta: half way through the fade in cosine is 1/2.
  const float c = 0.5f * (sl.cosFalloffStart + sl.cosFalloffEnd);
  EXPECT_NEAR(sl.falloff({0, -c, std::sqrt(1 - c * c)}), 0.5, 1e-4);
  const float c4 = sl.cosFalloffEnd + 0.25f * (sl.cosFalloffStart - sl.cosFalloffEnd);
  EXPECT_NEAR(sl.falloff({0, -c4, std::sqrt(1 - c4 * c4)}), 0.25 * 0.25 * 2.5, 1e-4);
  ASSERT_EQ(s->distantLights.size(), 1u);
  EXPECT_EQ(s->distantLights[0].toLight.z, -1.0f);
  // pbrt-v4's DistantLight::Phi: pi r^2 L, r the radius of the scene's bounding sphere (sqrt 3).
  EXPECT_NEAR(s->lights.back().weight, M_PI * 3 * 2, 1e-5);
}

// The weight of a spot light is its power: the integral of I * falloff over the sphere.
TEST(SceneLights, SpotPowerIsTheIntegralOfItsIntensity) {
  const SpotLight sl = makeSpotLight({0, 0, 0}, {0, 0, 1}, V3(2), 40, 15);
  const int n = 200000;  // midpoint rule in cos theta (the falloff depends on it alone)
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double z = -1 + 2 * (i + 0.5) / n;
    sum += sl.falloff({float(std::sqrt(1 - z * z)), 0, float(z)});
  }
  EXPECT_NEAR(sl.power(), 2 * 2 * M_PI * sum * 2 / n, 1e-4 * sl.power());
}

// Errors name the file and the line of the light (line 4 of sceneWith's text).
TEST(SceneLights, BadSpotAndDistantParametersNameTheirLine) {
  std::string e = loadError(R"({"type": "spot", "from": [0, 2, 0], "to": [0, 2, 0], "intensity": 1})");
  EXPECT_NE(e.find("s.json:4: 'to' must differ from 'from'"), std::string::npos) << e;
  e = loadError(R"({"type": "spot", "from": [0, 2, 0], "to": [0, 0, 0], "intensity": 1, "coneangle": 10, "conedelta": 20})");
  EXPECT_NE(e.find("conedelta"), std::string::npos) << e;
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  e = loadError(R"({"type": "spot", "from": [0, 2, 0], "to": [0, 0, 0], "intensity": -1})");
  EXPECT_NE(e.find("intensity"), std::string::npos) << e;
  e = loadError(R"({"type": "distant", "from": [0, 2, 0], "to": [0, 0, 0], "L": 1})");
  EXPECT_NE(e.find("unknown distant light parameter"), std::string::npos) << e;
  EXPECT_NE(e.find("radiance"), std::string::npos) << e;
  e = loadError(R"({"type": "distant", "to": [0, 0, 0], "radiance": 1})");
  EXPECT_NE(e.find("needs 'from', 'to' and 'radiance'"), std::string::npos) << e;
  e = loadError(R"({"type": "area"})");
  EXPECT_NE(e.find("valid: point, spot, distant, environment"), std::string::npos) << e;
}

// --light-selection: the choice is recorded in the metadata when it is not power (so files
// rendered by power stay byte for byte), power gives the library's image, and an unknown name is
// an error listing the valid ones.
TEST(SceneLights, RenderLightSelectionOption) {
  const auto d = tempDir();
  // A sphere light and the environment: the BVH chooses the environment (outside the tree) with
  // probability 1/2, power selection in proportion to its power.
  const std::string exe = std::string(SPH_RENDER_EXE) + " " + scenePath("hemisphere/hemisphere-sun.json") +
                          " --width 16 --height 12 --spp 4 --threads 2";
  ASSERT_EQ(sph::test::support::runCommand(exe + " -o " + (d / "p.exr").string() + " 2>&1").status, 0);
  ASSERT_EQ(sph::test::support::runCommand(exe + " --light-selection power -o " + (d / "q.exr").string() + " 2>&1").status, 0);
  ASSERT_EQ(sph::test::support::runCommand(exe + " --light-selection bvh -o " + (d / "b.exr").string() + " 2>&1").status, 0);
  std::map<std::string, std::string> mp, mb;
  const Image p = readExr((d / "p.exr").string(), &mp), q = readExr((d / "q.exr").string());
  const Image b = readExr((d / "b.exr").string(), &mb);
  EXPECT_EQ(mp.count("lightSelection"), 0u);
  EXPECT_EQ(mb["lightSelection"], "bvh");
  EXPECT_EQ(p.rgb, q.rgb);
  EXPECT_NE(p.rgb, b.rgb);
  const auto bad = sph::test::support::runCommand(exe + " --light-selection nearest -o " + (d / "x.exr").string() + " 2>&1");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("bvh"), std::string::npos) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(d / "x.exr"));
}

}  // namespace
}  // namespace sph::test::renderer
