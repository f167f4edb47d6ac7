// Mitsuba 3's roughplastic in the Mitsuba reader: its defaults and mappings onto the renderer's
// rough plastic lobes (renderer/lobes/rough_plastic.h), a textured diffuse_reflectance, the
// refusals (a textured or anisotropic alpha, equal indices, a coating less dense than the
// outside), the uv of Mitsuba's cube (for textured cubes), and scenes/mitsuba/roughplastic.xml against its JSON twin roughplastic.json: per-pixel
// z-test of two renders of independent seeds with both variances (imgcheck: alpha 0.01 per pixel,
// 99 % of the pixels), image means within 2 %; fixed seeds.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "renderer/readers/mitsuba.h"
#include "renderer/render.h"
#include "renderer/scene.h"
#include "tests/readers/scene_files.h"
#include "tests/support/support.h"

namespace sph::test::readers {
using namespace sph::render;
using sph::render::render;  // the function, not the namespace
namespace {

namespace fs = std::filesystem;

// A fresh folder for the test's scene files; removed at the end.
struct TempDir {
  fs::path p = sph::test::support::tempDir("sph-roughplastic-");
  ~TempDir() { fs::remove_all(p); }
};

std::string scene(const std::string& body) {
  return std::string("<scene version=\"3.0.0\">\n") + R"(<sensor type="perspective"><float name="fov" value="40"/>
    <transform name="to_world"><lookat origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="16"/></film></sensor>)" +
         body + "</scene>";
}

const RoughPlasticParams& paramsOfMesh(const Scene& s, size_t mesh) {
  return s.materials[s.meshes[mesh].materials[0]].paramsOf<RoughPlasticDiffuse>();
}

TEST(MitsubaRoughPlastic, DefaultsAndMappings) {
  TempDir d;
  const auto s = sph::render::readers::readMitsubaScene(sph::test::readers::write(d.p, "s.xml", scene(R"(
    <shape type="rectangle"><bsdf type="twosided"><bsdf type="roughplastic"/></bsdf></shape>
    <shape type="rectangle"><bsdf type="twosided"><bsdf type="roughplastic"><string name="distribution" value="ggx"/>
      <float name="alpha" value="0.00001"/><string name="int_ior" value="diamond"/><float name="ext_ior" value="1.2"/>
      <boolean name="nonlinear" value="true"/><rgb name="specular_reflectance" value="0.6"/></bsdf></bsdf></shape>
    <shape type="rectangle"><bsdf type="twosided"><bsdf type="roughplastic">
      <texture type="checkerboard" name="diffuse_reflectance"/></bsdf></bsdf></shape>)")), {});
  ASSERT_EQ(s->meshes.size(), 3u);
  const Material& def = s->materials[s->meshes[0].materials[0]];
  EXPECT_EQ(def.lobeSet, kLobeBit<RoughPlasticSpecular> | kLobeBit<RoughPlasticDiffuse>);
  const RoughPlasticParams& p = paramsOfMesh(*s, 0);
  // Mitsuba's defaults: diffuse 0.5, specular 1, beckmann of alpha 0.1, polypropylene over air, linear.
  EXPECT_FLOAT_EQ(p.diffuse.value.y, 0.5f);
  EXPECT_FLOAT_EQ(p.specular.value.y, 1.0f);
  EXPECT_FLOAT_EQ(p.alpha.value, 0.1f);
  EXPECT_EQ(p.ggx.value, 0.0f);
  EXPECT_NEAR(p.ior.value, 1.49 / 1.000277, 1e-6);
  EXPECT_EQ(p.nonlinear.value, 0.0f);
  ASSERT_NE(p.tables, nullptr);
  EXPECT_EQ(p.tables, &roughInterfaceTables(false, 0.1f, p.ior.value));  // shared, not recomputed
  const RoughPlasticParams& q = paramsOfMesh(*s, 1);
  EXPECT_EQ(q.ggx.value, 1.0f);
  EXPECT_FLOAT_EQ(q.alpha.value, 1e-4f);  // Mitsuba holds alpha to >= 1e-4
  EXPECT_NEAR(q.ior.value, 2.419 / 1.2, 1e-6);
  EXPECT_EQ(q.nonlinear.value, 1.0f);
  EXPECT_FLOAT_EQ(q.specular.value.x, 0.6f);
  const Material& tex = s->materials[s->meshes[2].materials[0]];
  EXPECT_NE(tex.textured & kLobeBit<RoughPlasticDiffuse>, 0u);
  EXPECT_NEAR(tex.paramsOf<RoughPlasticDiffuse>().diffuse.value.x, 0.3f, 1e-5);  // the checkerboard's mean of 0.4 and 0.2
}

TEST(MitsubaRoughPlastic, RefusalsNameTheParameter) {
  TempDir d;
  const struct {
    const char* bsdf;
    const char* needle;
  } cases[] = {
      {"<bsdf type=\"roughplastic\"><texture type=\"checkerboard\" name=\"alpha\"/></bsdf>",
       "<bsdf type=\"roughplastic\">: 'alpha' of a roughplastic is a number in Mitsuba 3"},
      {"<bsdf type=\"roughplastic\"><float name=\"alpha_u\" value=\"0.1\"/><float name=\"alpha_v\" value=\"0.2\"/></bsdf>",
       "anisotropic roughness is not supported by Mitsuba's roughplastic"},
      {"<bsdf type=\"roughplastic\"><float name=\"int_ior\" value=\"1.3\"/><float name=\"ext_ior\" value=\"1.3\"/></bsdf>",
       "indices of refraction must differ"},
      {"<bsdf type=\"roughplastic\"><float name=\"int_ior\" value=\"1.2\"/><float name=\"ext_ior\" value=\"1.5\"/></bsdf>",
       "roughplastic.ior parameter: rough plastic index of refraction 0.8 is out of range [1, 10]"},
      {"<bsdf type=\"roughplastic\"><string name=\"distribution\" value=\"phong\"/></bsdf>", "distribution 'phong' (valid: beckmann, ggx)"},
  };
  for (const auto& c : cases) {
    const std::string path = sph::test::readers::write(d.p, "r.xml", scene(std::string("\n<shape type=\"rectangle\">\n") + c.bsdf + "</shape>"));
    const std::string e = sph::test::readers::errorOf(path);
    EXPECT_NE(e.find(c.needle), std::string::npos) << c.bsdf << "\n -> " << e;
    EXPECT_NE(e.find("r.xml:"), std::string::npos) << e;
  }
}

// A textured cube carries Mitsuba 3's uv: the 24 corners of src/shapes/cube.cpp (position, face
// normal, uv), each face mapped onto [0, 1]^2; the renderer holds v turned over (1 - v).
TEST(MitsubaCube, UvIsMitsubasPerFaceLayout) {
  struct Corner {
    float p[3], n[3], uv[2];
  };
  const Corner kMitsuba[] = {
      {{1, -1, -1}, {0, -1, 0}, {0, 1}}, {{1, -1, 1}, {0, -1, 0}, {1, 1}}, {{-1, -1, 1}, {0, -1, 0}, {1, 0}}, {{-1, -1, -1}, {0, -1, 0}, {0, 0}},
      {{1, 1, -1}, {0, 1, 0}, {0, 1}},   {{-1, 1, -1}, {0, 1, 0}, {1, 1}},  {{-1, 1, 1}, {0, 1, 0}, {1, 0}},   {{1, 1, 1}, {0, 1, 0}, {0, 0}},
      {{1, -1, -1}, {1, 0, 0}, {0, 1}},  {{1, 1, -1}, {1, 0, 0}, {1, 1}},   {{1, 1, 1}, {1, 0, 0}, {1, 0}},    {{1, -1, 1}, {1, 0, 0}, {0, 0}},
      {{1, -1, 1}, {0, 0, 1}, {0, 1}},   {{1, 1, 1}, {0, 0, 1}, {1, 1}},    {{-1, 1, 1}, {0, 0, 1}, {1, 0}},   {{-1, -1, 1}, {0, 0, 1}, {0, 0}},
      {{-1, -1, 1}, {-1, 0, 0}, {0, 1}}, {{-1, 1, 1}, {-1, 0, 0}, {1, 1}},  {{-1, 1, -1}, {-1, 0, 0}, {1, 0}}, {{-1, -1, -1}, {-1, 0, 0}, {0, 0}},
      {{1, 1, -1}, {0, 0, -1}, {0, 1}},  {{1, -1, -1}, {0, 0, -1}, {1, 1}}, {{-1, -1, -1}, {0, 0, -1}, {1, 0}}, {{-1, 1, -1}, {0, 0, -1}, {0, 0}},
  };
  TempDir d;
  const auto s = sph::render::readers::readMitsubaScene(sph::test::readers::write(d.p, "c.xml", scene(R"(
    <shape type="cube"><bsdf type="twosided"><bsdf type="diffuse"><texture type="checkerboard" name="reflectance"/></bsdf></bsdf></shape>)")), {});
  ASSERT_EQ(s->meshes.size(), 1u);
  const Mesh& m = s->meshes[0];
  ASSERT_EQ(m.indices.size(), 36u);
  ASSERT_EQ(m.uvs.size(), 36u);
  int matched = 0;
  for (size_t t = 0; t < 36; t += 3) {
    const V3 a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]], c = m.positions[m.indices[t + 2]];
    const V3 n = normalize(cross(b - a, c - a));
    for (size_t k = t; k < t + 3; ++k) {
      const V3 q = m.positions[m.indices[k]];
      for (const Corner& e : kMitsuba) {
        if (q.x != e.p[0] || q.y != e.p[1] || q.z != e.p[2] || dot(n, V3(e.n[0], e.n[1], e.n[2])) < 0.99f) continue;
        ++matched;
        EXPECT_EQ(m.uvs[k].u, e.uv[0]) << "corner " << q.x << " " << q.y << " " << q.z;
        EXPECT_EQ(m.uvs[k].v, 1 - e.uv[1]) << "corner " << q.x << " " << q.y << " " << q.z;
      }
    }
  }
  EXPECT_EQ(matched, 36);
}

TEST(MitsubaRoughPlastic, SceneMatchesItsJsonTwin) {
  const std::string dir = std::string(SPH_SOURCE_DIR) + "/scenes/mitsuba/";
  const auto xml = loadScene(dir + "roughplastic.xml", {{"spp", "64"}});
  const auto json = loadScene(dir + "roughplastic.json");
  const SceneFileSettings h = sceneFileSettings(*xml);
  ASSERT_EQ(h.spp, 64);
  ASSERT_EQ(h.maxDepth, 4);  // Mitsuba's max_depth 5
  // Every roughplastic of the file (wall, cube, two spheres) is the rough plastic pair.
  int plastics = 0;
  for (const Material& m : xml->materials) plastics += (m.lobes & kLobeBit<RoughPlasticSpecular>) != 0;
  EXPECT_EQ(plastics, 4);
  RenderSettings st;
  st.spp = *h.spp, st.maxDepth = *h.maxDepth, st.width = 80, st.height = 60;
  sph::test::readers::expectSameImage(*xml, *json, st, 1, 2, 0.02);
}

}  // namespace
}  // namespace sph::test::readers
