// pbrt-v4 reader: tokenizer and parser units, the builder's conventions (transforms, camera,
// shapes, lights, film, filters, file settings), refusals naming file:line, hostile input, the
// JSON twin of scenes/pbrt/cornell-box.pbrt, and every pbrt-v4 scene of the field.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <algorithm>
#include <string>
#include <vector>
#include <unistd.h>

#include "image/image.h"
#include "renderer/env.h"
#include "renderer/readers/loop_subdiv.h"
#include "renderer/readers/pbrt_parser.h"
#include "renderer/rays.h"
#include "renderer/render.h"
#include "tests/readers/scene_files.h"
#include "renderer/scene.h"
#include "tools/imgcheck/imgcheck.h"

namespace sph::test::readers {
using namespace sph::render;
using sph::render::render;  // the function, not the namespace
namespace {

namespace fs = std::filesystem;
using sph::test::readers::errorOf;
using sph::test::readers::write;

fs::path tempDir() {
  static int n = 0;
  const fs::path d = fs::temp_directory_path() /
                     ("sph-pbrt-" + std::to_string(::getpid()) + "-" + std::to_string(n++));  // one folder per process
  fs::create_directories(d);
  return d;
}

// A scene of the header (options) and the world block; returns its path.
std::string scene(const std::string& world, const std::string& options = "", const std::string& name = "s.pbrt") {
  return write(tempDir(), name, options + "\nWorldBegin\n" + world + "\n");
}

std::vector<pbrt::Directive> parse(const std::string& text) {
  std::vector<pbrt::Directive> out;
  pbrt::parseString("t.pbrt", text, "", [&](pbrt::Directive& d) { out.push_back(d); });
  return out;
}

std::string parseError(const std::string& text) {
  try {
    parse(text);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

const std::string kQuad = "Shape \"trianglemesh\" \"integer indices\" [0 1 2 0 2 3] \"point3 P\" [0 0 0 1 0 0 1 1 0 0 1 0]\n";

TEST(PbrtTokenizer, StringsCommentsBracketsAndLines) {
  pbrt::Tokenizer t(std::make_shared<const std::string>("f"), "A \"b c\\\"d\" # comment [\n[1 -2.5e3]\"x\\ty\"");
  std::vector<pbrt::Token> toks;
  for (pbrt::Token k; t.next(k);) toks.push_back(k);
  ASSERT_EQ(toks.size(), 7u);
  EXPECT_EQ(toks[0].text, "A");
  EXPECT_EQ(toks[1].kind, pbrt::Token::String);
  EXPECT_EQ(toks[1].text, "b c\"d");
  EXPECT_EQ(toks[2].kind, pbrt::Token::Open);
  EXPECT_EQ(toks[2].loc.line, 2);
  EXPECT_EQ(toks[4].text, "-2.5e3");
  EXPECT_EQ(toks[5].kind, pbrt::Token::Close);
  EXPECT_EQ(toks[6].text, "x\ty");
}

TEST(PbrtParser, DirectivesAndParameters) {
  const auto ds = parse("LookAt 0 0 0 0 0 1 0 1 0\nShape \"sphere\" \"float radius\" 2 \"bool b\" true \"string s\" [\"x\"]\n"
                        "Transform [1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1]\nTexture \"t\" \"float\" \"constant\" \"float value\" .5");
  ASSERT_EQ(ds.size(), 4u);
  EXPECT_EQ(ds[0].nums.size(), 9u);
  EXPECT_EQ(ds[1].strs[0], "sphere");
  EXPECT_EQ(ds[1].params.getFloat("radius", 1), 2.0);
  EXPECT_TRUE(ds[1].params.getBool("b", false));
  EXPECT_EQ(ds[1].params.getString("s", ""), "x");
  EXPECT_EQ(ds[1].loc.line, 2);
  EXPECT_EQ(ds[2].nums.size(), 16u);
  EXPECT_EQ(ds[3].strs.size(), 3u);
  EXPECT_EQ(ds[3].params.getFloat("value", 0), 0.5);
}

TEST(PbrtParser, ErrorsNameFileLineAndWhat) {
  EXPECT_NE(parseError("\n\nFrobnicate 1").find("t.pbrt:3: unknown directive 'Frobnicate'"), std::string::npos);
  EXPECT_NE(parseError("Shape \"sphere\" \"float radius\" [nan]").find("is not a finite number"), std::string::npos);
  EXPECT_NE(parseError("Shape \"sphere\" \"float radius\" [1e999]").find("is not a finite number"), std::string::npos);
  EXPECT_NE(parseError("Shape \"sphere\" \"float radius\" [x]").find("'x' is not a number"), std::string::npos);
  EXPECT_NE(parseError("Shape \"sphere\n").find("t.pbrt:1: unterminated string"), std::string::npos);
  EXPECT_NE(parseError("Shape \"sphere\" \"quux radius\" 1").find("unknown type 'quux'"), std::string::npos);
  EXPECT_NE(parseError("Shape \"sphere\" \"float radius\" [1 2").find("missing ']'"), std::string::npos);
  EXPECT_NE(parseError("Shape \"sphere\" \"float r\" 1 \"float r\" 2").find("given twice"), std::string::npos);
  EXPECT_NE(parseError("Translate 1 2").find("Translate: expected 3 numbers"), std::string::npos);
  EXPECT_NE(parseError("Shape \"sphere\" \"bool b\" 1").find("is not true or false"), std::string::npos);
  EXPECT_NE(parseError("[ 1 ]").find("expected a directive"), std::string::npos);
}

TEST(PbrtParser, IncludeCycleAndMissingIncludeAreErrors) {
  const fs::path d = tempDir();
  write(d, "a.pbrt", "Include \"b.pbrt\"\n");
  write(d, "b.pbrt", "\nInclude \"a.pbrt\"\n");
  const std::string e = errorOf(write(d, "main.pbrt", "Include \"a.pbrt\"\nWorldBegin\n"));
  EXPECT_NE(e.find("b.pbrt:2: Include cycle: main.pbrt -> a.pbrt -> b.pbrt -> a.pbrt"), std::string::npos) << e;
  const std::string m = errorOf(write(d, "m.pbrt", "WorldBegin\nImport \"nothere.pbrt\"\n"));
  EXPECT_NE(m.find("m.pbrt:2: cannot open"), std::string::npos) << m;
  write(d, "self.pbrt", "Include \"self.pbrt\"\n");
  EXPECT_NE(errorOf((d / "self.pbrt").string()).find("Include cycle"), std::string::npos);
}

TEST(PbrtScene, IncludedFileDefinesMaterialAndShape) {
  const fs::path d = tempDir();
  write(d, "inc.pbrt", "Material \"diffuse\" \"rgb reflectance\" [0.2 0.3 0.4]\n" + kQuad);
  const auto s = loadScene(write(d, "main.pbrt", "WorldBegin\nInclude \"inc.pbrt\"\n"));
  ASSERT_EQ(s->meshes.size(), 1u);
  EXPECT_EQ(s->meshes[0].indices.size(), 6u);
}

TEST(PbrtScene, CameraAxesLookAtAndHandedness) {
  const auto s = loadScene(scene(kQuad, "LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 30\n"));
  const Camera& c = s->camera;
  EXPECT_TRUE(c.explicitAxes && c.fovShorterAxis);
  EXPECT_EQ(c.fovDeg, 30.f);
  EXPECT_NEAR(c.position.z, -5, 1e-6);
  EXPECT_NEAR(c.axisZ.z, 1, 1e-6);  // forward
  EXPECT_NEAR(c.axisY.y, 1, 1e-6);  // up
  EXPECT_NEAR(c.axisX.x, 1, 1e-6);  // right = up x forward (left-handed camera space)
  const auto m = loadScene(scene(kQuad, "Scale -1 1 1\nLookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\"\n"));
  EXPECT_NEAR(m->camera.axisX.x, -1, 1e-6);  // mirrored
  EXPECT_EQ(m->camera.fovDeg, 90.f);       // pbrt-v4's default fov
  EXPECT_EQ(m->width, 1280);               // and film
  EXPECT_EQ(m->height, 720);
  const auto t = loadScene(scene(kQuad, "Transform [1 0 0 0 0 1 0 0 0 0 -1 0 0 -1 6.8 1]\nCamera \"perspective\"\n"));
  EXPECT_NEAR(t->camera.position.y, 1, 1e-6);  // the 16 numbers are column by column: translation last
  EXPECT_NEAR(t->camera.position.z, 6.8, 1e-5);
  EXPECT_NEAR(t->camera.axisZ.z, -1, 1e-6);
}

// The fov spans the shorter image axis: a 16 x 32 portrait at fov 90 sees x in [-1, 1] at z = 1,
// so an emitter over |x| < 0.9 lights every column but the outermost (whose centres are at
// |x| = 0.9375); were the fov vertical, x would span only [-0.5, 0.5] and every column be lit.
TEST(PbrtScene, FovSpansTheShorterAxis) {
  const auto s = loadScene(scene("AreaLightSource \"diffuse\" \"bool twosided\" true\n"
                                 "Shape \"trianglemesh\" \"integer indices\" [0 1 2 0 2 3] \"point3 P\" [-0.9 -9 1 0.9 -9 1 0.9 9 1 -0.9 9 1]\n",
                                 "Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 32\nPixelFilter \"box\"\n"
                                 "Camera \"perspective\" \"float fov\" 90\n"));
  RenderSettings st;
  st.spp = 1, st.threads = 2, st.pixelSample = PixelSample::Center;
  const RenderOutput r = render(*s, st);
  ASSERT_EQ(r.image.width, 16);
  for (int x = 0; x < 16; ++x) EXPECT_EQ(r.image.rgb[3 * (16 * 16 + size_t(x))], x == 0 || x == 15 ? 0.0f : 1.0f) << x;
}

TEST(PbrtScene, SphereUnderTransformsAndRefusals) {
  const auto s = loadScene(scene("Translate 1 2 3\nRotate 30 0 1 0\nScale 2 2 2\nShape \"sphere\" \"float radius\" 0.5\n"));
  ASSERT_EQ(s->spheres.size(), 1u);
  EXPECT_NEAR(s->spheres[0].center.x, 1, 1e-6);
  EXPECT_NEAR(s->spheres[0].center.z, 3, 1e-6);
  EXPECT_NEAR(s->spheres[0].radius, 1, 1e-6);
  const std::string e = errorOf(scene("\n\nScale 1 2 1\nShape \"sphere\"\n"));
  EXPECT_NE(e.find("s.pbrt:6: Shape 'sphere' under a non-uniform scale"), std::string::npos) << e;
  EXPECT_NE(errorOf(scene("ReverseOrientation\nAreaLightSource \"diffuse\"\nShape \"sphere\"\n")).find("turned inwards"),
            std::string::npos);
}

// pbrt-v4's partial sphere: a ray meets only the part within [zmin, zmax] and phimax (else the far
// side), under a rotation and a uniform scale; an emissive or empty one is refused.
TEST(PbrtScene, PartialSphereKeepsOnlyItsPart) {
  // The unit sphere scaled by 2 and turned 90 degrees about x: object z is world -y.
  const auto s = loadScene(scene("Rotate 90 1 0 0\nScale 2 2 2\nShape \"sphere\" \"float zmax\" 0.5 \"float phimax\" 180\n"));
  ASSERT_EQ(s->spheres.size(), 1u);
  const Sphere& sp = s->spheres[0];
  EXPECT_TRUE(sp.partial);
  EXPECT_NEAR(sp.zMax, 1, 1e-6);
  EXPECT_NEAR(sp.axisZ.y, -1, 1e-6);
  const RayQuery<kAllEffects> rays(*s);
  Hit h;
  // Along -y from y = +5 at x = 0.5, z = 0.1 (object y = 0.1 > 0: phi < 180): the near side at
  // world y > 0 is object z < 0, kept; from y = -5 the near side has object z near 2 > 1: cut, so
  // the ray goes on to the far side at world y > 0.
  ASSERT_TRUE(rays.intersect({0.5f, 5, 0.1f}, {0, -1, 0}, h));
  EXPECT_GT(h.p.y, 1.9f);
  ASSERT_TRUE(rays.intersect({0.5f, -5, 0.1f}, {0, 1, 0}, h));
  EXPECT_GT(h.p.y, 1.9f);
  EXPECT_GT(h.ng.y, 0.9f);  // the outward normal, seen from inside
  // Object y < 0 (world z < 0): phi > 180, nothing there.
  EXPECT_FALSE(rays.intersect({0.5f, 5, -0.1f}, {0, -1, 0}, h));
  // A full sphere is unchanged: not partial.
  EXPECT_FALSE(loadScene(scene("Shape \"sphere\" \"float zmin\" -3 \"float phimax\" 400\n"))->spheres[0].partial);
  EXPECT_NE(errorOf(scene("AreaLightSource \"diffuse\"\nShape \"sphere\" \"float zmax\" 0.5\n")).find("as an area light is not supported"),
            std::string::npos);
  EXPECT_NE(errorOf(scene("Shape \"sphere\" \"float zmin\" 0.5 \"float zmax\" 0.5\n")).find("leave no surface"), std::string::npos);
}

// pbrt-v4's disk under a transform: exact hits on its plane, inside the radii and the angle,
// pbrt-v4's (u, v) = (phi / phimax, (radius - r) / (radius - innerradius)), the normal +z turned
// by ReverseOrientation and by a mirroring transform, the world area under a non-uniform scale.
TEST(PbrtScene, DiskIntersectionParametersNormalAndArea) {
  const auto s = loadScene(scene("Translate 0 0 1\nScale 2 1 1\nShape \"disk\" \"float radius\" 1 \"float innerradius\" 0.5 "
                                 "\"float phimax\" 90 \"float height\" 0.5\n"));
  ASSERT_EQ(s->disks.size(), 1u);
  const Disk& dk = s->disks[0];
  EXPECT_NEAR(dk.area, 2 * 0.5 * (M_PI / 2) * (1 - 0.25), 1e-6);  // x2 by the scale
  EXPECT_EQ(dk.n.z, 1.0f);
  const RayQuery<kAllEffects> rays(*s);
  Hit h;
  // Object point (0.75 cos 30, 0.75 sin 30): world x doubled, z = 1 + 0.5.
  const double ox = 0.75 * std::cos(M_PI / 6), oy = 0.75 * std::sin(M_PI / 6);
  ASSERT_TRUE(rays.intersect({float(2 * ox), float(oy), 5}, {0, 0, -1}, h));
  ASSERT_EQ(h.disk, &dk);
  EXPECT_EQ(h.p.z, 1.5f);
  EXPECT_NEAR(h.t, 3.5, 1e-6);
  EXPECT_NEAR(h.uv.u, 30.0 / 90, 1e-6);
  EXPECT_NEAR(h.uv.v, (1 - 0.75) / 0.5, 1e-6);
  EXPECT_EQ(h.ng.z, 1.0f);
  // Missed: inside the inner radius, beyond the radius, outside phimax (phi = 135 degrees).
  EXPECT_FALSE(rays.intersect({0.5f, 0.2f, 5}, {0, 0, -1}, h));
  EXPECT_FALSE(rays.intersect({2.0f, 0.3f, 5}, {0, 0, -1}, h));
  EXPECT_FALSE(rays.intersect({-1.4f, 0.5f, 5}, {0, 0, -1}, h));
  // A slanted ray: the hit is where the line meets the plane z = 1.5.
  ASSERT_TRUE(rays.intersect({0, 0, 2.5f}, normalize(V3{1.2f, 0.4f, -1}), h));
  EXPECT_NEAR(h.p.x, 1.2, 1e-5);
  EXPECT_NEAR(h.p.y, 0.4, 1e-5);
  // The normal's side: ReverseOrientation or a mirror turns it, both cancel.
  for (const auto& [pre, z] : std::vector<std::pair<std::string, float>>{
           {"ReverseOrientation\n", -1}, {"Scale 1 1 -1\n", 1}, {"Scale 1 -1 1\n", -1}, {"ReverseOrientation\nScale -1 1 1\n", 1}}) {
    const auto t = loadScene(scene(pre + "Shape \"disk\"\n"));
    EXPECT_EQ(t->disks[0].n.z, z) << pre;
  }
  // Under a shear the normal is the transformed normal (inverse transpose), not the sheared +z.
  const auto sh = loadScene(scene("Transform [1 0 1 0  0 1 0 0  0 0 1 0  0 0 0 1]\nShape \"disk\"\n"));
  EXPECT_NEAR(sh->disks[0].n.x, -std::sqrt(0.5), 1e-6);
  EXPECT_NEAR(sh->disks[0].n.z, std::sqrt(0.5), 1e-6);
  for (const char* bad : {"\"float radius\" 0", "\"float innerradius\" 2", "\"float phimax\" 0", "\"float radius\" -1"})
    EXPECT_NE(errorOf(scene(std::string("\n\nShape \"disk\" ") + bad + "\n")).find("s.pbrt:5: Shape 'disk': "), std::string::npos)
        << bad;
  EXPECT_NE(errorOf(scene("Scale 1 0 1\nShape \"disk\"\n")).find("Shape 'disk': the transform is singular"), std::string::npos);
  EXPECT_NE(errorOf(scene("Shape \"disk\" \"float height\" 1e39\n")).find("Shape 'disk': height must be finite"), std::string::npos);
  EXPECT_NE(errorOf(scene("Shape \"disk\" \"float radius\" 1e39\n")).find("Shape 'disk': needs radius > innerradius"), std::string::npos);
  // An area light's "power" is the disk's: L = power / (pi area), area pi r^2 for radius 2 (x3 in y).
  const auto pw = loadScene(scene("Scale 1 3 1\nAreaLightSource \"diffuse\" \"float power\" 12\nShape \"disk\" \"float radius\" 2\n"));
  EXPECT_NEAR(pw->materials[pw->disks[0].material].emission.x, 12 / (M_PI * 12 * M_PI), 1e-6);
}

// One level of Loop subdivision of the regular tetrahedron (vertices v, sum 0): 4 + 6 vertices,
// 16 faces. By pbrt-v4's rules every old vertex is valence 3 (beta 3/16) and goes to 7/16 v +
// 3/16 (-v) = v / 4, every edge point 3/8 (a + b) + 1/8 (c + d) = (a + b) / 4; the limit
// (gamma 1/5 at valence 3, 1/12 at valence 6) puts the old vertices at v / 5 and the edge points
// at 7/48 (a + b). By symmetry the limit normals are radial.
TEST(PbrtLoopSubdiv, TetrahedronOneLevelMatchesTheRules) {
  const std::vector<V3> P = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  const std::vector<uint32_t> idx = {0, 1, 2, 0, 2, 3, 0, 3, 1, 1, 3, 2};  // outward
  const SubdividedMesh m = loopSubdivide(1, idx, P, 1000);
  ASSERT_EQ(m.positions.size(), 10u);
  EXPECT_EQ(m.indices.size(), 3u * 16);
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(m.positions[size_t(i)][k], P[size_t(i)][k] / 5, 1e-6) << i;
  int edges = 0, side = 0;
  for (size_t i = 4; i < m.positions.size(); ++i) {
    const V3 q = m.positions[i];
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) {
        const V3 e = (7.0f / 48.0f) * (P[size_t(a)] + P[size_t(b)]);
        if (length(q - e) < 1e-6f) ++edges;
      }
  }
  EXPECT_EQ(edges, 6);
  for (size_t i = 0; i < m.positions.size(); ++i) {
    const V3 n = normalize(m.normals[i]), r = normalize(m.positions[i]);
    EXPECT_NEAR(std::fabs(dot(n, r)), 1, 1e-5) << i;
    side += dot(n, r) > 0 ? 1 : -1;
  }
  EXPECT_EQ(std::abs(side), 10);  // one orientation for all
}

// A single triangle, all boundary: old vertices 3/4 v + 1/8 (two neighbours), edge points the
// midpoints; the limit 3/5 v + 1/5 (boundary neighbours). A = (0,0,0), B = (1,0,0), C = (0,1,0):
// A' = (1/8, 1/8), its limit 3/5 A' + 1/5 ((1/2, 0) + (0, 1/2)) = (7/40, 7/40); the midpoint of AB
// at its limit 3/5 (1/2, 0) + 1/5 (A' + B') = (19/40, 1/20) with B' = (3/4, 1/8).
TEST(PbrtLoopSubdiv, BoundaryRulesOnOneTriangle) {
  const SubdividedMesh m = loopSubdivide(1, {0, 1, 2}, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, 1000);
  ASSERT_EQ(m.positions.size(), 6u);
  EXPECT_EQ(m.indices.size(), 12u);
  EXPECT_NEAR(m.positions[0].x, 7.0 / 40, 1e-7);
  EXPECT_NEAR(m.positions[0].y, 7.0 / 40, 1e-7);
  const V3 eab = m.positions[3];  // the first edge met: A-B
  EXPECT_NEAR(eab.x, 19.0 / 40, 1e-7);
  EXPECT_NEAR(eab.y, 1.0 / 20, 1e-7);
  for (const V3& n : m.normals) EXPECT_NEAR(std::fabs(normalize(n).z), 1, 1e-6);
}

// A flat 4 x 4 grid of quads stays flat through three levels (positions z = 0, normals +-z),
// with 32 * 4^3 faces; bad meshes are refused by name.
TEST(PbrtLoopSubdiv, FlatGridStaysFlatAndBadMeshesAreRefused) {
  std::vector<V3> P;
  std::vector<uint32_t> idx;
  for (int y = 0; y <= 4; ++y)
    for (int x = 0; x <= 4; ++x) P.push_back({float(x), float(y), 0});
  for (uint32_t y = 0; y < 4; ++y)
    for (uint32_t x = 0; x < 4; ++x) {
      const uint32_t a = 5 * y + x;
      idx.insert(idx.end(), {a, a + 1, a + 6, a, a + 6, a + 5});
    }
  const SubdividedMesh m = loopSubdivide(3, idx, P, 1 << 20);
  EXPECT_EQ(m.indices.size(), 3u * 32 * 64);
  for (size_t i = 0; i < m.positions.size(); ++i) {
    EXPECT_EQ(m.positions[i].z, 0.0f) << i;
    EXPECT_NEAR(normalize(m.normals[i]).z, -1, 1e-6) << i;  // pbrt-v4's one-ring order: against the winding
  }
  auto error = [](std::vector<uint32_t> id, size_t maxT = 1000) {
    try {
      loopSubdivide(1, id, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}}, maxT);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error({0, 1, 2, 0, 1, 3, 1, 0, 4}).find("edge 0-1 is used twice"), std::string::npos);
  EXPECT_NE(error({0, 1, 2, 0, 3, 4}).find("vertex 0 is non-manifold"), std::string::npos);
  EXPECT_NE(error({0, 1, 1}).find("repeats a vertex"), std::string::npos);
  EXPECT_NE(error({0, 1, 2}, 3).find("more than 3 triangles"), std::string::npos);
  // In a scene: the trianglemesh it becomes, and the refusals with file:line.
  const auto s = loadScene(scene("Shape \"loopsubdiv\" \"integer levels\" 2 \"integer indices\" [0 1 2 0 2 3 0 3 1 1 3 2] "
                                 "\"point3 P\" [1 1 1 1 -1 -1 -1 1 -1 -1 -1 1]\n"));
  ASSERT_EQ(s->meshes.size(), 1u);
  EXPECT_EQ(s->meshes[0].materials.size(), 4u * 16);
  EXPECT_EQ(s->meshes[0].normals.size(), s->meshes[0].positions.size());
  const std::string e = errorOf(scene("\n\nShape \"loopsubdiv\" \"integer indices\" [0 1 2 0 1 2] \"point3 P\" [0 0 0 1 0 0 0 1 0]\n"));
  EXPECT_NE(e.find("s.pbrt:5: Shape 'loopsubdiv': edge 0-1 is used twice"), std::string::npos) << e;
  EXPECT_NE(errorOf(scene("Shape \"loopsubdiv\" \"integer levels\" 20 \"integer indices\" [0 1 2] \"point3 P\" [0 0 0 1 0 0 0 1 0]\n"))
                .find("more than 2097152 triangles"),
            std::string::npos);
  EXPECT_NE(errorOf(scene("Shape \"loopsubdiv\" \"integer levels\" -1 \"integer indices\" [0 1 2] \"point3 P\" [0 0 0 1 0 0 0 1 0]\n"))
                .find("levels must be >= 0"),
            std::string::npos);
}

TEST(PbrtScene, AreaLightScalePowerAndSides) {
  const auto s = loadScene(scene("AreaLightSource \"diffuse\" \"rgb L\" [1 2 3] \"float scale\" 2\n" + kQuad));
  const Material& m = s->materials[s->meshes[0].materials[0]];
  EXPECT_EQ(m.emission.y, 4.f);
  EXPECT_FALSE(m.twoSidedEmission);
  // "power" P: each shape (each triangle, of area 1/2) is scaled to L = P / (pi area).
  const auto p = loadScene(scene("AreaLightSource \"diffuse\" \"float power\" 10 \"bool twosided\" true\n" + kQuad));
  const Material& q = p->materials[p->meshes[0].materials[0]];
  EXPECT_NEAR(q.emission.x, 10 / (2 * M_PI * 0.5), 1e-5);
  EXPECT_TRUE(q.twoSidedEmission);
  // Blackbody: unit luminance times the scale (pbrt-v4 normalises non-RGB light spectra).
  const auto b = loadScene(scene("AreaLightSource \"diffuse\" \"blackbody L\" 6500 \"float scale\" 3\n" + kQuad));
  const V3 e = b->materials[b->meshes[0].materials[0]].emission;
  EXPECT_NEAR(luminance(e), 3, 0.03);
  EXPECT_NEAR(e.x / e.z, 1, 0.05);  // 6500 K is near the D65 white
  // The film's imaging ratio: ISO 200 doubles every emitter.
  const auto iso = loadScene(scene("AreaLightSource \"diffuse\"\n" + kQuad, "Film \"rgb\" \"float iso\" 200\n"));
  EXPECT_EQ(iso->materials[iso->meshes[0].materials[0]].emission.x, 2.f);
}

TEST(PbrtScene, ReverseOrientationFlipsTheWinding) {
  const auto s = loadScene(scene("AttributeBegin\nReverseOrientation\n" + kQuad + "AttributeEnd\n" + kQuad));
  ASSERT_EQ(s->meshes.size(), 2u);
  EXPECT_LT(s->meshes[0].faces[0].n.z, 0);
  EXPECT_GT(s->meshes[1].faces[0].n.z, 0);
  // A handedness swap flips it too: the normal +z under Scale 1 1 -1 is -z, as a transformed normal.
  const auto m = loadScene(scene("Scale 1 1 -1\n" + kQuad));
  EXPECT_LT(m->meshes[0].faces[0].n.z, 0);
}

// One-sided emission: the back of a pbrt-v4 area light is black, its front is L.
TEST(PbrtScene, OneSidedAreaLightIsBlackFromBehind) {
  for (const bool back : {false, true}) {
    const std::string cam = std::string("LookAt 0.5 0.5 ") + (back ? "3" : "-3") + "  0.5 0.5 0  0 1 0\nCamera \"perspective\" \"float fov\" 10\n";
    const auto s = loadScene(scene("AreaLightSource \"diffuse\" \"rgb L\" [2 2 2]\nMaterial \"diffuse\" \"rgb reflectance\" [0 0 0]\n" +
                                       std::string("Shape \"trianglemesh\" \"integer indices\" [0 1 2 0 2 3] \"point3 P\" [0 0 0 0 1 0 1 1 0 1 0 0]\n"),
                                   cam));
    RenderSettings st;
    st.width = st.height = 8, st.spp = 4, st.threads = 2;
    const RenderOutput r = render(*s, st);
    EXPECT_FLOAT_EQ(r.image.rgb[3 * (4 * 8 + 4)], back ? 0.0f : 2.0f) << (back ? "back" : "front");
  }
}

TEST(PbrtScene, FileSettingsAndSummary) {
  const auto s = loadScene(scene(kQuad, "Sampler \"halton\" \"integer pixelsamples\" 7\nIntegrator \"bdpt\" \"integer maxdepth\" 3\n"));
  const SceneFileSettings f = sceneFileSettings(*s);
  EXPECT_EQ(f.spp, 7);
  EXPECT_EQ(f.maxDepth, 3);
  EXPECT_EQ(f.pathSampler, PathSamplerKind::SobolOwen);
  EXPECT_NE(f.summary.find("integrator bdpt -> path (maxdepth 3)"), std::string::npos) << f.summary;
  EXPECT_NE(f.summary.find("sampler halton -> sobol-owen (nearest)"), std::string::npos) << f.summary;
  EXPECT_NE(f.summary.find("filter gaussian (exact"), std::string::npos) << f.summary;
  const SceneFileSettings d = sceneFileSettings(*loadScene(scene(kQuad)));
  EXPECT_EQ(d.spp, 16);  // pbrt-v4's defaults: zsobol, 16 samples, maxdepth 5
  EXPECT_EQ(d.maxDepth, 5);
  EXPECT_EQ(d.pathSampler, PathSamplerKind::ZSobol);
  EXPECT_TRUE(sceneFileSettings(*loadScene(std::string(SPH_SOURCE_DIR) + "/scenes/pbrt/cornell-box.json")).summary.empty());
}

// pbrt-v4's lightsampler is the renderer's light selection; bvh, pbrt-v4's default, when absent.
TEST(PbrtScene, LightSamplerIsTheLightSelection) {
  EXPECT_EQ(sceneFileSettings(*loadScene(scene(kQuad))).lightSelection, LightSelection::Bvh);
  EXPECT_NE(sceneFileSettings(*loadScene(scene(kQuad))).summary.find("lightsampler bvh (default)"), std::string::npos);
  for (auto [name, sel] : {std::pair{"power", LightSelection::Power}, std::pair{"uniform", LightSelection::Uniform},
                           std::pair{"bvh", LightSelection::Bvh}}) {
    const auto s = loadScene(scene(kQuad, std::string("Integrator \"path\" \"string lightsampler\" \"") + name + "\"\n"));
    EXPECT_EQ(sceneFileSettings(*s).lightSelection, sel) << name;
    EXPECT_NE(sceneFileSettings(*s).summary.find(std::string("lightsampler ") + name), std::string::npos);
  }
  const std::string e = errorOf(scene(kQuad, "Integrator \"path\" \"string lightsampler\" \"exhaustive\"\n"));
  EXPECT_NE(e.find("s.pbrt:1: parameter 'string lightsampler': 'exhaustive' (bvh, power, uniform)"), std::string::npos) << e;
}

// thindielectric is the renderer's thin dielectric; a conductor by reflectance r is eta 1 and
// k = 2 sqrt(r) / sqrt(1 - r) (pbrt-v4 materials.h), also as a coated conductor's base.
TEST(PbrtScene, ThinDielectricAndConductorReflectance) {
  const auto s = loadScene(scene(std::string("Material \"thindielectric\" \"float eta\" 1.3\n") + kQuad +
                                 "\nMaterial \"conductor\" \"rgb reflectance\" [0.9 0.5 0]\n" + kQuad +
                                 "\nMaterial \"coatedconductor\" \"rgb reflectance\" [0.5 0.5 0.5]\n" + kQuad));
  ASSERT_EQ(s->meshes.size(), 3u);
  const Material& thin = s->materials[s->meshes[0].materials[0]];
  EXPECT_EQ(thin.lobeSet, kLobeBit<ThinDielectric>);
  EXPECT_FLOAT_EQ(thin.paramsOf<ThinDielectric>().ior.value, 1.3f);
  const Material& c = s->materials[s->meshes[1].materials[0]];
  EXPECT_EQ(c.lobeSet, kLobeBit<Conductor>);
  EXPECT_FLOAT_EQ(c.paramsOf<Conductor>().eta.value.x, 1);
  EXPECT_NEAR(c.paramsOf<Conductor>().k.value.x, 6.0, 1e-5);
  EXPECT_NEAR(c.paramsOf<Conductor>().k.value.y, 2.0, 1e-6);
  EXPECT_FLOAT_EQ(c.paramsOf<Conductor>().k.value.z, 0);
  // The normal-incidence reflectance of eta 1, k: k^2 / (4 + k^2) = r.
  const float k = c.paramsOf<Conductor>().k.value.x;
  EXPECT_NEAR(k * k / (4 + k * k), 0.9, 1e-6);
  EXPECT_NEAR(s->materials[s->meshes[2].materials[0]].paramsOf<CoatedConductor>().k.value.x, 2.0, 1e-6);
  EXPECT_NE(errorOf(scene("Material \"conductor\" \"rgb reflectance\" [0.5 0.5 0.5] \"spectrum eta\" \"metal-Ag-eta\"\n" + std::string(kQuad)))
                .find("give either reflectance or eta and k"),
            std::string::npos);
}

TEST(PbrtScene, RefusalsNameFileLineAndWhat) {
  auto has = [](const std::string& e, const std::string& what) {
    EXPECT_NE(e.find(what), std::string::npos) << e;
  };
  has(errorOf(scene("\nMaterial \"measured\"\n")), "s.pbrt:4: material 'measured' is not supported");
  has(errorOf(scene("Material \"conductor\" \"rgb reflectance\" [0.9 0.9 0.9] \"rgb k\" [1 1 1]\n")), "give either reflectance or eta and k");
  has(errorOf(scene("Material \"conductor\" \"rgb reflectance\" [1.5 0.9 0.9]\n")), "a reflectance must be in [0, 1]");
  has(errorOf(scene("Material \"conductor\" \"spectrum eta\" \"metal-Zz-eta\"\n")), "unknown metal 'metal-Zz-eta'");
  has(errorOf(scene("Material \"coateddiffuse\" \"float thickness\" 0\n")), "thickness > 0");
  has(errorOf(scene("Material \"diffuse\" \"rgb reflectanc\" [1 1 1]\n")), "parameter 'rgb reflectanc' is not supported");
  has(errorOf(scene("Material \"diffuse\" \"rgb reflectance\" [2 1 1]\n")), "a reflectance must be in [0, 1]");
  has(errorOf(scene("Material \"diffuse\" \"float reflectance\" 1\n")), "expected rgb, spectrum or texture");
  has(errorOf(scene("Texture \"t\" \"spectrum\" \"ptex\" \"string filename\" \"a.ptx\"\n")), "class 'ptex' is not supported");
  has(errorOf(scene("Texture \"t\" \"spectrum\" \"imagemap\" \"string filename\" \"a.png\"\n")), "s.pbrt:3: parameter 'filename'");
  has(errorOf(scene("ObjectBegin \"o\"\n")), "s.pbrt:3: ObjectBegin 'o' without ObjectEnd");
  has(errorOf(scene("", "MakeNamedMedium \"fog\" \"string type\" \"homogeneous\"\n")), "participating media are not supported");
  has(errorOf(scene("MediumInterface \"fog\" \"\"\n")), "participating media are not supported");
  has(errorOf(scene("LightSource \"goniometric\"\n")), "LightSource 'goniometric' is not supported");
  has(errorOf(scene("LightSource \"infinite\" \"string filename\" \"sky.exr\"\n")), "sky.exr: cannot read");
  has(errorOf(scene(kQuad, "Film \"rgb\" \"integer xresolution\" 100000 \"integer yresolution\" 100000\n")),
      "parameter 'integer xresolution': must be in [1, 32768]");
  has(errorOf(scene(kQuad, "Camera \"orthographic\"\n")), "Camera 'orthographic' is not supported");
  has(errorOf(scene(kQuad, "Camera \"perspective\" \"float lensradius\" 0.1\n")), "depth of field is not supported");
  has(errorOf(scene(kQuad, "Integrator \"ambientocclusion\"\n")), "Integrator 'ambientocclusion' is not supported");
  has(errorOf(scene(kQuad, "\nPixelFilter \"sharp\"\n")), "s.pbrt:2: PixelFilter 'sharp' is not known");
  has(errorOf(scene("Camera \"perspective\"\n")), "Camera is allowed only before WorldBegin");
  has(errorOf(scene("AttributeEnd\n")), "AttributeEnd without AttributeBegin");
  has(errorOf(scene("NamedMaterial \"nope\"\n")), "no material named 'nope'");
  has(errorOf(scene("Shape \"trianglemesh\" \"integer indices\" [0 1 5] \"point3 P\" [0 0 0 1 0 0 0 1 0]\n")),
      "vertex index 5 out of range (3 vertices)");
  has(errorOf(scene("Shape \"plymesh\" \"string filename\" \"missing.ply\"\n")), "Shape 'plymesh': ");
  has(errorOf(scene("Scale 1e300 1e300 1e300\nScale 1e300 1e300 1e300\n")), "the transform is no longer finite");
}

// pbrt-v4's conductor (named metals reduced at 630, 532, 465 nm), rough dielectric and coated
// materials map onto the renderer's lobes of the same names and parameters.
TEST(PbrtScene, ConductorsCoatingsAndRoughDielectrics) {
  auto lobesOf = [](const std::string& mat) {
    const auto s = loadScene(scene(mat + kQuad));
    return lobeNames(s->materials[s->meshes[0].materials[0]].lobes);
  };
  EXPECT_NE(lobesOf("Material \"conductor\" \"spectrum eta\" \"metal-Ag-eta\" \"spectrum k\" \"metal-Ag-k\"\n").find("conductor"),
            std::string::npos);
  EXPECT_NE(lobesOf("Material \"conductor\" \"float roughness\" 0.2\n").find("glossy-conductor"), std::string::npos);
  EXPECT_NE(lobesOf("Material \"coateddiffuse\" \"float roughness\" 0.05\n").find("coated-diffuse"), std::string::npos);
  EXPECT_NE(lobesOf("Material \"coatedconductor\"\n").find("coated-conductor"), std::string::npos);
  const std::string smooth = lobesOf("Material \"dielectric\"\n"), rough = lobesOf("Material \"dielectric\" \"float roughness\" 0.3\n");
  EXPECT_NE(smooth, rough);
  EXPECT_NE(smooth.find("RT.specular"), std::string::npos) << smooth;
  const auto ag = loadScene(scene("Material \"conductor\" \"spectrum eta\" \"metal-Ag-eta\"\n" + kQuad));
  const Material& m = ag->materials[ag->meshes[0].materials[0]];
  EXPECT_EQ(m.paramsOf<Conductor>().eta.value.x, 0.1342f);  // pbrt-v4's Ag_eta at 630 nm
}

TEST(PbrtScene, ConstantTexturesAndNamedMaterials) {
  const auto s = loadScene(scene("Texture \"k\" \"spectrum\" \"constant\" \"rgb value\" [0.1 0.2 0.3]\n"
                                 "MakeNamedMaterial \"m\" \"string type\" \"diffuse\" \"texture reflectance\" \"k\"\n"
                                 "NamedMaterial \"m\"\n" + kQuad));
  const Material& m = s->materials[s->meshes[0].materials[0]];
  EXPECT_EQ(m.name, "m");
  EXPECT_TRUE(m.lobes & kDiffuseR);
}

// The sampled pixel offsets follow each filter's distribution: the tent's inverse cdf maps
// stratified numbers to its quantiles, and the tabulated gaussian puts each table cell's share of
// stratified numbers into that cell.
// An equal-area map of w x w texels: sky above (map z > 0) of radiance `up`, ground of `down`.
std::string writeEqualAreaMap(const fs::path& dir, const std::string& name, int w, int h, float up, float down) {
  image::Image img;
  img.width = w, img.height = h;
  img.rgb.resize(img.values());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const V3 d = equalAreaSquareToSphere({(float(x) + 0.5f) / float(w), (float(y) + 0.5f) / float(h)});
      for (int c = 0; c < 3; ++c) img.rgb[3 * (size_t(y) * size_t(w) + size_t(x)) + size_t(c)] = d.z > 0 ? up : down;
    }
  image::writeExrFile((dir / name).string(), img, {});
  return (dir / name).string();
}

TEST(PbrtScene, ImageInfiniteLightFrameScaleIlluminanceAndRefusals) {
  const fs::path d = tempDir();
  writeEqualAreaMap(d, "sky.exr", 32, 32, 2.0f, 0.5f);
  const std::string light = "Rotate -90 1 0 0\nLightSource \"infinite\" \"string filename\" \"sky.exr\"";
  const auto s = loadScene(write(d, "a.pbrt", "WorldBegin\nAttributeBegin\n" + light + " \"float scale\" 3\nAttributeEnd\n" + kQuad));
  ASSERT_TRUE(s->envMap);
  EXPECT_EQ(s->envRadiance.x, 3.f);
  // Rotate -90 about x takes the map's +z (the sky) to world +y.
  EXPECT_NEAR(s->envMap->radiance({0, 1, 0}).x, 2.0f, 1e-6);
  EXPECT_NEAR(s->envMap->radiance({0, -1, 0}).x, 0.5f, 1e-6);
  // "illuminance": pbrt-v4 weighs each texel by 2 pi / (w h), half its solid angle, so the map
  // comes out giving twice the illuminance asked for (checked with the exact texel solid angle).
  const auto e = loadScene(write(d, "e.pbrt", "WorldBegin\n" + light + " \"float illuminance\" 10\n" + kQuad));
  EXPECT_NEAR(e->envRadiance.x * e->envMap->upIlluminance(), 20.0, 1e-3);
  // Refusals at the LightSource's line.
  EXPECT_NE(errorOf(write(d, "b.pbrt", "WorldBegin\n" + light + " \"rgb L\" [1 1 1]\n")).find("b.pbrt:3: LightSource 'infinite': both"),
            std::string::npos);
  image::Image wide;
  wide.width = 8, wide.height = 4, wide.rgb.assign(wide.values(), 1.0f);
  image::writeExrFile((d / "wide.exr").string(), wide, {});
  EXPECT_NE(errorOf(write(d, "c.pbrt", "WorldBegin\nLightSource \"infinite\" \"string filename\" \"wide.exr\"\n")).find("c.pbrt:2:"),
            std::string::npos);
  EXPECT_NE(errorOf(write(d, "f.pbrt", "WorldBegin\nScale 1 2 1\nLightSource \"infinite\" \"string filename\" \"sky.exr\"\n")).find("rotation"),
            std::string::npos);
  EXPECT_NE(errorOf(write(d, "g.pbrt", "WorldBegin\n" + light + "\n" + light + "\n")).find("g.pbrt:5:"), std::string::npos);
  EXPECT_NE(errorOf(write(d, "h.pbrt", "WorldBegin\nLightSource \"infinite\" \"string filename\" \"none.exr\"\n")).find("h.pbrt:2:"),
            std::string::npos);
}

// Every file the scene reads (the main file, includes, PLY meshes, spectrum files, images) is in
// Scene::inputs, so that render refuses an output written over one of them.
TEST(PbrtScene, InputsListEveryFileTheSceneReads) {
  const fs::path d = tempDir();
  writeEqualAreaMap(d, "sky.exr", 8, 8, 1.0f, 1.0f);
  write(d, "m.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                    "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  write(d, "eta.spd", "400 0.2\n500 0.3\n600 0.4\n700 0.5\n");
  write(d, "inc.pbrt", "Shape \"plymesh\" \"string filename\" \"m.ply\"\n");
  const std::string main = write(d, "main.pbrt",
                                 "WorldBegin\nLightSource \"infinite\" \"string filename\" \"sky.exr\"\n"
                                 "Material \"conductor\" \"spectrum eta\" \"eta.spd\" \"spectrum k\" \"eta.spd\"\nInclude \"inc.pbrt\"\n");
  const auto s = loadScene(main);
  for (const char* f : {"main.pbrt", "inc.pbrt", "m.ply", "eta.spd", "sky.exr"})
    EXPECT_TRUE(std::any_of(s->inputs.begin(), s->inputs.end(), [&](const std::string& i) { return fs::path(i).filename() == f; }))
        << f << " is not among the scene's inputs";
}

// The image infinite light and its JSON twin (an equal-area map of scenes/env-sky) agree within noise.
TEST(PbrtScene, EnvSkyTwinMatchesItsJsonTwinSlow) {
  const std::string dir = std::string(SPH_SOURCE_DIR) + "/scenes/pbrt/";
  const auto p = loadScene(dir + "env-sky.pbrt"), j = loadScene(dir + "env-sky.json");
  RenderSettings st;
  st.spp = 128, st.maxDepth = 5, st.threads = 2;
  EXPECT_EQ(sph::test::readers::expectSameImage(*p, *j, st, 21, 22, 0.01).image.width, 64);
}

TEST(PbrtScene, PixelFilterOffsetsFollowTheirDistributions) {
  const auto t = loadScene(scene(kQuad, "PixelFilter \"triangle\" \"float xradius\" 1.5\n"));
  const PixelFilter& f = t->camera.filter;
  ASSERT_EQ(f.kind, PixelFilter::Triangle);
  for (int i = 0; i < 1000; ++i) {
    const float u = (float(i) + 0.5f) / 1000, x = f.offsetX(u) / f.rx;
    const float cdf = x < 0 ? 0.5f * (1 + x) * (1 + x) : 1 - 0.5f * (1 - x) * (1 - x);
    EXPECT_NEAR(cdf, u, 2e-6) << u;
  }
  const auto g = loadScene(scene(kQuad));  // the default: gaussian, radius 1.5, sigma 0.5
  const PixelFilter& gf = g->camera.filter;
  ASSERT_EQ(gf.kind, PixelFilter::Tabulated);
  ASSERT_EQ(gf.cdfX.size(), 49u);  // 32 cells per unit radius
  const int n = 48, N = 48000;
  std::vector<int> count(n, 0);
  for (int i = 0; i < N; ++i) {
    const float x = gf.offsetX((float(i) + 0.5f) / float(N));
    ++count[size_t(std::clamp(int((x + 1.5f) / 3.0f * n), 0, n - 1))];
  }
  for (int c = 0; c < n; ++c) EXPECT_NEAR(count[size_t(c)], (gf.cdfX[size_t(c) + 1] - gf.cdfX[size_t(c)]) * N, 1.5) << c;
  // The centre cells hold more than the edge cells (a bell, zero at the radius).
  EXPECT_GT(gf.cdfX[25] - gf.cdfX[24], 10 * (gf.cdfX[1] - gf.cdfX[0]));
  EXPECT_TRUE(loadScene(scene(kQuad, "PixelFilter \"box\"\n"))->camera.filter.isDefault());
  for (const char* f : {"mitchell", "sinc"}) {
    const auto s = loadScene(scene(kQuad, std::string("PixelFilter \"") + f + "\"\n"));
    EXPECT_EQ(s->camera.filter.kind, PixelFilter::Tabulated) << f;
    EXPECT_NE(sceneFileSettings(*s).summary.find(std::string(f) + " (approximated"), std::string::npos) << f;
  }
}

// The twin scenes: the same box in both formats renders the same image within noise (per-pixel
// z-test with both variances, alpha 0.01 per pixel, 99% of the pixels must pass; fixed seeds).
TEST(PbrtScene, CornellTwinMatchesItsJsonTwinSlow) {
  const std::string dir = std::string(SPH_SOURCE_DIR) + "/scenes/pbrt/";
  const auto p = loadScene(dir + "cornell-box.pbrt"), j = loadScene(dir + "cornell-box.json");
  RenderSettings st;
  st.spp = 256, st.maxDepth = 5, st.threads = 2;
  const RenderOutput a = sph::test::readers::expectSameImage(*p, *j, st, 11, 12, 0.01);
  ASSERT_EQ(a.image.width, 48);
  st.seed = 12;
  // The JSON camera (right = forward x up) looking +z sees the red wall (x = 0) on the right;
  // without Scale -1 1 1, pbrt-v4's left-handed camera (right = up x forward) sees it on the left.
  std::ifstream in(dir + "cornell-box.pbrt");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = text.find("\nScale -1 1 1\n");
  ASSERT_NE(at, std::string::npos);
  text = text.substr(0, at + 1) + text.substr(at + 14);
  const RenderOutput m = render(*loadScene(write(tempDir(), "mirrored.pbrt", text)), st);
  auto redMinusGreen = [](const RenderOutput& o, bool left) {
    double d = 0;
    for (int y = 0; y < 48; ++y)
      for (int x = left ? 0 : 40; x < (left ? 8 : 48); ++x) d += o.image.rgb[3 * (48 * y + x)] - o.image.rgb[3 * (48 * y + x) + 1];
    return d;
  };
  EXPECT_LT(redMinusGreen(a, true), 0);
  EXPECT_GT(redMinusGreen(a, false), 0);
  EXPECT_GT(redMinusGreen(m, true), 0);
  EXPECT_LT(redMinusGreen(m, false), 0);
}

fs::path fieldDir() {
  for (const char* rel : {"/../shared/scenes/field", "/../../shared/scenes/field"})
    if (fs::is_directory(std::string(SPH_SOURCE_DIR) + rel)) return std::string(SPH_SOURCE_DIR) + rel;
  return {};
}

// Every pbrt-v4 scene of the field renders finite at a small size, or is refused with its
// file:line and what is not supported (media, materials the renderer lacks).
TEST(PbrtField, EveryFieldSceneRendersFiniteOrIsRefusedClearlySlow) {
  const fs::path dir = fieldDir();
  if (dir.empty()) GTEST_SKIP() << "the field scenes (shared/scenes/field next to the source tree) are not here";
  int rendered = 0, refused = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().extension() != ".pbrt") continue;
    const std::string path = e.path().string();
    std::shared_ptr<const Scene> s;
    try {
      s = loadScene(path);
    } catch (const std::exception& ex) {
      const std::string msg = ex.what();
      EXPECT_NE(msg.find(path + ":"), std::string::npos) << msg;
      EXPECT_NE(msg.find("not supported"), std::string::npos) << msg;
      ++refused;
      continue;
    }
    RenderSettings st;
    st.width = st.height = 16, st.spp = 2, st.threads = 2, st.maxDepth = 5;
    const RenderOutput r = render(*s, st);
    double sum = 0;
    for (float v : r.image.rgb) {
      ASSERT_TRUE(std::isfinite(v)) << path;
      sum += v;
    }
    EXPECT_GT(sum, 0) << path;
    EXPECT_EQ(r.stats.nonFinite, 0u) << path;
    ++rendered;
  }
  EXPECT_GE(rendered, 8);  // all but the three with participating media
  EXPECT_EQ(rendered + refused, 11);
}

}  // namespace
}  // namespace sph::test::readers
