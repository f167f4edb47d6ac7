// Loader unit tests: every way a scene, OBJ or MTL file used to crash the loader, slip past its
// validation or be misreported, each now a clear error naming file:line (or a file-level error
// saying what the path is).
#include <sys/stat.h>

#include <cmath>

#include "tests/hostile/hostile.h"

namespace sph::test::hostile {
namespace {

// Deep JSON nesting: refused by a depth pre-scan before any recursive code sees it; the line of
// the first level beyond the cap is named. The cap is 64 levels (the root object is level 1).
TEST(JsonNesting, DeepNestingIsAnErrorNotACrash) {
  TempDir d;
  writeBytes(d / "d.json", "{\"comment\":" + std::string(100000, '[') + std::string(100000, ']') + "}");
  const std::string e = loadError(d / "d.json");
  EXPECT_TRUE(has(e, "d.json:1: JSON nested deeper than 64 levels")) << e;
}

TEST(JsonNesting, CapIsExactlySixtyFourLevels) {
  TempDir d;
  auto withComment = [](int arrays) {
    return sceneJson(",\n\"comment\":\n" + std::string(size_t(arrays), '[') + std::string(size_t(arrays), ']'));
  };
  writeBytes(d / "ok.json", withComment(63));  // 1 + 63 = 64 levels
  EXPECT_EQ(loadError(d / "ok.json"), "");
  writeBytes(d / "deep.json", withComment(64));
  EXPECT_TRUE(has(loadError(d / "deep.json"), "deep.json:6: JSON nested deeper than 64 levels")) << loadError(d / "deep.json");
}

// The line-number scanner keeps only the current path: a huge flat array before an error still
// gets the error's line right (and costs no per-element memory; see the slow scaling test).
TEST(JsonLines, ErrorAfterHugeArrayNamesItsLine) {
  TempDir d;
  std::string big = "[";
  for (int i = 0; i < 200000; ++i) big += i ? ",\n0" : "0";
  big += "]";
  writeBytes(d / "s.json", "{\"comment\": " + big + ",\n\"camera\": {\"fov\": \"wide\", \"position\": [0, 0, 1]}}\n");
  const std::string e = loadError(d / "s.json");
  EXPECT_TRUE(has(e, "s.json:200001: 'camera/fov': expected a number")) << e;
}

TEST(JsonKeys, DuplicateKeysAreAnErrorWithBothLines) {
  TempDir d;
  writeBytes(d / "s.json", "{\"camera\": {\"position\": [0, 0, 1],\n \"look_at\": [0, 0, 0],\n \"position\": [0, 0, 2]}}");
  EXPECT_TRUE(has(loadError(d / "s.json"), "s.json:3: duplicate key 'position' (first at line 1)")) << loadError(d / "s.json");
  // The same key spelled with a \u escape is the same key.
  writeBytes(d / "u.json", sceneJson(",\n\"comment\": 1,\n\"\\u0063omment\": 2"));
  EXPECT_TRUE(has(loadError(d / "u.json"), "u.json:6: duplicate key 'comment' (first at line 5)")) << loadError(d / "u.json");
  // Equal keys in different objects are fine.
  writeBytes(d / "ok.json", sceneJson(",\n\"comment\": {\"a\": {\"x\": 1}, \"b\": {\"x\": 1}}"));
  EXPECT_EQ(loadError(d / "ok.json"), "");
}

TEST(JsonNumbers, OverflowingNumbersNameFileAndLine) {
  TempDir d;
  writeBytes(d / "s.json", "{\n\"camera\": {\"position\": [0, 0,\n 1e400]}}");
  EXPECT_TRUE(has(loadError(d / "s.json"), "s.json:3: number '1e400' is too large for a double")) << loadError(d / "s.json");
  // Finite as a double but not as the renderer's float.
  writeBytes(d / "f.json", "{\n\"camera\": {\"position\": [0, 0, 1e39]}}");
  EXPECT_TRUE(has(loadError(d / "f.json"), "f.json:2: 'camera/position/2': 1e+39 is not finite as a 32-bit float"))
      << loadError(d / "f.json");
}

TEST(JsonRanges, RangeErrorsNameTheKey) {
  TempDir d;
  writeBytes(d / "s.json", "{\"camera\": {\"position\": [0, 0, 3]},\n\"materials\": {\"w\": {\n\"diffuse\": [0.5, 2, 0]}}}");
  EXPECT_TRUE(has(loadError(d / "s.json"), "s.json:3: 'materials/w/diffuse/1': 2 is out of range [0, 1]"))
      << loadError(d / "s.json");
  writeBytes(d / "i.json", "{\"image\": {\"width\": 99999},\n\"camera\": {\"position\": [0, 0, 3]}}");
  EXPECT_TRUE(has(loadError(d / "i.json"), "i.json:1: 'image/width': 99999 is out of range [1, 32768]")) << loadError(d / "i.json");
}

// Emitted values are bounded so the renderer's float arithmetic stays finite: 3e38 used to
// overflow (to inf, summed over channels) and render black with 0 non-finite samples reported.
TEST(Emission, ValuesAboveTheBoundAreErrors) {
  TempDir d;
  const std::string cam = "{\"camera\": {\"position\": [0, 0, 3]},\n";
  writeBytes(d / "e.json", cam + "\"materials\": {\"w\": {\"emission\": 3e38}}}");
  EXPECT_TRUE(has(loadError(d / "e.json"), "e.json:2: 'materials/w/emission': 3e+38 is out of range [0, 1e+12]"))
      << loadError(d / "e.json");
  writeBytes(d / "p.json", cam + "\"lights\": [{\"type\": \"point\", \"position\": [0, 0, 1], \"intensity\": 3e38}]}");
  EXPECT_TRUE(has(loadError(d / "p.json"), "'lights/0/intensity': 3e+38 is out of range [0, 1e+12]")) << loadError(d / "p.json");
  writeBytes(d / "v.json", cam + "\"lights\": [{\"type\": \"environment\", \"radiance\": [1, 1, 2e12]}]}");
  EXPECT_TRUE(has(loadError(d / "v.json"), "'lights/0/radiance/2': 2e+12 is out of range [0, 1e+12]")) << loadError(d / "v.json");
}

// At the bound, every light type renders finite, non-black pixels with no excluded sample.
TEST(Emission, TheBoundRendersFinite) {
  TempDir d;
  writeBytes(d / "s.json", R"({
  "camera": {"position": [0, 1, 3], "look_at": [0, 0, 0]},
  "materials": {"floor": {"diffuse": 0.9}, "hot": {"diffuse": 0.5, "emission": 1e12}},
  "meshes": [
    {"material": "floor", "vertices": [[-5,0,-5],[5,0,-5],[5,0,5],[-5,0,5]], "triangles": [[0,1,2,3]]},
    {"material": "hot", "vertices": [[-1,2,-1],[1,2,-1],[1,2,1],[-1,2,1]], "triangles": [[0,1,2,3]]}],
  "spheres": [{"center": [0, 0.5, 0], "radius": 0.5, "material": "hot"}],
  "lights": [{"type": "point", "position": [0, 1.5, 0], "intensity": 1e12},
             {"type": "environment", "radiance": 1e12}]
})");
  auto scene = render::loadScene((d / "s.json").string());
  for (const char* integrator : {"bsdf", "mis"}) {
    render::RenderSettings st;
    st.width = st.height = 8, st.spp = 8, st.threads = 2, st.integrator = render::parseIntegrator(integrator);
    const render::RenderOutput r = render::render(*scene, st);
    EXPECT_EQ(r.stats.nonFinite, 0u) << integrator;
    double sum = 0;
    for (float v : r.image.rgb) {
      ASSERT_TRUE(std::isfinite(v)) << integrator;
      sum += v;
    }
    EXPECT_GT(sum, 0) << integrator;
  }
}

// A lone CR ends a line for tinyobjloader, so it must for every scan: before, the 'mtllib' scan
// split only at \n, skipped the library's validation, and Kd 5 rendered.
TEST(ObjLines, LoneCrBeforeMtllibStillValidatesTheLibrary) {
  TempDir d;
  writeBytes(d / "a.obj", "# x\rmtllib e.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nusemtl m\nf 1 2 3\n");
  writeBytes(d / "e.mtl", "newmtl m\nKd 5 5 5\nbogus 1\n");
  EXPECT_TRUE(has(loadError(d / "a.obj"), "e.mtl:3: unknown material parameter 'bogus'")) << loadError(d / "a.obj");
  writeBytes(d / "e.mtl", "newmtl m\rKd 5 5 5\r");
  EXPECT_TRUE(has(loadError(d / "a.obj"), "e.mtl:2: material 'm': Kd: diffuse component 5 is out of range [0, 1]"))
      << loadError(d / "a.obj");
  // CR, CRLF and LF line ends all count lines the same way.
  writeBytes(d / "e.mtl", "newmtl m\r\nKd 0.5 0.5 0.5\r\n");
  writeBytes(d / "b.obj", "mtllib e.mtl\rv -1 -1 0\r\nv 1 -1 0\nv 1 1 0\rusemtl m\r\nf 1 2 4\n");
  EXPECT_TRUE(has(loadError(d / "b.obj"), "b.obj:6: face index '4' out of range")) << loadError(d / "b.obj");
}

// MTL values get the JSON rules, checked on the float values the renderer uses, at the line that
// set them.
TEST(MtlRanges, SameRulesAsJson) {
  TempDir d;
  writeBytes(d / "a.obj", triangleObj());
  struct Case {
    const char* mtl;
    const char* error;
  };
  const Case cases[] = {
      {"newmtl m\nKd 2 2 2\n", "e.mtl:2: material 'm': Kd: diffuse component 2 is out of range [0, 1]"},
      {"newmtl m\nKd -1 0.5 0.5\n", "e.mtl:2: material 'm': Kd: diffuse component -1 is out of range [0, 1]"},
      {"newmtl m\nKe -5 0 0\n", "e.mtl:2: material 'm': Ke: emission component -5 is out of range [0, 1e+12]"},
      {"newmtl m\nKe 3e38 0 0\n", "e.mtl:2: material 'm': Ke: emission component 3e+38 is out of range [0, 1e+12]"},
      {"newmtl m\nKe 1e39 0 0\n", "e.mtl:2: value '1e39' for 'Ke' is not finite as a 32-bit float"},
      {"newmtl m\nKd 0.6 0.6 0.6\nKs 0.6 0.6 0.6\nillum 2\n", "e.mtl:1: material 'm': reflects/transmits more than it receives"},
      {"newmtl m\nKd 0.6 0.6 0.6\nKs 0.6 0.6 0.6\nillum 3\n", "e.mtl:1: material 'm': reflects/transmits more than it receives"},
      {"newmtl m\nKs 0.5 0.5 0.5\nNs 1e7\nillum 2\n", "e.mtl:3: material 'm': Ns: GGX roughness"},
      {"newmtl m\nNi 10\nillum 4\n", "e.mtl:2: material 'm': Ni: index of refraction 10 is out of range [0.25, 4]"},
      {"newmtl m\nTf 2 2 2\nillum 4\n", "e.mtl:2: material 'm': Tf: tint component 2 is out of range [0, 1]"},
      {"newmtl m\nd 1.5\n", "e.mtl:2: material 'm': dissolve 1.5 is out of range [0, 1]"},
      {"newmtl m\nKd 0.5\nnewmtl m\n", "e.mtl:3: material 'm' is defined twice"},
  };
  for (const Case& c : cases) {
    writeBytes(d / "e.mtl", c.mtl);
    const std::string e = loadError(d / "a.obj");
    EXPECT_TRUE(has(e, c.error)) << c.mtl << "-> " << e;
  }
  // Illum 1 ignores Ks, so Kd + Ks > 1 is no lobe sum there; and values at the bounds load.
  writeBytes(d / "e.mtl", "newmtl m\nKd 1 1 1\nKs 0.6 0.6 0.6\nillum 1\nKe 1e12 0 0\n");
  EXPECT_EQ(loadError(d / "a.obj"), "");
}

// Values tinyobjloader would take and "fix" silently are refused at their line, with the key the
// user wrote: a negative or zero Ni used 1.5, Ns -3 rendered, illum 99 was diffuse, and Tr 2 was
// reported as "dissolve -1", a value the file never held.
TEST(MtlRanges, RefusedWithTheKeyTheUserWrote) {
  TempDir d;
  writeBytes(d / "a.obj", triangleObj());
  struct Case {
    const char* mtl;
    const char* error;
  };
  const Case cases[] = {
      {"newmtl m\nillum 4\nNi -2\n", "e.mtl:3: material 'm': Ni: index of refraction -2 is out of range [0.25, 4]"},
      {"newmtl m\nillum 4\nNi 0\n", "e.mtl:3: material 'm': Ni: index of refraction 0 is out of range [0.25, 4]"},
      {"newmtl m\nKs 0.5 0.5 0.5\nNs -3\nillum 2\n", "e.mtl:3: material 'm': Ns: specular exponent -3 is negative"},
      {"newmtl m\nillum 99\n", "e.mtl:2: material 'm': illum 99 is not a supported illumination model (supported: 0, 1, 2, 3, 4, 5, 6, 7)"},
      {"newmtl m\nillum 2.5\n", "e.mtl:2: material 'm': illum 2.5 is not a supported illumination model"},
      {"newmtl m\nTr 2\n", "e.mtl:2: material 'm': Tr: transparency 2 is out of range [0, 1]"},
      {"newmtl m\nTr -0.5\n", "e.mtl:2: material 'm': Tr: transparency -0.5 is out of range [0, 1]"},
      {"newmtl m\nKd 0.5 0.5\n", "e.mtl:2: material 'm': 'Kd' takes 1 number (grey) or 3 (r g b), got 2"},
  };
  for (const Case& c : cases) {
    writeBytes(d / "e.mtl", c.mtl);
    const std::string e = loadError(d / "a.obj");
    EXPECT_TRUE(has(e, c.error)) << c.mtl << "-> " << e;
  }
  // Ni on a material that is not transparent is not used, so any value loads; Tr 0.25 is glass.
  writeBytes(d / "e.mtl", "newmtl m\nKd 0.5 0.5 0.5\nNi 0\n");
  EXPECT_EQ(loadError(d / "a.obj"), "");
  writeBytes(d / "e.mtl", "newmtl m\nTr 0.25\nNi 1.33\n");
  EXPECT_EQ(loadError(d / "a.obj"), "");
}

// Face corners tinyobjloader reads differently from the validator are refused at their line: it
// failed on "1/" with its own message, and a polygon that revisits a vertex triangulated to nothing
// ("OBJ has no faces").
TEST(ObjFaces, CornersAndPolygonsTheTwoParsersAgreeOn) {
  TempDir d;
  const std::string verts = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n";
  struct Case {
    const char* face;
    const char* error;
  };
  const Case cases[] = {
      {"f 1/ 2/ 3/\n", "a.obj:5: malformed face corner '1/' (expected v, v/vt, v//vn or v/vt/vn)"},
      {"f 1// 2// 3//\n", "a.obj:5: malformed face corner '1//'"},
      {"f 1/1/1/1 2 3\n", "a.obj:5: malformed face corner '1/1/1/1'"},
      {"f /1 2 3\n", "a.obj:5: face corner '/1' has no vertex index"},
      {"f 1 2 3 1 2 3\n", "a.obj:5: polygon of 6 vertices uses vertex 1 twice (split it into triangles)"},
      {"f 1 2 4 -3\n", "a.obj:5: polygon of 4 vertices uses vertex 2 twice"},
  };
  for (const Case& c : cases) {
    writeBytes(d / "a.obj", verts + c.face);
    const std::string e = loadError(d / "a.obj");
    EXPECT_TRUE(has(e, c.error)) << c.face << "-> " << e;
  }
  // The forms the validator accepts load.
  for (const char* ok : {"f 1 2 3\n", "f 1/1 2/1 3/1\n", "f 1//1 2//1 3//1\n", "f 1/1/1 2/1/1 3/1/1\n", "f 1 2 4 3\n"}) {
    writeBytes(d / "a.obj", verts + "vt 0 0\nvn 0 0 1\n" + ok);
    EXPECT_EQ(loadError(d / "a.obj"), "") << ok;
  }
}

// A file whose triangles are all degenerate says so, not only "no geometry".
TEST(ObjFaces, OnlyDegenerateTrianglesSaySo) {
  TempDir d;
  writeBytes(d / "a.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
  const std::string e = loadError(d / "a.obj");
  EXPECT_TRUE(has(e, "a.obj: scene has no geometry (its 1 triangle(s) are all degenerate: zero or non-finite area, skipped)"))
      << e;
}

TEST(ObjMaterials, UndefinedUsemtlIsAnError) {
  TempDir d;
  writeBytes(d / "e.mtl", "newmtl m\nKd 0.5 0.5 0.5\n");
  writeBytes(d / "a.obj", "mtllib e.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nusemtl nope\nf 1 2 3\n");
  EXPECT_TRUE(has(loadError(d / "a.obj"), "a.obj:5: usemtl 'nope': no material of that name")) << loadError(d / "a.obj");
  // tinyobjloader knows a material only after its mtllib line.
  writeBytes(d / "b.obj", "usemtl m\nmtllib e.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nf 1 2 3\n");
  EXPECT_TRUE(has(loadError(d / "b.obj"), "b.obj:1: usemtl 'm': no material of that name (no 'mtllib' before this line)"))
      << loadError(d / "b.obj");
  // Faces before any usemtl keep the documented default material.
  writeBytes(d / "c.obj", "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nf 1 2 3\n");
  EXPECT_EQ(loadError(d / "c.obj"), "");
}

// tinyobjloader reads only the first new file of an 'mtllib' line; materials of the others are
// unknown to it, so they are unknown to the check too, and a warning says the file was not read.
TEST(ObjMaterials, OnlyTheFirstLibraryOfAnMtllibLineIsRead) {
  TempDir d;
  writeBytes(d / "e.mtl", "newmtl m\nKd 0.5 0.5 0.5\n");
  writeBytes(d / "f.mtl", "newmtl q\nKd 0.5 0.5 0.5\n");
  writeBytes(d / "a.obj", "mtllib e.mtl f.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nusemtl m\nf 1 2 3\n");
  auto scene = render::loadScene((d / "a.obj").string());
  const auto w = render::sceneWarnings(*scene);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_TRUE(has(w[0], "a.obj:1: material library 'f.mtl' not read")) << w[0];
  writeBytes(d / "b.obj", "mtllib e.mtl f.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nusemtl q\nf 1 2 3\n");
  EXPECT_TRUE(has(loadError(d / "b.obj"), "b.obj:5: usemtl 'q': no material of that name")) << loadError(d / "b.obj");
}

// A directory says it is one, for the scene, a mesh file and a material library.
TEST(Paths, DirectoriesAreNamedAsSuch) {
  TempDir d;
  fs::create_directories(d / "x.json");
  EXPECT_TRUE(has(loadError(d / "x.json"), "x.json: is a directory (expected a scene file: .json, .obj, .pbrt, .ply or .xml)"))
      << loadError(d / "x.json");
  fs::create_directories(d / "y.obj");
  EXPECT_TRUE(has(loadError(d / "y.obj"), "y.obj: is a directory")) << loadError(d / "y.obj");
  fs::create_directories(d / "mesh.obj");
  writeBytes(d / "s.json", "{\"camera\": {\"position\": [0, 0, 3]},\n\"meshes\": [{\"file\": \"mesh.obj\"}]}");
  EXPECT_TRUE(has(loadError(d / "s.json"), "s.json:2: mesh file: " + (d / "mesh.obj").string() + ": is a directory (expected an OBJ file)"))
      << loadError(d / "s.json");
  fs::create_directories(d / "e.mtl");
  writeBytes(d / "a.obj", triangleObj());
  EXPECT_TRUE(has(loadError(d / "a.obj"), "a.obj:1: material library: " + (d / "e.mtl").string() +
                                              ": is a directory (expected an MTL material library)"))
      << loadError(d / "a.obj");
}

// mtllib may point at any file; an error about it never echoes what the file contains.
TEST(Paths, ForeignFileAsMtlIsNotEchoed) {
  TempDir d;
  writeBytes(d / "secret", "root-password-hunter2 x y\nsecond line\n");
  writeBytes(d / "a.obj", "mtllib secret\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nf 1 2 3\n");
  const std::string e = loadError(d / "a.obj");
  EXPECT_TRUE(has(e, "secret:1: not an MTL material library (its first statement is not 'newmtl')")) << e;
  EXPECT_FALSE(has(e, "hunter2")) << e;
  EXPECT_FALSE(has(e, "root-password")) << e;
}

// Nothing reads an unbounded stream: special files are refused by what they are, before any read
// (a FIFO without a writer would block forever, /dev/zero never ends).
TEST(Paths, SpecialFilesAreRefusedWithoutReading) {
  TempDir d;
  ASSERT_EQ(::mkfifo((d / "f.json").c_str(), 0600), 0);
  EXPECT_TRUE(has(loadError(d / "f.json"), "f.json: is a FIFO (expected a scene file; only regular files are read)"))
      << loadError(d / "f.json");
  fs::create_symlink("/dev/zero", d / "z.json");
  EXPECT_TRUE(has(loadError(d / "z.json"), "z.json: is a character device")) << loadError(d / "z.json");
  fs::create_symlink("/dev/zero", d / "z.obj");
  EXPECT_TRUE(has(loadError(d / "z.obj"), "z.obj: is a character device (expected an OBJ file")) << loadError(d / "z.obj");
  ASSERT_EQ(::mkfifo((d / "e.mtl").c_str(), 0600), 0);
  writeBytes(d / "a.obj", triangleObj());
  EXPECT_TRUE(has(loadError(d / "a.obj"), "e.mtl: is a FIFO")) << loadError(d / "a.obj");
  ASSERT_EQ(::mkfifo((d / "m.obj").c_str(), 0600), 0);
  writeBytes(d / "s.json", "{\"camera\": {\"position\": [0, 0, 3]},\n\"meshes\": [{\"file\": \"m.obj\"}]}");
  EXPECT_TRUE(has(loadError(d / "s.json"), "s.json:2: mesh file: ")) << loadError(d / "s.json");
}

// Size caps, checked from the file's size before reading (sparse files: no disk is used).
TEST(Limits, FileSizeCaps) {
  TempDir d;
  auto sparse = [&](const std::string& name, uint64_t size) {
    writeBytes(d / name, "");
    fs::resize_file(d / name, size);
  };
  sparse("big.json", (uint64_t(64) << 20) + 1);
  EXPECT_TRUE(has(loadError(d / "big.json"), "scene file is 67108865 bytes; the limit is 67108864 bytes"))
      << loadError(d / "big.json");
  sparse("big.obj", (uint64_t(1) << 30) + 1);
  EXPECT_TRUE(has(loadError(d / "big.obj"), "OBJ file is 1073741825 bytes; the limit is 1073741824 bytes"))
      << loadError(d / "big.obj");
  sparse("e.mtl", (uint64_t(16) << 20) + 1);
  writeBytes(d / "a.obj", triangleObj());
  EXPECT_TRUE(has(loadError(d / "a.obj"), "MTL material library is 16777217 bytes; the limit is 16777216 bytes"))
      << loadError(d / "a.obj");
}

TEST(Limits, PolygonVertexCap) {
  TempDir d;
  auto polygon = [](int n) {
    std::ostringstream s;
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * i / n;
      s << "v " << std::cos(a) << " " << std::sin(a) << " 0\n";
    }
    s << "f";
    for (int i = 1; i <= n; ++i) s << " " << i;
    s << "\n";
    return s.str();
  };
  writeBytes(d / "ok.obj", polygon(64));
  EXPECT_EQ(loadError(d / "ok.obj"), "");
  writeBytes(d / "big.obj", polygon(65));
  EXPECT_TRUE(has(loadError(d / "big.obj"), "big.obj:66: face has more than 64 vertices (the limit)")) << loadError(d / "big.obj");
}

}  // namespace
}  // namespace sph::test::hostile
