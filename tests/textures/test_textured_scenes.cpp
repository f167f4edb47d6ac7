// Textures in scenes: the texture coordinates a hit carries (mesh corner uv interpolated, pbrt-v4's
// default triangle and sphere parameterisations), a checkerboard seen through known pixels in
// every scene format (pbrt-v4, Mitsuba 3, JSON, OBJ/MTL), the bundled pbrt-v4 and Mitsuba 3
// textured scenes against each other, the kTextures effect bit, and refusals of bad textures.
//
// Statistics: a diffuse surface of reflectance R alone under a constant environment of radiance 1
// has radiance exactly R, so a block of pixels inside one checker cell has mean R; the test is a
// z-test of the block mean against R with the renders' own variance of the mean, |z| < 4 per
// channel (two-sided alpha 6.3e-5 each; fixed seeds, so the outcome is deterministic).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "image/image.h"
#include "renderer/rays.h"
#include "renderer/render.h"
#include "tests/readers/scene_files.h"
#include "tests/support/support.h"
#include "renderer/scene.h"
#include "renderer/textures/imagemap.h"
#include "tools/imgcheck/imgcheck.h"

namespace sph::test::textures {
using namespace sph::render;
using sph::render::render;  // the function, not the namespace
namespace {

namespace fs = std::filesystem;
using sph::test::readers::errorOf;
using sph::test::readers::write;

fs::path tempDir() { return sph::test::support::tempDir("sph-texscene-"); }
// ---------------------------------------------------------------- texture coordinates at hits

Hit shoot(const Scene& s, V3 o, V3 d) {
  const RayQuery<kAllEffects> q(s);
  Hit h;
  EXPECT_TRUE(q.intersect(o, normalize(d), h));
  return h;
}

TEST(TextureCoordinates, MeshCornersInterpolateAndWithoutUvArePbrtV4sDefault) {
  Scene s;
  Material m;
  m.set("diffuse", V3(0.5f));
  m.finalize();
  s.materials.push_back(m);
  Mesh a;  // the triangle (0,0,0) (1,0,0) (0,1,0) with uv at its corners
  a.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  a.indices = {0, 1, 2};
  a.materials = {0};
  a.uvs = {{0.2f, 0.1f}, {0.6f, 0.3f}, {0.4f, 0.9f}};
  Mesh b = a;  // the same triangle moved to z = -1, without uv
  for (V3& p : b.positions) p.z = -1;
  b.uvs.clear();
  s.meshes = {a, b};
  s.build();
  // Barycentrics (b1, b2) = (0.25, 0.5) at p = (0.25, 0.5): uv = 0.25 uv0 + 0.25 uv1 + 0.5 uv2.
  const Hit h = shoot(s, {0.25f, 0.5f, 1}, {0, 0, -1});
  EXPECT_NEAR(h.uv.u, 0.25f * 0.2f + 0.25f * 0.6f + 0.5f * 0.4f, 1e-6f);
  EXPECT_NEAR(h.uv.v, 0.25f * 0.1f + 0.25f * 0.3f + 0.5f * 0.9f, 1e-6f);
  // Without uv: corners (0,0), (1,0), (1,1) (pbrt-v4's Triangle), uv = (b1 + b2, b2).
  Scene s2;
  s2.materials = s.materials;
  s2.meshes = {b};
  s2.build();
  const Hit g = shoot(s2, {0.25f, 0.5f, 1}, {0, 0, -1});
  EXPECT_NEAR(g.uv.u, 0.75f, 1e-6f);
  EXPECT_NEAR(g.uv.v, 0.5f, 1e-6f);
}

TEST(TextureCoordinates, DegenerateTrianglesDropTheirUvWithThem) {
  Scene s;
  Material m;
  m.finalize();
  s.materials.push_back(m);
  Mesh a;
  a.positions = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}};
  a.indices = {0, 1, 2, 0, 1, 3};  // the first is degenerate (collinear)
  a.materials = {0, 0};
  a.uvs = {{9, 9}, {9, 9}, {9, 9}, {0, 0}, {1, 0}, {0, 1}};
  s.meshes = {a};
  s.build();
  ASSERT_EQ(s.meshes[0].uvs.size(), 3u);
  const Hit h = shoot(s, {0.5f, 0.25f, 1}, {0, 0, -1});
  EXPECT_NEAR(h.uv.u, 0.5f, 1e-6f);
  EXPECT_NEAR(h.uv.v, 0.25f, 1e-6f);
}

TEST(TextureCoordinates, SphereIsPbrtV4sPhiAndTheta) {
  Scene s;
  Material m;
  m.finalize();
  s.materials.push_back(m);
  s.spheres.push_back({{0, 0, 0}, 1, 0});
  Sphere turned{{5, 0, 0}, 1, 0};
  turned.axisX = {0, 1, 0}, turned.axisY = {-1, 0, 0}, turned.axisZ = {0, 0, 1};  // object x along world y
  s.spheres.push_back(turned);
  s.build();
  // u = phi / 2 pi (phi = atan2(y, x) in [0, 2 pi)), v = 1 - theta / pi (theta from +z).
  struct Case {
    V3 o, d;
    float u, v;
  } cases[] = {
      {{3, 0, 0}, {-1, 0, 0}, 0.0f, 0.5f},     // +x: phi 0, on the equator
      {{0, 3, 0}, {0, -1, 0}, 0.25f, 0.5f},    // +y: phi = pi / 2
      {{-3, 0, 0.001f}, {1, 0, 0}, 0.5f, 0.5f},  // -x
      {{0, -3, 0}, {0, 1, 0}, 0.75f, 0.5f},    // -y: phi = 3 pi / 2
      {{0.001f, 0, 3}, {0, 0, -1}, 0.0f, 1.0f},  // the +z pole
      {{0.001f, 0, -3}, {0, 0, 1}, 0.0f, 0.0f},  // the -z pole
      {{std::sqrt(0.5f), 0, 3}, {0, 0, -1}, 0.0f, 0.75f},  // theta = pi / 4
      {{5, 3, 0}, {0, -1, 0}, 0.0f, 0.5f},     // the turned sphere's object +x
  };
  for (const Case& c : cases) {
    const Hit h = shoot(s, c.o, c.d);
    EXPECT_NEAR(h.uv.u, c.u, 2e-3f) << c.o.x << " " << c.o.y << " " << c.o.z;
    EXPECT_NEAR(h.uv.v, c.v, 2e-3f) << c.o.x << " " << c.o.y << " " << c.o.z;
  }
}

// ---------------------------------------------------------------- a checkerboard in every format

const V3 kTex1{0.8f, 0.6f, 0.4f}, kTex2{0.2f, 0.3f, 0.1f};

// Renders a scene in which the unit square [0, 1]^2 of the plane z = 0 (uv = (x, y) in the
// renderer's orientation) fills the 32 x 32 view from z = 1.2, and tests the four blocks of 6 x 6
// pixels around the quadrants' centres: uv cell (0, 0) and (1, 1) of a 2 x 2 checkerboard are
// `tex1`, the others `tex2` (or the texels of an image laid out the same way).
void expectCheckerQuadrants(const Scene& scene, V3 tex1, V3 tex2, uint64_t seed) {
  RenderSettings st;
  st.spp = 64, st.maxDepth = 4, st.width = 32, st.height = 32, st.seed = seed;
  const RenderOutput r = render(scene, st);
  EXPECT_NE(r.effectsSummary.find("textures=yes"), std::string::npos) << r.effectsSummary;
  // Image top-left is uv (0, 1): cell (0, 1), tex2; top-right cell (1, 1), tex1.
  struct Block {
    int x0, y0;
    V3 want;
    const char* name;
  } blocks[] = {{4, 4, tex2, "top-left"}, {22, 4, tex1, "top-right"}, {4, 22, tex1, "bottom-left"}, {22, 22, tex2, "bottom-right"}};
  for (const Block& b : blocks)
    for (int c = 0; c < 3; ++c) {
      double mean = 0, var = 0;
      for (int y = b.y0; y < b.y0 + 6; ++y)
        for (int x = b.x0; x < b.x0 + 6; ++x) {
          const size_t i = 3 * (size_t(y) * 32 + size_t(x)) + size_t(c);
          mean += r.image.rgb[i], var += r.variance.rgb[i];
        }
      mean /= 36, var /= 36.0 * 36.0;
      const double z = (mean - b.want[c]) / std::sqrt(std::max(var, 1e-30));
      EXPECT_LT(std::fabs(z), 4.0) << b.name << " channel " << c << ": mean " << mean << ", want " << b.want[c];
    }
}

std::string rgb(V3 c) {
  return std::to_string(c.x) + " " + std::to_string(c.y) + " " + std::to_string(c.z);
}

TEST(TexturedScenes, PbrtCheckerboardThroughKnownPixels) {
  const fs::path d = tempDir();
  const std::string f = write(d, "c.pbrt",
                              "Scale -1 1 1\nLookAt 0.5 0.5 1.2  0.5 0.5 0  0 1 0\nCamera \"perspective\" \"float fov\" 40\n"
                              "PixelFilter \"box\"\nWorldBegin\nLightSource \"infinite\" \"rgb L\" [1 1 1]\n"
                              "Texture \"c\" \"spectrum\" \"checkerboard\" \"float uscale\" 2 \"float vscale\" 2 \"rgb tex1\" [" +
                                  rgb(kTex1) + "] \"rgb tex2\" [" + rgb(kTex2) +
                                  "]\nMaterial \"diffuse\" \"texture reflectance\" \"c\"\n"
                                  "Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 1 1 0 0 1 0] \"integer indices\" [0 1 2 0 2 3] "
                                  "\"point2 uv\" [0 0 1 0 1 1 0 1]\n");
  expectCheckerQuadrants(*loadScene(f), kTex1, kTex2, 1);
}

// Mitsuba 3's disk carries (r, phi / 2 pi) and Mitsuba reads images from the top row: a 2 x 2
// image on the unit disk facing the camera shows its top row on the half y > 0 (phi < pi), its
// left column inside r < 1/2. Four 6 x 6-pixel blocks (inner/outer ring, upper/lower half) under
// a constant environment of radiance 1 show the texels (|z| < 4 per channel, fixed seed).
TEST(TexturedScenes, MitsubaDiskShowsItsImageWhereMitsubaPutsIt) {
  const fs::path d = tempDir();
  image::Image img;
  img.width = 2, img.height = 2;
  const V3 texels[4] = {{0.9f, 0.1f, 0.1f}, {0.1f, 0.9f, 0.1f}, {0.1f, 0.1f, 0.9f}, {0.8f, 0.8f, 0.2f}};  // row-major, top row first
  for (const V3& t : texels) img.rgb.insert(img.rgb.end(), {t.x, t.y, t.z});
  image::writeExr((d / "quads.exr").string(), img, {});
  const auto s = loadScene(write(d, "disk.xml", R"(<scene version="3.0.0">
  <sensor type="perspective"><float name="fov" value="40"/>
    <transform name="to_world"><lookat origin="0, 0, 3" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="64"/><integer name="height" value="64"/><rfilter type="box"/></film></sensor>
  <emitter type="constant"><rgb name="radiance" value="1, 1, 1"/></emitter>
  <shape type="disk"><bsdf type="diffuse"><texture type="bitmap" name="reflectance">
    <string name="filename" value="quads.exr"/><string name="filter_type" value="nearest"/></texture></bsdf></shape>
</scene>
)"));
  RenderSettings st;
  st.spp = 64, st.maxDepth = 2, st.seed = 3;
  const RenderOutput r = render(*s, st);
  ASSERT_EQ(r.image.width, 64);
  // The unit disk spans 64 / (2 * 3 tan 20 deg) = 29.3 pixels per unit about the image centre.
  struct Block {
    int y0;
    V3 want;
    const char* name;
  } blocks[] = {{6, texels[1], "outer upper (top right)"}, {22, texels[0], "inner upper (top left)"},
                {36, texels[2], "inner lower (bottom left)"}, {52, texels[3], "outer lower (bottom right)"}};
  for (const Block& b : blocks)
    for (int c = 0; c < 3; ++c) {
      double mean = 0, var = 0;
      for (int y = b.y0; y < b.y0 + 6; ++y)
        for (int x = 29; x < 35; ++x) {
          const size_t i = 3 * (size_t(y) * 64 + size_t(x)) + size_t(c);
          mean += r.image.rgb[i], var += r.variance.rgb[i];
        }
      mean /= 36, var /= 36.0 * 36.0;
      const double z = (mean - b.want[c]) / std::sqrt(std::max(var, 1e-30));
      EXPECT_LT(std::fabs(z), 4.0) << b.name << " channel " << c << ": mean " << mean << ", want " << b.want[c];
    }
}

std::string jsonScene(const std::string& diffuse, const std::string& meshes) {
  return "{\"image\": {\"width\": 32, \"height\": 32},\n"
         " \"camera\": {\"position\": [0.5, 0.5, 1.2], \"look_at\": [0.5, 0.5, 0], \"up\": [0, 1, 0], \"fov\": 40},\n"
         " \"materials\": {\"m\": {\"diffuse\": " + diffuse + "}},\n \"meshes\": [" + meshes + "],\n"
         " \"lights\": [{\"type\": \"environment\", \"radiance\": [1, 1, 1]}]}\n";
}
const std::string kJsonQuad = "{\"material\": \"m\", \"vertices\": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]], \"triangles\": [[0,1,2,3]], "
                              "\"uv\": [[0,0],[1,0],[1,1],[0,1]]}";
std::string jsonRgb(V3 c) {
  std::string s = "[";  // appended, not summed: GCC 12 warns falsely (-Wrestrict) on "[" + temporaries
  return s.append(std::to_string(c.x)).append(", ").append(std::to_string(c.y)).append(", ").append(std::to_string(c.z)).append("]");
}

TEST(TexturedScenes, JsonCheckerboardThroughKnownPixels) {
  const fs::path d = tempDir();
  const std::string tex = "{\"texture\": \"checkerboard\", \"uscale\": 2, \"vscale\": 2, \"tex1\": " + jsonRgb(kTex1) +
                          ", \"tex2\": {\"texture\": \"scale\", \"tex\": " + jsonRgb(kTex2) + ", \"scale\": 1}}";
  expectCheckerQuadrants(*loadScene(write(d, "c.json", jsonScene(tex, kJsonQuad))), kTex1, kTex2, 2);
}

// A 4 x 4 sRGB PNG laid out as the checkerboard: file rows 0-1 (the top, v > 0.5) tex2 | tex1,
// rows 2-3 tex1 | tex2. Returns the decoded texel values (tex1, tex2) as the renderer reads them.
std::pair<V3, V3> writeCheckerPng(const std::string& path) {
  image::Image img;
  img.width = img.height = 4;
  img.rgb.resize(img.values());
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      const V3 c = ((x < 2) == (y < 2)) ? kTex2 : kTex1;
      for (int k = 0; k < 3; ++k) img.rgb[3 * size_t(4 * y + x) + size_t(k)] = c[k];
    }
  image::writePng(path, img);  // sRGB 8-bit codes
  const auto t = tex::loadTexelImage(path, tex::ImageEncoding::Srgb);
  return {t->texel(3, 0, tex::WrapMode::Clamp), t->texel(0, 0, tex::WrapMode::Clamp)};
}

TEST(TexturedScenes, JsonImagemapAndObjMtlMapKdThroughKnownPixels) {
  const fs::path d = tempDir();
  const auto [t1, t2] = writeCheckerPng((d / "c.png").string());
  // Point filtering: the 6 x 6 blocks stay inside one texel's quarter of the square.
  const std::string img = "{\"texture\": \"imagemap\", \"file\": \"c.png\", \"filter\": \"point\"}";
  expectCheckerQuadrants(*loadScene(write(d, "i.json", jsonScene(img, kJsonQuad))), t1, t2, 3);
  // OBJ with vt (their own index stream) and an MTL map_Kd (bilinear: the blocks lie inside the
  // texels' centres' cells, where a 4 x 4 image with 2 x 2 blocks of equal texels is constant).
  write(d, "q.mtl", "newmtl t\nKd 1 1 1\nmap_Kd c.png\n");
  write(d, "q.obj", "mtllib q.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 1\nvt 0 0\nvt 1 0\nvt 1 1\nusemtl t\nf 1/2 2/3 3/4 4/1\n");
  const std::string obj = jsonScene("0.5", "{\"file\": \"q.obj\"}");
  const std::string objScene = write(d, "o.json", obj.substr(0, obj.find("\"materials\"")) + obj.substr(obj.find("\"meshes\"")));
  const auto s = loadScene(objScene);
  expectCheckerQuadrants(*s, t1, t2, 4);
  const auto& inputs = sceneInputs(*s);
  EXPECT_NE(std::find(inputs.begin(), inputs.end(), (d / "c.png").string()), inputs.end());
}

TEST(TexturedScenes, MitsubaCheckerboardThroughKnownPixels) {
  const fs::path d = tempDir();
  auto rgbAttr = [](V3 c) { return std::to_string(c.x) + ", " + std::to_string(c.y) + ", " + std::to_string(c.z); };
  // Mitsuba's rectangle uv on the square is (x, y) and its checkerboard's colour is color0 where
  // both fractional parts of uv are on the same side of 0.5: the cells (0, 0) and (1, 1), the
  // image's bottom-left and top-right (Mitsuba's lookat puts world +x to the right).
  const std::string f = write(d, "c.xml",
      "<scene version=\"3.0.0\">\n"
      " <sensor type=\"perspective\"><float name=\"fov\" value=\"40\"/>\n"
      "  <transform name=\"to_world\"><lookat origin=\"0.5, 0.5, 1.2\" target=\"0.5, 0.5, 0\" up=\"0, 1, 0\"/></transform>\n"
      "  <film type=\"hdrfilm\"><integer name=\"width\" value=\"32\"/><integer name=\"height\" value=\"32\"/>"
      "<rfilter type=\"box\"/></film></sensor>\n"
      " <emitter type=\"constant\"><rgb name=\"radiance\" value=\"1, 1, 1\"/></emitter>\n"
      " <shape type=\"rectangle\"><transform name=\"to_world\"><scale value=\"0.5\"/><translate x=\"0.5\" y=\"0.5\"/></transform>\n"
      "  <bsdf type=\"twosided\"><bsdf type=\"diffuse\"><texture type=\"checkerboard\" name=\"reflectance\">"
      "<rgb name=\"color0\" value=\"" + rgbAttr(kTex1) + "\"/><rgb name=\"color1\" value=\"" + rgbAttr(kTex2) + "\"/>"
      "</texture></bsdf></bsdf></shape>\n</scene>\n");
  expectCheckerQuadrants(*loadScene(f), kTex1, kTex2, 5);
}

// ---------------------------------------------------------------- the bundled twins

// scenes/pbrt/textured-env.pbrt and scenes/mitsuba/textured-env.xml are one scene (a constant
// environment), and so are textured-sky.pbrt and textured-sky.xml (one smooth sky as pbrt-v4's
// equal-area map and as Mitsuba's latitude-longitude map): per-pixel z-test of two renders of
// independent seeds with both variances (alpha 0.01 per pixel, 99% of the pixels must pass).
TEST(TexturedScenes, BundledPbrtAndMitsubaTwinsAgree) {
  const std::string dir = std::string(SPH_SOURCE_DIR) + "/scenes/";
  for (const char* name : {"textured-env", "textured-sky"}) {
    const auto p = loadScene(dir + "pbrt/" + name + ".pbrt");
    const auto m = loadScene(dir + "mitsuba/" + name + ".xml");
    RenderSettings st;
    st.spp = 64, st.maxDepth = 4, st.seed = 1;
    const RenderOutput a = render(*p, st);
    st.seed = 2;
    const RenderOutput b = render(*m, st);
    EXPECT_NE(a.effectsSummary.find("textures=yes"), std::string::npos) << name;
    const imgcheck::Result r = imgcheck::compare(a.image, b.image, b.variance, &a.variance, imgcheck::Options{});
    EXPECT_TRUE(r.ok) << name << ": pass fraction " << r.passFraction() << ", max |z| " << r.maxAbsZ;
  }
}

// The textured variant (auto) and the general one (all) draw the same numbers: bit-identical.
TEST(TexturedScenes, AutoAndAllVariantsAreBitIdentical) {
  const auto s = loadScene(std::string(SPH_SOURCE_DIR) + "/scenes/pbrt/textured-env.pbrt");
  for (const Integrator integ : {Integrator::Mis, Integrator::Bsdf}) {
    RenderSettings st;
    st.spp = 4, st.maxDepth = 4, st.width = 24, st.height = 24, st.seed = 7, st.integrator = integ;
    st.effects = EffectsMode::Auto;
    const RenderOutput a = render(*s, st);
    st.effects = EffectsMode::All;
    const RenderOutput b = render(*s, st);
    EXPECT_EQ(a.image.rgb, b.image.rgb);
    EXPECT_NE(a.variant, b.variant);
    EXPECT_NE(a.variant.find("textures=yes"), std::string::npos) << a.variant;
  }
}

// ---------------------------------------------------------------- effect bit and refusals

TEST(TexturedScenes, TheEffectBitFollowsTheUsedMaterials) {
  const fs::path d = tempDir();
  const std::string tex = "{\"texture\": \"checkerboard\"}";
  // A textured material no geometry uses: no textures in the effect set.
  const std::string unused = "{\"image\": {\"width\": 8, \"height\": 8},\n"
      " \"camera\": {\"position\": [0, 0, 3], \"look_at\": [0, 0, 0], \"up\": [0, 1, 0], \"fov\": 40},\n"
      " \"materials\": {\"plain\": {\"diffuse\": 0.5}, \"t\": {\"diffuse\": " + tex + "}},\n"
      " \"spheres\": [{\"center\": [0, 0, 0], \"radius\": 1, \"material\": \"plain\"}]}\n";
  EXPECT_EQ(effectsSummary(*loadScene(write(d, "u.json", unused))).find("textures=yes"), std::string::npos);
  EXPECT_NE(effectsSummary(*loadScene(write(d, "t.json", jsonScene(tex, kJsonQuad)))).find("textures=yes"), std::string::npos);
  // pbrt-v4 constant textures stay constants.
  const std::string c = write(d, "c.pbrt", "WorldBegin\nTexture \"k\" \"spectrum\" \"constant\" \"rgb value\" [0.3 0.3 0.3]\n"
                                           "Material \"diffuse\" \"texture reflectance\" \"k\"\nShape \"sphere\"\n");
  EXPECT_NE(effectsSummary(*loadScene(c)).find("textures=no"), std::string::npos);
}

uint32_t crc32(const std::string& s) {
  uint32_t c = 0xffffffffu;
  for (unsigned char b : s) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}
std::string be32(uint32_t v) { return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)}; }
std::string le32(uint32_t v) { return {char(v), char(v >> 8), char(v >> 16), char(v >> 24)}; }

// A PNG and an OpenEXR file of a few hundred bytes whose headers declare 10^5 x 10^5 pixels.
std::string hugePng() {
  const std::string ihdr = "IHDR" + be32(100000) + be32(100000) + std::string("\x08\x02\x00\x00\x00", 5);
  return std::string("\x89PNG\r\n\x1a\n", 8) + be32(13) + ihdr + be32(crc32(ihdr)) + be32(0) + "IDAT" + be32(crc32("IDAT")) +
         be32(0) + "IEND" + be32(crc32("IEND"));
}
std::string hugeExr() {
  auto attr = [](const std::string& name, const std::string& type, const std::string& value) {
    return name + '\0' + type + '\0' + le32(uint32_t(value.size())) + value;
  };
  std::string ch;
  for (const char* c : {"B", "G", "R"}) ch += std::string(c) + '\0' + le32(1) + std::string(4, '\0') + le32(1) + le32(1);
  ch += '\0';
  const std::string box = le32(0) + le32(0) + le32(99999) + le32(99999);
  std::string h = std::string("\x76\x2f\x31\x01", 4) + le32(2);
  h += attr("channels", "chlist", ch) + attr("compression", "compression", std::string(1, '\0')) +
       attr("dataWindow", "box2i", box) + attr("displayWindow", "box2i", box) +
       attr("lineOrder", "lineOrder", std::string(1, '\0')) + attr("pixelAspectRatio", "float", le32(0x3f800000)) +
       attr("screenWindowCenter", "v2f", le32(0) + le32(0)) + attr("screenWindowWidth", "float", le32(0x3f800000));
  return h + '\0' + std::string(64, '\0');
}

TEST(TexturedScenes, HugeDeclaredTexturesAndBadParametersAreClearErrors) {
  const fs::path d = tempDir();
  const std::string png = hugePng(), exr = hugeExr();
  ASSERT_LT(png.size(), 1024u);
  ASSERT_LT(exr.size(), 1024u);
  write(d, "huge.png", png);
  write(d, "huge.exr", exr);
  for (const char* file : {"huge.png", "huge.exr"}) {
    const std::string s = write(d, "h.pbrt", std::string("WorldBegin\nTexture \"h\" \"spectrum\" \"imagemap\" \"string filename\" \"") +
                                                 file + "\"\nMaterial \"diffuse\" \"texture reflectance\" \"h\"\nShape \"sphere\"\n");
    const std::string e = errorOf(s);
    EXPECT_NE(e.find("h.pbrt:2"), std::string::npos) << e;
    EXPECT_NE(e.find("filename"), std::string::npos) << e;
    EXPECT_NE(e.find(file), std::string::npos) << e;
  }
  auto pbrtError = [&](const std::string& texture) {
    return errorOf(write(d, "b.pbrt", "WorldBegin\n" + texture + "\nMaterial \"diffuse\" \"texture reflectance\" \"t\"\nShape \"sphere\"\n"));
  };
  EXPECT_NE(pbrtError("Texture \"t\" \"spectrum\" \"marble\"").find("class 'marble' is not supported"), std::string::npos);
  EXPECT_NE(pbrtError("Texture \"t\" \"spectrum\" \"checkerboard\" \"string mapping\" \"spherical\"").find("b.pbrt:2: parameter 'mapping'"),
            std::string::npos);
  EXPECT_NE(pbrtError("Texture \"t\" \"spectrum\" \"checkerboard\" \"integer dimension\" 3").find("dimension"), std::string::npos);
  EXPECT_NE(pbrtError("Texture \"t\" \"spectrum\" \"imagemap\" \"string filename\" \"missing.png\"").find("missing.png"), std::string::npos);
  EXPECT_NE(pbrtError("Texture \"t\" \"spectrum\" \"checkerboard\" \"float nonsense\" 1").find("nonsense"), std::string::npos);
  // A varying texture where a constant is needed (a conductor's eta).
  const std::string eta = errorOf(write(d, "e.pbrt", "WorldBegin\nTexture \"t\" \"float\" \"checkerboard\"\n"
                                                     "Material \"dielectric\" \"texture eta\" \"t\"\nShape \"sphere\"\n"));
  EXPECT_NE(eta.find("varies over the surface"), std::string::npos) << eta;
  // JSON: the key named, nesting bounded.
  std::string deep = "0.5";
  for (int i = 0; i < 12; ++i) deep = "{\"texture\": \"scale\", \"tex\": " + deep + "}";
  EXPECT_NE(errorOf(write(d, "d.json", jsonScene(deep, kJsonQuad))).find("nested more than 8 deep"), std::string::npos);
  EXPECT_NE(errorOf(write(d, "w.json", jsonScene("{\"texture\": \"imagemap\", \"file\": \"huge.png\"}", kJsonQuad))).find("huge.png"),
            std::string::npos);
  EXPECT_NE(errorOf(write(d, "k.json", jsonScene("{\"texture\": \"noise\"}", kJsonQuad))).find("unknown texture"), std::string::npos);
}

}  // namespace
}  // namespace sph::test::textures
