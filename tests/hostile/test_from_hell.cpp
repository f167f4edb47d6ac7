// Inputs from hell: generated files no scene author writes — nesting at every depth, huge counts,
// very long names, byte-order marks, UTF-16, NUL bytes, control characters, truncations. Each
// either loads or fails with a short, printable message; none crashes or hangs. The slow tests
// check that the loaders' memory grows linearly with the input.
#include <algorithm>
#include <random>

#include "renderer/path_tracer.h"
#include "tests/hostile/hostile.h"

namespace sph::test::hostile {
namespace {

using namespace std::string_literals;

// Messages carry no raw control bytes and stay short, whatever the input held.
void expectCleanMessage(const std::string& e) {
  EXPECT_LT(e.size(), 600u) << e.substr(0, 600);
  for (unsigned char c : e) ASSERT_TRUE(c >= 0x20 || c == '\n') << "control byte " << int(c) << " in: " << e.substr(0, 300);
}

TEST(FromHell, EveryNestingDepthUpToTwiceTheCap) {
  TempDir d;
  for (int depth = 1; depth <= 128; ++depth) {
    for (const char* open : {"[", "{\"a\":"}) {
      std::string s = "{\"camera\": {\"position\": [0, 0, 3]}, \"comment\": ";
      for (int i = 0; i < depth; ++i) s += open;
      s += "0";
      for (int i = 0; i < depth; ++i) s += open[0] == '[' ? "]" : "}";
      s += "}";
      writeBytes(d / "s.json", s);
      const std::string e = loadError(d / "s.json");
      if (depth + 1 <= 64)
        EXPECT_TRUE(e.empty() || has(e, "no geometry")) << depth << ": " << e;
      else
        EXPECT_TRUE(has(e, "nested deeper than 64 levels")) << depth << ": " << e;
    }
  }
}

TEST(FromHell, UnbalancedAndTruncatedNesting) {
  TempDir d;
  for (const std::string& s : {std::string(100000, '['), std::string(100000, ']'), std::string(100000, '{'),
                               "{\"a\":" + std::string(50, '[') + "\"\\", std::string("{\"a\":\"") + std::string(100000, '\\')}) {
    writeBytes(d / "s.json", s);
    const std::string e = loadError(d / "s.json");
    EXPECT_FALSE(e.empty());
    expectCleanMessage(e);
  }
}

TEST(FromHell, ByteOrderMarksAndEncodings) {
  TempDir d;
  // UTF-8 BOM: dropped, the file loads, lines count as without it.
  writeBytes(d / "bom.json", "\xef\xbb\xbf" + sceneJson());
  EXPECT_EQ(loadError(d / "bom.json"), "");
  writeBytes(d / "bom2.json", "\xef\xbb\xbf{\n\"camera\": {\"fov\": \"x\", \"position\": [0, 0, 1]}}");
  EXPECT_TRUE(has(loadError(d / "bom2.json"), "bom2.json:2: 'camera/fov': expected a number")) << loadError(d / "bom2.json");
  writeBytes(d / "bom.obj", "\xef\xbb\xbfv -1 -1 0\nv 1 -1 0\nv 1 1 0\nf 1 2 3\n");
  EXPECT_EQ(loadError(d / "bom.obj"), "");
  // UTF-16 (either byte order, with BOM) and UTF-16 without BOM (NUL bytes): refused by name.
  auto utf16 = [](const std::string& s, bool le) {
    std::string out = le ? "\xff\xfe" : "\xfe\xff";
    for (char c : s) out += le ? std::string{c, '\0'} : std::string{'\0', c};
    return out;
  };
  writeBytes(d / "le.json", utf16(sceneJson(), true));
  EXPECT_TRUE(has(loadError(d / "le.json"), "is UTF-16 or UTF-32 text; save it as UTF-8")) << loadError(d / "le.json");
  writeBytes(d / "be.obj", utf16("v 0 0 0\n", false));
  EXPECT_TRUE(has(loadError(d / "be.obj"), "is UTF-16 or UTF-32 text")) << loadError(d / "be.obj");
  writeBytes(d / "nobom.json", utf16(sceneJson(), true).substr(2));
  EXPECT_TRUE(has(loadError(d / "nobom.json"), "nobom.json:1: NUL byte: not a text file")) << loadError(d / "nobom.json");
  // One NUL inside an OBJ: tinyobjloader would end the line there, the validator would not.
  writeBytes(d / "nul.obj", "v -1 -1 0\nv 1 -1 0\nv 1 1\0 0\nf 1 2 3\n"s);
  EXPECT_TRUE(has(loadError(d / "nul.obj"), "nul.obj:3: NUL byte")) << loadError(d / "nul.obj");
  writeBytes(d / "e.mtl", "newmtl m\nKd 0.5\0 0 0\n"s);
  writeBytes(d / "a.obj", triangleObj());
  EXPECT_TRUE(has(loadError(d / "a.obj"), "e.mtl:2: NUL byte")) << loadError(d / "a.obj");
}

TEST(FromHell, LongNamesAreShortenedInMessages) {
  TempDir d;
  const std::string longName(1 << 20, 'n');
  writeBytes(d / "s.json", sceneJson(",\n\"spheres\": [{\"center\": [0,0,0], \"radius\": 1, \"material\": \"" + longName + "\"}]"));
  std::string e = loadError(d / "s.json");
  EXPECT_TRUE(has(e, "unknown material 'nnnn")) << e.substr(0, 300);
  expectCleanMessage(e);
  writeBytes(d / "k.json", "{\"" + longName + "\": 1}");
  e = loadError(d / "k.json");
  EXPECT_TRUE(has(e, "unknown scene parameter")) << e.substr(0, 300);
  expectCleanMessage(e);
  // An unknown OBJ keyword of 1 MB with control bytes: a short, printable warning.
  writeBytes(d / "w.obj", longName + "\x01\x1b[31m 1\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nf 1 2 3\n");
  auto scene = render::loadScene((d / "w.obj").string());
  ASSERT_EQ(render::sceneWarnings(*scene).size(), 1u);
  expectCleanMessage(render::sceneWarnings(*scene)[0]);
  // A 1 MB material name in MTL and usemtl: loads (names are data, not messages).
  writeBytes(d / "e.mtl", "newmtl " + longName + "\nKd 0.5 0.5 0.5\n");
  writeBytes(d / "a.obj", "mtllib e.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nusemtl " + longName + "\nf 1 2 3\n");
  EXPECT_EQ(loadError(d / "a.obj"), "");
}

TEST(FromHell, HugeCountsOfWarningsAreCapped) {
  TempDir d;
  std::string obj = "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nf 1 2 3\n";
  for (int i = 0; i < 100000; ++i) obj += "unknown" + std::to_string(i) + " 1\n";
  writeBytes(d / "a.obj", obj);
  auto scene = render::loadScene((d / "a.obj").string());
  const auto w = render::sceneWarnings(*scene);
  ASSERT_EQ(w.size(), 21u);
  EXPECT_TRUE(has(w.back(), "a.obj: 99980 more warning(s) not shown")) << w.back();
  std::string mtl = "newmtl m\nKd 0.5 0.5 0.5\n";
  for (int i = 0; i < 100000; ++i) mtl += "Pr 0.5\n";
  writeBytes(d / "e.mtl", mtl);
  writeBytes(d / "b.obj", triangleObj());
  scene = render::loadScene((d / "b.obj").string());
  EXPECT_EQ(render::sceneWarnings(*scene).size(), 21u);
}

TEST(FromHell, HugeCountsOfGeometryLoad) {
  TempDir d;
  // 200 000 triangles in one OBJ, 20 000 inline triangles in JSON, 10 000 spheres.
  std::string obj;
  for (int i = 0; i < 200000; ++i) obj += "v " + std::to_string(i % 1000) + " " + std::to_string(i / 1000) + " 0\n";
  for (int i = 1; i + 1001 <= 200000; i += 7) obj += "f " + std::to_string(i) + " " + std::to_string(i + 1) + " " + std::to_string(i + 1001) + "\n";
  writeBytes(d / "big.obj", obj);
  EXPECT_EQ(loadError(d / "big.obj"), "");
  std::ostringstream vs, ts, ss;
  for (int i = 0; i < 20000; ++i) {
    vs << (i ? "," : "") << "[" << i << ",0,0],[" << i << ",1,0],[" << i << ",0,1]";
    ts << (i ? "," : "") << "[" << 3 * i << "," << 3 * i + 1 << "," << 3 * i + 2 << "]";
  }
  for (int i = 0; i < 10000; ++i) ss << (i ? "," : "") << "{\"center\": [" << i << ",5,0], \"radius\": 0.4, \"material\": \"w\"}";
  const std::string v = "[" + vs.str(), t = "[" + ts.str(), sp = "[" + ss.str();
  writeBytes(d / "s.json", "{\"camera\": {\"position\": [0, 0, 3]}, \"materials\": {\"w\": {\"diffuse\": 0.5}},\n"
                           "\"meshes\": [{\"material\": \"w\", \"vertices\": " + v + "], \"triangles\": " + t + "]}],\n"
                           "\"spheres\": " + sp + "]}");
  EXPECT_EQ(loadError(d / "s.json"), "");
}

// Random bytes, random printable text and random mutations of a valid scene: an error or a scene,
// never a crash (fixed seed).
TEST(FromHell, RandomBytesAndMutations) {
  TempDir d;
  std::mt19937 rng(12345);
  const std::string base = sceneJson();
  const std::string objBase = "mtllib e.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nvn 0 0 1\nusemtl m\nf 1//1 2//1 3//1\n";
  writeBytes(d / "e.mtl", "newmtl m\nKd 0.5 0.5 0.5\n");
  for (int i = 0; i < 300; ++i) {
    std::string s = i < 100 ? base : objBase;
    if (i % 3 == 0) {  // random bytes
      s.assign(size_t(rng() % 2000), '\0');
      for (char& c : s) c = char(rng());
    } else {
      for (int k = 0; k < 1 + int(rng() % 8); ++k) {
        const size_t at = rng() % s.size();
        const char pool[] = "[]{}\",:0123456789.-eE \r\n\t\\/#vfnu";
        if (rng() % 2) s[at] = pool[rng() % (sizeof pool - 1)];
        else s.erase(at, 1 + rng() % 4);
        if (s.empty()) s.push_back('x');
      }
    }
    const fs::path p = d / (i < 100 ? "r.json" : "r.obj");
    writeBytes(p, s);
    expectCleanMessage(loadError(p));
  }
}

// Memory grows linearly with the input: four times the input needs at most six times the extra
// peak memory of the loader (a quadratic loader would need sixteen). Measured on `render --list`
// in a child process (peak resident set size), the largest of three runs: the kernel's reclaim
// can page a run's memory out before its peak is reached, which lowers a single figure.
long listRssKb(const fs::path& scene) {
  long most = 0;
  for (int run = 0; run < 3; ++run) {
    const ToolRun r = runArgs({SPH_RENDER_EXE, "--list", scene.string()});
    EXPECT_EQ(r.status, 0) << r.out.substr(0, 500);
    most = std::max(most, r.maxRssKb);
  }
  return most;
}

TEST(FromHellSlow, LoaderMemoryIsLinearInInputSize) {
  TempDir d;
  writeBytes(d / "tiny.json", sceneJson());
  const long base = listRssKb(d / "tiny.json");
  // JSON: a flat array (the old line map kept one path string per element) and deep-ish objects.
  auto json = [&](int n) {
    std::string s = ",\n\"comment\": [";
    for (int i = 0; i < n; ++i) s += i ? ",{\"k\":[1,2]}" : "{\"k\":[1,2]}";
    return sceneJson(s + "]");
  };
  writeBytes(d / "j1.json", json(100000));
  writeBytes(d / "j4.json", json(400000));
  const long j1 = listRssKb(d / "j1.json") - base, j4 = listRssKb(d / "j4.json") - base;
  EXPECT_GT(j1, 0);
  EXPECT_LT(double(j4), 6.0 * double(j1)) << "JSON: " << j1 << " KB extra for 1x, " << j4 << " KB for 4x";
  auto obj = [&](int n) {
    std::string s;
    for (int i = 0; i < n; ++i) s += "v " + std::to_string(i % 1000) + " " + std::to_string(i / 1000) + " 0\n";
    for (int i = 1; i + 1001 <= n; i += 2) s += "f " + std::to_string(i) + " " + std::to_string(i + 1) + " " + std::to_string(i + 1001) + "\n";
    return s;
  };
  writeBytes(d / "o1.obj", obj(100000));
  writeBytes(d / "o4.obj", obj(400000));
  const long o1 = listRssKb(d / "o1.obj") - base, o4 = listRssKb(d / "o4.obj") - base;
  EXPECT_GT(o1, 0);
  EXPECT_LT(double(o4), 6.0 * double(o1)) << "OBJ: " << o1 << " KB extra for 1x, " << o4 << " KB for 4x";
}

// Emissive spheres too small for the float arithmetic of shadow rays: a sphere of radius 1e-10 at
// height 1 with Le = 1e12 (both within the loader's ranges) gave 1705 of 3072 NaN samples (its
// pdf near 1e20 overflowed the float MIS weight) and, where finite, twice its light (a shadow ray
// cannot tell its near side from its far side). Such an emitter is refused, naming it; the
// smallest one accepted renders finite samples and the light of a larger sphere of equal power.
std::string emitterScene(const char* radius, const char* emission) {
  // The camera under the emitter, looking down at the plane it lights (it never sees the emitter).
  return std::string("{\"camera\":{\"position\":[0,0,0.5],\"look_at\":[0,0,0],\"up\":[0,1,0],\"fov\":90},") +
         "\"image\":{\"width\":32,\"height\":32},\"materials\":{\"w\":{\"diffuse\":0.5},\"e\":{\"emission\":" +
         emission + "}},\"meshes\":[{\"material\":\"w\",\"vertices\":[[-2,-2,0],[2,-2,0],[2,2,0],[-2,2,0]]," +
         "\"triangles\":[[0,1,2],[0,2,3]]}],\"spheres\":[{\"center\":[0,0,1],\"radius\":" + radius +
         ",\"material\":\"e\"}]}\n";
}

TEST(FromHell, EmitterBelowTheFloatResolutionIsRefused) {
  TempDir d;
  writeBytes(d / "tiny.json", emitterScene("1e-10", "1e12"));
  const std::string e = loadError(d / "tiny.json");
  EXPECT_TRUE(has(e, "sphere 0 (centre 0 0 1) emits with radius 1e-10, below 2^-12 of the scene's scale 2")) << e;
  const ToolRun r = render((d / "tiny.json").string() + " --spp 1 -o " + (d / "o.exr").string());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_FALSE(fs::exists(d / "o.exr"));
}

TEST(FromHell, SmallestAcceptedEmitterRendersItsLight) {
  TempDir d;
  // Scene scale 2: the limit is 2 / 4096 = 4.9e-4. Radius 1e-3 with Le 1e12 and radius 1e-2 with
  // Le 1e10 emit the same power; with the same seed they draw the same points (in the sphere's own
  // coordinates), so their images differ only by the O(r / d) of the emitter's extent.
  writeBytes(d / "small.json", emitterScene("1e-3", "1e12"));
  writeBytes(d / "larger.json", emitterScene("1e-2", "1e10"));
  render::RenderSettings st;
  st.spp = 3;
  const auto small = render::render(*render::loadScene((d / "small.json").string()), st);
  const auto larger = render::render(*render::loadScene((d / "larger.json").string()), st);
  EXPECT_EQ(small.stats.nonFinite, 0u);
  EXPECT_EQ(larger.stats.nonFinite, 0u);
  double num = 0, den = 0;
  for (size_t i = 0; i < small.image.rgb.size(); ++i) {
    const double a = small.image.rgb[i], b = larger.image.rgb[i];
    num += (a - b) * (a - b), den += b * b;
  }
  ASSERT_GT(den, 0);
  EXPECT_LT(std::sqrt(num / den), 0.05) << "relative RMS difference of two emitters of equal power";
}

// The power heuristic of a pdf whose square overflows float (an emitter's solid-angle pdf above
// 1.8e19): the limit, not inf / inf; below that, bit for bit the float form (the images of before).
TEST(FromHell, PowerHeuristicOfHugePdfs) {
  EXPECT_EQ(render::powerHeuristic(1e20f, 1.0f), 1.0f);
  EXPECT_LT(render::powerHeuristic(1.0f, 1e20f), 1e-30f);
  EXPECT_FLOAT_EQ(render::powerHeuristic(3e19f, 3e19f), 0.5f);
  for (float a : {1e-3f, 0.3f, 1.0f, 7.5f, 1e6f, 1e19f}) {
    const float a2 = a * a, b2 = 0.7f * 0.7f;
    EXPECT_EQ(render::powerHeuristic(a, 0.7f), a2 / (a2 + b2)) << a;
  }
}

}  // namespace
}  // namespace sph::test::hostile
