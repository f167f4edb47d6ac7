// Object instancing: hits through instances (points and normals under non-uniform scale and
// mirroring), big meshes without the Face cache, each reader's instanced scene against the same scene with the copies written out
// (per-pixel z-test, fixed seeds, alpha 0.01 per pixel, 99% of pixels must pass), and the refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "renderer/rays.h"
#include "renderer/render.h"
#include "tests/readers/scene_files.h"
#include "tests/support/support.h"
#include "renderer/scene.h"
#include "tools/imgcheck/imgcheck.h"

namespace sph::test::readers {
using namespace sph::render;
using sph::render::render;  // the function, not the namespace
namespace {

namespace fs = std::filesystem;
using sph::test::readers::errorOf;
using sph::test::readers::write;

fs::path tempDir() { return sph::test::support::tempDir("sph-instances-"); }

void has(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "'" << text << "' lacks '" << part << "'";
}

// Renders both scenes with different seeds and compares them pixel by pixel (and their means).
void expectSameImage(const Scene& a, const Scene& b, int spp = 64) {
  RenderSettings st;
  st.width = 32, st.height = 32, st.spp = spp, st.maxDepth = 6, st.threads = 2;
  sph::test::readers::expectSameImage(a, b, st, 3, 4, 0.03);
}

// A triangle with vertex normals in prototype space, placed by a rotation times a non-uniform
// scale (and, second, a mirror): the hit point is the mapped barycentric point, the geometric
// normal is perpendicular to the mapped triangle and the shading normal is the inverse transpose
// of the interpolated one.
TEST(Instances, HitPointAndNormalsUnderNonUniformScaleAndMirror) {
  for (float mirror : {1.0f, -1.0f}) {
    Scene s;
    s.path = "instances";
    Material m;
    m.name = "grey";
    m.set("diffuse", V3(0.5f));
    m.finalize();
    s.materials.push_back(m);
    Prototype pr;
    pr.name = "tri";
    Mesh t;
    t.name = "tri";
    t.positions = {{-1, -1, 0}, {1, -1, 0}, {0, 1, 0}};
    t.normals = {normalize(V3(-1, 0, 1)), normalize(V3(1, 0, 1)), normalize(V3(0, 1, 1))};
    t.indices = {0, 1, 2};
    t.materials = {0};
    pr.meshes.push_back(t);
    s.prototypes.push_back(pr);
    // A = R_y(30 deg) * diag(3 mirror, 1, 0.25), t = (0, 0, -5).
    const float c = std::cos(kPi / 6), sn = std::sin(kPi / 6);
    const float S[3] = {3 * mirror, 1, 0.25f};
    const float R[3][3] = {{c, 0, sn}, {0, 1, 0}, {-sn, 0, c}};
    Instance in;
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) in.xfm[r][k] = R[r][k] * S[k];
      in.xfm[r][3] = r == 2 ? -5.0f : 0.0f;
    }
    s.instances.push_back(in);
    s.build();
    const Instance& b = s.instances[0];
    const RayQuery<kAllEffects> q(s);
    Hit h;
    const V3 target = b.point(V3(0.1f, -0.2f, 0));
    ASSERT_TRUE(q.intersect(V3(0, 0, 0), normalize(target), h));
    EXPECT_LT(length(h.p - target), 1e-5f);
    EXPECT_EQ(h.face, nullptr);
    const V3 w0 = b.point(t.positions[0]), w1 = b.point(t.positions[1]), w2 = b.point(t.positions[2]);
    const V3 e1 = normalize(w1 - w0), e2 = normalize(w2 - w0);
    EXPECT_NEAR(dot(h.ng, e1), 0, 1e-5f);
    EXPECT_NEAR(dot(h.ng, e2), 0, 1e-5f);
    EXPECT_NEAR(length(h.ng), 1, 1e-5f);
    // Orientation: the image of the prototype's +z side (A^-T z has a positive dot with A z).
    const V3 az(in.xfm[0][2], in.xfm[1][2], in.xfm[2][2]);
    EXPECT_GT(dot(h.ng, az), 0);
    // Shading normal: A^-T applied to the barycentric interpolation, normalised.
    // The barycentrics from the texture coordinates of a mesh without uv (pbrt-v4's default
    // corners (0,0), (1,0), (1,1): uv = (b1 + b2, b2)).
    const float b1 = h.uv.u - h.uv.v, b2 = h.uv.v;
    const V3 nObj = b1 * t.normals[1] + b2 * t.normals[2] + (1 - b1 - b2) * t.normals[0];
    const V3 nW = normalize(b.normal(nObj));
    EXPECT_LT(length(h.ns - nW), 1e-5f);
    EXPECT_NEAR(dot(h.ns, e1), dot(nW, e1), 1e-6f);
    // Perpendicularity of A^-T n: a tangent of the surface (the image of an object tangent of nObj).
    const V3 tObj = normalize(cross(nObj, V3(0, 1, 0)));
    const V3 tW = b.point(tObj) - b.point(V3(0.f));
    EXPECT_NEAR(dot(h.ns, normalize(tW)), 0, 1e-5f);
    EXPECT_TRUE(q.occluded(V3(0, 0, 0), normalize(target), 10.0f));
    EXPECT_FALSE(q.occluded(V3(0, 0, 0), V3(0, 0, 1), 10.0f));
    EXPECT_GT(h.scale, 4.9f);  // the translation's magnitude
  }
}

// A mesh of kFaceCacheMaxTriangles triangles without emitters keeps no Face cache; its hits
// (computed from the indices) carry the same floats as those of the same mesh with one emissive
// triangle, which keeps the cache.
TEST(BigMeshes, HitsWithoutTheFaceCacheAreTheCachedOnesSlow) {
  auto make = [](bool oneEmitter) {
    auto s = std::make_unique<Scene>();
    s->path = "big";
    for (int k = 0; k < 2; ++k) {
      Material m;
      m.name = k ? "lamp" : "grey";
      m.set("diffuse", V3(0.5f));
      if (k) m.emission = V3(1.0f);
      m.finalize();
      s->materials.push_back(m);
    }
    Mesh g;
    g.name = "grid";
    const int n = 512;  // 2 n^2 = 2^19 triangles
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i)
        g.positions.push_back({float(i) / n - 0.5f, 0.05f * std::sin(float(i * j) * 0.01f), float(j) / n - 0.5f});
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const uint32_t a = uint32_t(j * (n + 1) + i);
        g.indices.insert(g.indices.end(), {a, a + n + 1, a + 1, a + 1, a + n + 1, a + n + 2});
      }
    g.materials.assign(g.indices.size() / 3, 0);
    if (oneEmitter) g.materials[0] = 1;
    s->meshes.push_back(std::move(g));
    s->build();
    return s;
  };
  const auto plain = make(false), cached = make(true);
  ASSERT_EQ(plain->meshes[0].materials.size(), kFaceCacheMaxTriangles);
  EXPECT_TRUE(plain->meshes[0].faces.empty());
  EXPECT_EQ(cached->meshes[0].faces.size(), kFaceCacheMaxTriangles);
  const RayQuery<kAllEffects> a(*plain), b(*cached);
  int hits = 0;
  for (int k = 0; k < 2000; ++k) {
    const V3 o(0.37f * std::sin(float(k)), 2.0f, 0.41f * std::cos(1.3f * float(k)));
    const V3 d = normalize(V3(0.1f * std::sin(0.7f * float(k)), -1.0f, 0.1f * std::cos(0.3f * float(k))));
    Hit ha, hb;
    const bool fa = a.intersect(o, d, ha), fb = b.intersect(o, d, hb);
    ASSERT_EQ(fa, fb);
    if (!fa || hb.material == 1) continue;
    ++hits;
    EXPECT_EQ(ha.face, nullptr);
    ASSERT_NE(hb.face, nullptr);
    for (int c = 0; c < 3; ++c) {
      EXPECT_EQ(ha.p[c], hb.p[c]);
      EXPECT_EQ(ha.ng[c], hb.ng[c]);
    }
    EXPECT_EQ(ha.scale, hb.scale);
    EXPECT_EQ(ha.t, hb.t);
  }
  EXPECT_GT(hits, 1000);  // most rays reach the grid
}

// ---- pbrt-v4 ----

const std::string kPbrtHeader = R"(LookAt 0 3 9  0 0.8 0  0 1 0
Camera "perspective" "float fov" [40]
Film "rgb" "integer xresolution" [32] "integer yresolution" [32]
WorldBegin
LightSource "infinite" "rgb L" [0.4 0.45 0.5]
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [6 6 6]
  Shape "trianglemesh" "integer indices" [0 2 1 0 3 2] "point3 P" [-1 4 -1  1 4 -1  1 4 1  -1 4 1]
AttributeEnd
Material "diffuse" "rgb reflectance" [0.6 0.6 0.6]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point3 P" [-6 0 -6  -6 0 6  6 0 6  6 0 -6]
)";

// The object: a glass cube (closed: refraction tells inside from outside by the normal) and a
// smooth-shaded red quad, each under its own transform inside the object.
const std::string kPbrtObject = R"(  Translate 0 0.5 0
  Material "dielectric" "float eta" [1.5]
  Shape "trianglemesh" "point3 P" [-0.5 -0.5 -0.5  0.5 -0.5 -0.5  0.5 0.5 -0.5  -0.5 0.5 -0.5  -0.5 -0.5 0.5  0.5 -0.5 0.5  0.5 0.5 0.5  -0.5 0.5 0.5]
    "integer indices" [0 2 1 0 3 2  4 5 6 4 6 7  0 1 5 0 5 4  3 7 6 3 6 2  0 4 7 0 7 3  1 2 6 1 6 5]
  Material "diffuse" "rgb reflectance" [0.8 0.2 0.2]
  Translate 0 0 -1
  Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point3 P" [-0.6 -0.5 0  0.6 -0.5 0  0.6 0.7 0  -0.6 0.7 0]
    "normal N" [-0.3 0 1  0.3 0 1  0.3 0.2 1  -0.3 0.2 1]
)";

const char* kPbrtPlacements[] = {"Translate -2 0 0.5\n  Scale 1 1.6 0.7\n", "Translate 0.3 0 -0.5\n  Rotate 35 0 1 0\n",
                                 "Translate 2.2 0 0.8\n  Rotate -20 0 1 0\n  Scale -0.8 1 1.3\n"};

TEST(Instances, PbrtObjectInstancesRenderAsTheirWrittenOutCopies) {
  const fs::path dir = tempDir();
  std::string inst = kPbrtHeader + "ObjectBegin \"thing\"\n" + kPbrtObject + "ObjectEnd\n";
  std::string copies = kPbrtHeader;
  for (const char* p : kPbrtPlacements) {
    inst += std::string("AttributeBegin\n  ") + p + "  ObjectInstance \"thing\"\nAttributeEnd\n";
    copies += std::string("AttributeBegin\n  ") + p + kPbrtObject + "AttributeEnd\n";
  }
  const auto a = loadScene(write(dir, "instanced.pbrt", inst)), b = loadScene(write(dir, "copies.pbrt", copies));
  EXPECT_NE(sceneHashOf(*a), sceneHashOf(*b));
  expectSameImage(*a, *b);
}

TEST(Instances, PbrtRefusalsNameFileLineAndWhat) {
  const fs::path dir = tempDir();
  const std::string head = "Camera \"perspective\"\nWorldBegin\n";
  const std::string quad = "Shape \"trianglemesh\" \"integer indices\" [0 1 2] \"point3 P\" [0 0 0 1 0 0 1 1 0]\n";
  has(errorOf(write(dir, "a.pbrt", head + quad + "ObjectInstance \"nothing\"\n")), "a.pbrt:4: ObjectInstance: no object named 'nothing'");
  has(errorOf(write(dir, "b.pbrt", head + "ObjectBegin \"x\"\nObjectBegin \"y\"\n")),
      "b.pbrt:4: ObjectBegin 'y' inside ObjectBegin 'x'");
  has(errorOf(write(dir, "c.pbrt", head + "ObjectBegin \"x\"\nAreaLightSource \"diffuse\"\n" + quad + "ObjectEnd\n")),
      "c.pbrt:5: Shape 'trianglemesh' inside ObjectBegin 'x' under an AreaLightSource: emitters inside instanced objects are not supported");
  has(errorOf(write(dir, "d.pbrt", head + quad + "ObjectEnd\n")), "d.pbrt:4: ObjectEnd without ObjectBegin");
  has(errorOf(write(dir, "e.pbrt", head + quad + "ObjectBegin \"x\"\n" + quad)), "e.pbrt:4: ObjectBegin 'x' without ObjectEnd");
  has(errorOf(write(dir, "f.pbrt", head + "ObjectBegin \"x\"\n" + quad + "ObjectEnd\nObjectBegin \"x\"\nObjectEnd\n")),
      "f.pbrt:6: ObjectBegin 'x': an object of that name is already defined");
  has(errorOf(write(dir, "g.pbrt", head + "ObjectBegin \"x\"\nShape \"sphere\"\nObjectEnd\n")),
      "g.pbrt:4: Shape 'sphere' inside ObjectBegin 'x': spheres inside instanced objects are not supported");
  has(errorOf(write(dir, "h.pbrt", head + "ObjectBegin \"x\"\n" + quad + "ObjectEnd\nScale 1 0 1\nObjectInstance \"x\"\n")),
      "instance 0 of 'x': its transform is singular");
  has(errorOf(write(dir, "i.pbrt", head + "ObjectBegin \"x\"\nAttributeEnd\n")), "i.pbrt:4: AttributeEnd inside ObjectBegin 'x'");
  has(errorOf(write(dir, "j.pbrt", "ObjectBegin \"x\"\n")), "j.pbrt:1: ObjectBegin is allowed only after WorldBegin");
}

// ---- JSON ----

const std::string kJsonHead = R"({
  "image": {"width": 32, "height": 32},
  "camera": {"position": [0, 3, 9], "look_at": [0, 0.8, 0], "up": [0, 1, 0], "fov": 40},
  "materials": {"grey": {"diffuse": 0.6}, "red": {"diffuse": [0.8, 0.2, 0.2]}, "glass": {"ior": 1.5},
                "lamp": {"emission": [6, 6, 6]}},
  "lights": [{"type": "environment", "radiance": [0.4, 0.45, 0.5]}],
  "spheres": [{"center": [0, 4, 0], "radius": 0.5, "material": "lamp"}],
)";

// The prototype's meshes in its own space, as JSON mesh entries with vertices mapped by f.
template <class F>
std::string jsonThing(F f) {
  auto v = [&](float x, float y, float z) {
    const V3 p = f(V3(x, y, z));
    char b[96];
    std::snprintf(b, sizeof b, "[%.9g,%.9g,%.9g]", double(p.x), double(p.y), double(p.z));
    return std::string(b);
  };
  std::string out = R"({"material": "glass", "vertices": [)";
  const float c[8][3] = {{-.5f, 0, -.5f}, {.5f, 0, -.5f}, {.5f, 1, -.5f}, {-.5f, 1, -.5f}, {-.5f, 0, .5f}, {.5f, 0, .5f}, {.5f, 1, .5f}, {-.5f, 1, .5f}};
  for (int i = 0; i < 8; ++i) out.append(i ? "," : "").append(v(c[i][0], c[i][1], c[i][2]));
  out.append(R"(], "triangles": [[0,3,2,1],[4,5,6,7],[0,1,5,4],[3,7,6,2],[0,4,7,3],[1,2,6,5]]})");
  out.append(R"(, {"material": "red", "vertices": [)").append(v(-.6f, 0, -1)).append(",").append(v(.6f, 0, -1));
  out.append(",").append(v(.6f, 1.2f, -1)).append(",").append(v(-.6f, 1.2f, -1)).append(R"(], "triangles": [[0,1,2,3]]})");
  return out;
}

TEST(Instances, JsonInstancesRenderAsTheirWrittenOutCopies) {
  const fs::path dir = tempDir();
  const std::string floor = R"({"material": "grey", "vertices": [[-6,0,-6],[-6,0,6],[6,0,6],[6,0,-6]], "triangles": [[0,1,2,3]]})";
  const std::string placements[] = {R"("translate": [-2, 0, 0.5], "scale": [1, 1.6, 0.7])",
                                    R"("translate": [0.3, 0, -0.5], "rotate": [35, 0, 1, 0])",
                                    R"("matrix": [[0.75, 0, 0.2, 2.2], [0, 1, 0, 0], [0.3, 0, 1.2, 0.8]])"};
  const auto ident = [](V3 p) { return p; };
  std::string inst = kJsonHead;
  inst.append(R"("prototypes": {"thing": {"meshes": [)").append(jsonThing(ident)).append("]}},\n");
  inst.append(R"("meshes": [)").append(floor).append("],\n").append(R"("instances": [)");
  for (int i = 0; i < 3; ++i) inst.append(i ? "," : "").append(R"({"prototype": "thing", )").append(placements[i]).append("}");
  inst.append("]}\n");
  const auto a = loadScene(write(dir, "instanced.json", inst));
  // The copies: each placement's matrix applied to the vertices (as the reader built it).
  std::string copies = kJsonHead;
  copies.append(R"("meshes": [)").append(floor);
  for (const Instance& in : a->instances) copies.append(",").append(jsonThing([&](V3 p) { return in.point(p); }));
  copies.append("]}\n");
  const auto b = loadScene(write(dir, "copies.json", copies));
  ASSERT_EQ(a->instances.size(), 3u);
  EXPECT_FLOAT_EQ(a->instances[0].xfm[1][1], 1.6f);
  EXPECT_NEAR(a->instances[1].xfm[0][2], std::sin(35 * kPi / 180), 1e-6f);
  EXPECT_FLOAT_EQ(a->instances[2].xfm[2][0], 0.3f);
  expectSameImage(*a, *b);
}

TEST(Instances, JsonRefusalsNameFileLineAndWhat) {
  const fs::path dir = tempDir();
  const std::string head = R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]}, "materials": {"w": {"diffuse": 0.5}, "l": {"emission": 1}},
)";
  const std::string tri = R"({"vertices": [[0,0,0],[1,0,0],[0,1,0]], "triangles": [[0,1,2]], "material": )";
  has(errorOf(write(dir, "a.json", head + R"("prototypes": {"p": {"meshes": [)" + tri + R"("w"}]}},
"instances": [{"prototype": "q"}]})")),
      "a.json:3: unknown prototype 'q'");
  has(errorOf(write(dir, "b.json", head + R"("prototypes": {"p": {"meshes": [
  )" + tri + R"("l"}]}}})")),
      "b.json:3: material 'l' emits: emitters inside prototypes are not supported");
  has(errorOf(write(dir, "c.json", head + R"("prototypes": {"p": {"meshes": [)" + tri + R"("w"}]}},
"instances": [{"prototype": "p", "matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0]], "scale": 2}]})")),
      "an instance has either a 'matrix' or 'translate'/'rotate'/'scale'");
  has(errorOf(write(dir, "d.json", head + R"("prototypes": {"p": {"meshes": [)" + tri + R"("w"}]}},
"instances": [{"prototype": "p", "scale": [1, 0, 1]}]})")),
      "instance 0 of 'p': its transform is singular");
  has(errorOf(write(dir, "e.json", head + R"("prototypes": {"p": {"meshes": [)" + tri + R"("w"}]}},
"instances": [{"prototype": "p", "rotate": [30, 0, 0, 0]}]})")),
      "'rotate': the axis must be a non-zero vector");
}

// ---- Mitsuba 3 ----

const std::string kXmlHead = R"(<scene version="3.0.0">
  <sensor type="perspective">
    <float name="fov" value="40"/>
    <transform name="to_world"><lookat origin="0, 3, 9" target="0, 0.8, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="32"/><integer name="height" value="32"/><rfilter type="box"/></film>
  </sensor>
  <emitter type="constant"><rgb name="radiance" value="0.4, 0.45, 0.5"/></emitter>
  <shape type="sphere"><point name="center" x="0" y="4" z="0"/><float name="radius" value="0.5"/>
    <emitter type="area"><rgb name="radiance" value="6, 6, 6"/></emitter></shape>
  <shape type="rectangle"><transform name="to_world"><scale value="6"/><rotate x="1" angle="-90"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.6, 0.6, 0.6"/></bsdf></shape>
)";

// A glass cube and a red rectangle in the group's space; `outer` is prepended to each to_world.
std::string xmlThing(const std::string& outer) {
  return R"(<shape type="cube"><transform name="to_world"><scale value="0.5"/><translate y="0.5"/>)" + outer +
         R"(</transform><bsdf type="dielectric"/></shape>
<shape type="rectangle"><transform name="to_world"><scale x="0.6" y="0.6"/><translate y="0.6" z="-1"/>)" + outer +
         R"(</transform><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="0.8, 0.2, 0.2"/></bsdf></bsdf></shape>
)";
}

TEST(Instances, MitsubaShapegroupInstancesRenderAsTheirWrittenOutCopies) {
  const fs::path dir = tempDir();
  const std::string placements[] = {R"(<scale x="1" y="1.6" z="0.7"/><translate x="-2" z="0.5"/>)",
                                    R"(<rotate y="1" angle="35"/><translate x="0.3" z="-0.5"/>)",
                                    R"(<scale x="0.8" y="1" z="1.3"/><rotate y="1" angle="-20"/><translate x="2.2" z="0.8"/>)"};
  std::string inst = kXmlHead + "<shape type=\"shapegroup\" id=\"thing\">\n" + xmlThing("") + "</shape>\n";
  std::string copies = kXmlHead;
  for (const std::string& p : placements) {
    inst += "<shape type=\"instance\"><ref id=\"thing\"/><transform name=\"to_world\">" + p + "</transform></shape>\n";
    copies += xmlThing(p);
  }
  const auto a = loadScene(write(dir, "instanced.xml", inst + "</scene>\n")), b = loadScene(write(dir, "copies.xml", copies + "</scene>\n"));
  ASSERT_EQ(a->instances.size(), 3u);
  ASSERT_EQ(a->prototypes.size(), 1u);
  EXPECT_EQ(a->prototypes[0].meshes.size(), 2u);
  expectSameImage(*a, *b);
}

TEST(Instances, MitsubaRefusalsNameFileLineAndWhat) {
  const fs::path dir = tempDir();
  const std::string head = kXmlHead;
  has(errorOf(write(dir, "a.xml", head + R"(<shape type="shapegroup" id="g">
<shape type="rectangle"><emitter type="area"/></shape></shape><shape type="instance"><ref id="g"/></shape></scene>)")),
      "a.xml:13: ");
  has(errorOf(write(dir, "a2.xml", head + R"(<shape type="shapegroup" id="g">
<shape type="rectangle"><emitter type="area"/></shape></shape></scene>)")),
      "an area emitter inside shapegroup 'g': emitters inside instanced shapes are not supported");
  has(errorOf(write(dir, "b.xml", head + R"(<shape type="shapegroup" id="g">
<shape type="shapegroup" id="h"/></shape></scene>)")),
      "b.xml:13: ");
  has(errorOf(write(dir, "b2.xml", head + R"(<shape type="shapegroup" id="g">
<shape type="shapegroup" id="h"/></shape></scene>)")),
      "shapegroups cannot be nested");
  has(errorOf(write(dir, "c.xml", head + R"(<bsdf type="diffuse" id="d"/><shape type="instance"><ref id="d"/></shape></scene>)")),
      "an instance references exactly one shapegroup");
}

}  // namespace
}  // namespace sph::test::readers
