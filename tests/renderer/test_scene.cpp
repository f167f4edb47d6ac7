// Scene loading: errors name file:line; the effect set follows the assigned materials only.
#include <fstream>
#include <sstream>

#include "renderer/readers/material_rules.h"
#include "renderer/scene.h"
#include "tests/renderer/test_support.h"

namespace sph::test::renderer {
using namespace sph::render;
using sph::render::render;  // the function, not the namespace
namespace {

// Loads `path`, expects a std::runtime_error whose text starts with `prefix` and contains `part`.
void expectError(const std::string& path, const std::string& prefix, const std::string& part) {
  try {
    loadScene(path);
    FAIL() << "no error for " << path;
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(prefix, 0), 0u) << what;
    EXPECT_NE(what.find(part), std::string::npos) << what;
  }
}

const char* kCamera = R"("camera": {"position": [0, 0, -3], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov": 40})";

// docs/renderer.md's table of material parameters is the lobe list's (renderer/lobes/): a lobe
// added to the list, or a parameter changed in its table, fails here until the docs show it.
TEST(SceneDocs, MaterialParameterTableFollowsTheLobeList) {
  std::ifstream in(std::string(SPH_SOURCE_DIR) + "/docs/renderer.md");
  ASSERT_TRUE(in);
  std::stringstream doc;
  doc << in.rdbuf();
  const std::string table = readers::parameterTable();
  EXPECT_NE(doc.str().find(table), std::string::npos) << "docs/renderer.md should hold this table:\n" << table;
}

TEST(SceneParse, MalformedJsonNamesLine) {
  const auto d = tempDir();
  writeText(d / "s.json", std::string("{\n  ") + kCamera + ",\n  \"materials\": {\n    \"a\": {\"diffuse\": [1, 1, 1]\n  }\n}\n");
  // The object opened on line 4 is not closed before line 6.
  expectError((d / "s.json").string(), (d / "s.json").string() + ":", "syntax error");
}

TEST(SceneParse, UnknownMaterialParameterNamesItsLine) {
  const auto d = tempDir();
  writeText(d / "s.json", std::string("{\n") + kCamera + ",\n\"materials\": {\n  \"m\": {\n    \"diffuse\": 0.5,\n    \"shininess\": 3\n  }\n},\n"
                                                        "\"spheres\": [{\"center\": [0,0,0], \"radius\": 1, \"material\": \"m\"}]\n}\n");
  expectError((d / "s.json").string(), (d / "s.json").string() + ":6:", "unknown material parameter 'shininess'");
}

TEST(SceneParse, UnknownMaterialReferenceNamesLine) {
  const auto d = tempDir();
  writeText(d / "s.json", std::string("{\n") + kCamera + ",\n\"spheres\": [\n {\"center\": [0,0,0], \"radius\": 1,\n  \"material\": \"nope\"}\n]\n}\n");
  expectError((d / "s.json").string(), (d / "s.json").string() + ":5:", "unknown material 'nope'");
}

TEST(SceneParse, MissingFile) {
  expectError("/nonexistent/scene.json", "/nonexistent/scene.json:0:", "no such file");
}

// The reader is chosen by the extension (renderer/readers/readers.def); an unknown one is refused
// with the list of the known ones, whatever the file holds.
TEST(SceneParse, UnknownExtensionListsTheKnownReaders) {
  const auto d = tempDir();
  writeText(d / "s.x3d", "Shape \"sphere\"\n");
  expectError((d / "s.x3d").string(), (d / "s.x3d").string() + ":0:",
              "unknown scene type '.x3d' (known: .json (JSON scene), .obj/.OBJ (OBJ model), .pbrt (pbrt-v4 scene), "
              ".ply/.gz (PLY model), .xml (Mitsuba 3 scene))");
  writeText(d / "noext", "{}\n");
  expectError((d / "noext").string(), (d / "noext").string() + ":0:", "unknown scene type '' (known: .json");
}

TEST(SceneParse, MissingObjNamesSceneLine) {
  const auto d = tempDir();
  writeText(d / "s.json", std::string("{\n") + kCamera + ",\n\"meshes\": [\n  {\"file\": \"missing.obj\"}\n]\n}\n");
  expectError((d / "s.json").string(), (d / "s.json").string() + ":4:", "cannot open OBJ");
}

TEST(SceneParse, NanVertexNamesObjLine) {
  const auto d = tempDir();
  writeText(d / "m.obj", "v 0 0 0\nv 1 0 0\nv 0 nan 0\nf 1 2 3\n");
  expectError((d / "m.obj").string(), (d / "m.obj").string() + ":3:", "non-finite");
}

TEST(SceneParse, MalformedObjNumberAndFaceIndex) {
  const auto d = tempDir();
  writeText(d / "a.obj", "v 0 0 0\nv 1 0 zero\n");
  expectError((d / "a.obj").string(), (d / "a.obj").string() + ":2:", "malformed number");
  writeText(d / "b.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 7\n");
  expectError((d / "b.obj").string(), (d / "b.obj").string() + ":5:", "out of range");
}

// A lone carriage return ends a line for tinyobjloader, so it must for the validator too: found by
// fuzz_obj (a face after "#...\r" reached tinyobjloader unchecked and indexed an empty vertex
// array).
TEST(SceneParse, LoneCarriageReturnEndsAnObjLine) {
  const auto d = tempDir();
  writeText(d / "cr.obj", "# comment\rf 30 27 26\n");
  expectError((d / "cr.obj").string(), (d / "cr.obj").string() + ":2:", "out of range");
  writeText(d / "ok.obj", "v 0 0 0\rv 1 0 0\r\nv 0 1 0\rf 1 2 3\r");
  EXPECT_NO_THROW(loadScene((d / "ok.obj").string()));
}

// The MTL format repeats a single number into g and b: "Kd 0.5" is a grey, "Ke 5" a white light
// (tinyobjloader reads (0.5, 0, 0) and a red light).
TEST(SceneParse, MtlSingleNumberIsAGrey) {
  const auto d = tempDir();
  writeText(d / "m.mtl", "newmtl a\nKd 0.5\nKe 5\nnewmtl g\nillum 4\n");
  writeText(d / "m.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nusemtl a\nf 1 2 3\nusemtl g\nf 2 4 3\n");
  auto s = loadScene((d / "m.obj").string());
  ASSERT_EQ(s->materials.size(), 2u);
  const Material& a = s->materials[0];
  const V3 kd = a.paramsOf<Lambert>().reflectance.value;
  EXPECT_EQ(kd.x, 0.5f);
  EXPECT_EQ(kd.y, 0.5f);
  EXPECT_EQ(kd.z, 0.5f);
  EXPECT_EQ(a.emission.x, 5.0f);
  EXPECT_EQ(a.emission.y, 5.0f);
  EXPECT_EQ(a.emission.z, 5.0f);
  // A transparent model without Ni has the table's default index, 1.5 (not tinyobjloader's 1).
  const Material& g = s->materials[1];
  EXPECT_EQ(g.lobeSet, kSpecularT);
  EXPECT_EQ(g.paramsOf<SmoothDielectric>().ior.value, 1.5f);
}

// A missing mesh file is reported at the line of the scene file that names it (not at line 0),
// also when the key and its value are on different lines.
TEST(SceneParse, MissingObjOnALaterLineNamesThatLine) {
  const auto d = tempDir();
  writeText(d / "m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  writeText(d / "s.json", std::string("{\n") + kCamera + ",\n\"meshes\": [\n  {\"file\": \"m.obj\"},\n  {\"file\":\n    \"model.obj\"}\n]\n}\n");
  expectError((d / "s.json").string(), (d / "s.json").string() + ":5:", "mesh file: " + (d / "model.obj").string() + ": cannot open OBJ file");
}

TEST(SceneParse, UnknownMtlParameterNamesMtlLine) {
  const auto d = tempDir();
  writeText(d / "m.mtl", "newmtl a\nKd 0.5 0.5 0.5\nKx 1\n");
  writeText(d / "m.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n");
  expectError((d / "m.obj").string(), (d / "m.mtl").string() + ":3:", "unknown material parameter 'Kx'");
}

TEST(SceneParse, DegenerateTrianglesSkippedWithWarning) {
  const auto d = tempDir();
  writeText(d / "m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\n");
  auto s = loadScene((d / "m.obj").string());
  const auto w = sceneWarnings(*s);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("skipped 1 degenerate"), std::string::npos) << w[0];
}

// The lobe rules of the JSON reader come from the lobe tables: a lobe used alone, a required
// parameter, and a parameter given without its lobe (roughness without glossy used to load).
TEST(SceneParse, LobeRequestRulesNameTheKey) {
  const auto d = tempDir();
  struct Case {
    const char* material;
    int line;
    const char* error;
  };
  const Case cases[] = {
      {"{\"ior\": 1.5,\n \"diffuse\": 0.5}", 3, "a smooth dielectric ('ior') cannot be combined with diffuse/translucent/glossy/mirror/"},
      {"{\"glossy\": 0.5}", 3, "a glossy lobe needs 'roughness' (GGX roughness in [0.001, 1])"},
      {"{\"diffuse\": 0.5,\n \"roughness\": 0.3}", 4, "'roughness' applies only to a glossy lobe (set 'glossy')"},
      {"{\"diffuse\": 0.5,\n \"tint\": 0.3}", 4, "'tint' applies only to a smooth dielectric (set 'ior')"},
  };
  for (const Case& c : cases) {
    writeText(d / "s.json", std::string("{\n") + kCamera + ",\n\"materials\": {\"m\": " + c.material + "},\n"
                            "\"spheres\": [{\"center\": [0,0,0], \"radius\": 1, \"material\": \"m\"}]\n}\n");
    expectError((d / "s.json").string(), (d / "s.json").string() + ":" + std::to_string(c.line) + ":", c.error);
  }
}

TEST(SceneParse, EnergyGainingMaterialRejected) {
  const auto d = tempDir();
  writeText(d / "s.json", std::string("{\n") + kCamera + ",\n\"materials\": {\"m\": {\"diffuse\": 0.7, \"mirror\": 0.5}},\n"
                                                        "\"spheres\": [{\"center\": [0,0,0], \"radius\": 1, \"material\": \"m\"}]\n}\n");
  expectError((d / "s.json").string(), (d / "s.json").string() + ":3:", "more than it receives");
}

TEST(SceneParse, ObjAloneGetsDefaultCameraAndEnvironment) {
  auto s = loadScene(scenePath("cornell-box/cornell-box.obj"));
  EXPECT_NE(effectsSummary(*s).find("environment"), std::string::npos);
  RenderSettings st = tiny(16, 16, 2);
  const RenderOutput r = render(*s, st);
  // The model is framed: the centre pixel sees it, and so do at least a quarter of the pixels
  // (the rest see the radiance-1 environment).
  int env = 0;
  for (size_t p = 0; p < r.image.rgb.size() / 3; ++p) env += r.image.rgb[3 * p] == 1.0f;
  EXPECT_LT(env, 16 * 16 * 3 / 4);
  EXPECT_NE(r.image.rgb[3 * (8 * 16 + 8)], 1.0f);
}

TEST(Effects, DerivedFromAssignedMaterials) {
  EXPECT_EQ(effectsSummary(*loadScene(scenePath("cornell-box/cornell-box.json"))),
            "lobes=R.diffuse lights=area btdf=no spheres=no normals=no textures=no");
  // Unused glass, glossy and translucent materials do not enable their effects.
  EXPECT_EQ(effectsSummary(*loadScene(scenePath("hard/unused-material.json"))),
            "lobes=R.diffuse lights=area btdf=no spheres=no normals=no textures=no");
  EXPECT_EQ(effectsSummary(*loadScene(scenePath("glass-sphere/glass-sphere.json"))),
            "lobes=R.diffuse+RT.specular lights=area+environment btdf=yes spheres=yes normals=no textures=no");
  EXPECT_EQ(effectsSummary(*loadScene(scenePath("translucent-panel/translucent-panel.json"))),
            "lobes=R.diffuse+T.diffuse lights=area+environment btdf=yes spheres=yes normals=no textures=no");
  EXPECT_EQ(effectsSummary(*loadScene(scenePath("glossy/glossy.json"))),
            "lobes=R.diffuse+R.glossy+R.specular lights=area+environment btdf=no spheres=yes normals=no textures=no");
  // Vertex normals in an OBJ: the smooth-shading effect.
  EXPECT_EQ(effectsSummary(*loadScene(scenePath("hard/shading-normals.json"))),
            "lobes=R.diffuse lights=area+environment btdf=no spheres=no normals=yes textures=no");
  // Overriding the only emissive MTL material removes the area light.
  EXPECT_EQ(effectsSummary(*loadScene(scenePath("cornell-box/cornell-box-pointlight.json"))),
            "lobes=R.diffuse lights=point btdf=no spheres=no normals=no textures=no");
}

TEST(Effects, VariantCoversSceneAndIsRecorded) {
  auto s = loadScene(scenePath("cornell-box/cornell-box.json"));
  RenderSettings st = tiny(8, 8, 1);
  const RenderOutput a = render(*s, st);
  EXPECT_EQ(a.variant, "lobes=R.diffuse lights=area btdf=no spheres=no normals=no textures=no");
  EXPECT_EQ(a.metadata.at("effects"), a.effectsSummary);
  st.effects = EffectsMode::All;
  const RenderOutput b = render(*s, st);
  EXPECT_EQ(b.variant.find("lobes=R.diffuse+T.diffuse+R.glossy+R.specular+RT.specular"), 0u) << b.variant;
}

}  // namespace
}  // namespace sph::test::renderer
