// Rendering: determinism, furnace values for every paper method, auto vs all effects, ray offsets
// at 1e-3 and 1e5 scale, non-finite samples, estimator agreement, EXR round trip.
// Statistical checks use fixed seeds and a 5-sigma bound (two-sided p < 6e-7 per check).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "tests/renderer/test_support.h"
#include "renderer/scene.h"
#include "renderer/vecmath.h"
#include "samplers/registry.h"

namespace sph::test::renderer {
using namespace sph::render;
using sph::render::render;  // the function, not the namespace
namespace {

constexpr double kSigmas = 5.0;

TEST(Determinism, BitIdenticalForAnyThreadCount) {
  auto s = loadScene(scenePath("cornell-box/cornell-box.json"));
  for (const char* sampler : {"cosine", "quad-sep"}) {
    for (const char* rng : {"mt19937", "halton"}) {
      RenderSettings st = tiny(40, 24, 5);  // partial tiles, spp not a multiple of the slots
      st.sampler = sampler, st.rng = rng, st.seed = 7;
      st.threads = 1;
      const RenderOutput a = render(*s, st);
      st.threads = 2;
      const RenderOutput b = render(*s, st);
      st.threads = 3;
      const RenderOutput c = render(*s, st);
      EXPECT_EQ(a.image.rgb, b.image.rgb) << sampler << "/" << rng;
      EXPECT_EQ(a.image.rgb, c.image.rgb) << sampler << "/" << rng;
      EXPECT_EQ(a.variance.rgb, c.variance.rgb);
      EXPECT_EQ(a.stats.rays, c.stats.rays);
    }
  }
}

TEST(Determinism, SeedChangesImage) {
  auto s = loadScene(scenePath("cornell-box/cornell-box.json"));
  RenderSettings st = tiny(16, 16, 2);
  const RenderOutput a = render(*s, st);
  st.seed = 1;
  const RenderOutput b = render(*s, st);
  EXPECT_NE(a.image.rgb, b.image.rgb);
}

TEST(Determinism, ExrRoundTripIsExactAndCarriesMetadata) {
  const auto d = tempDir();
  auto s = loadScene(scenePath("cornell-box/cornell-box.json"));
  const RenderOutput r = render(*s, tiny(16, 16, 2));
  writeExr((d / "a.exr").string(), r.image, r.metadata);
  std::map<std::string, std::string> md;
  const Image back = readExr((d / "a.exr").string(), &md);
  EXPECT_EQ(back.rgb, r.image.rgb);
  for (const char* k : {"sampler", "rng", "spp", "seed", "maxDepth", "integrator", "effects", "renderSeconds",
                        "sceneHash", "partial"})
    EXPECT_EQ(md[k], r.metadata.at(k)) << k;
  EXPECT_EQ(md["partial"], "false");
}

TEST(Determinism, DebugPixelReproducesTheSample) {
  auto s = loadScene(scenePath("glass-sphere/glass-sphere.json"));
  RenderSettings st = tiny(16, 16, 3);
  st.sampler = "tri-sep";
  const RenderOutput full = render(*s, st);
  st.debugX = 9, st.debugY = 7;
  const RenderOutput one = render(*s, st);
  const size_t p = 7 * 16 + 9;
  for (int c = 0; c < 3; ++c) EXPECT_EQ(one.image.rgb[3 * p + c], full.image.rgb[3 * p + c]);
  EXPECT_NE(one.debugTrace.find("pixel (9, 7) sample 2:"), std::string::npos) << one.debugTrace;
}

// Stream mode (a pseudo-random generator with a one-slot method: each diffuse bounce takes the
// next point of the pixel's stream) and set mode: replaying sample s alone gives the same path,
// and so the same radiance, as sample s of the traced pixel.
TEST(Determinism, DebugSampleReplaysTheSameRadiance) {
  auto s = loadScene(scenePath("cornell-box/cornell-box.json"));
  auto radiance = [](const std::string& trace, int sample) {
    const std::string head = "sample " + std::to_string(sample) + ":";
    const size_t at = trace.find(head);
    EXPECT_NE(at, std::string::npos) << head;
    const size_t l = trace.find("=> L = (", at);
    EXPECT_NE(l, std::string::npos);
    return trace.substr(l, trace.find('\n', l) - l);
  };
  for (const char* sampler : {"cosine", "quad-sep"}) {
    RenderSettings st = tiny(16, 16, 12);
    st.sampler = sampler, st.rng = "mt19937";
    st.debugX = 5, st.debugY = 11;
    const std::string all = render(*s, st).debugTrace;
    EXPECT_EQ(all.find("method sample (stream") != std::string::npos, std::string(sampler) == "cosine") << sampler;
    for (int k : {0, 7, 11}) {
      st.debugSample = k;
      const std::string one = render(*s, st).debugTrace;
      EXPECT_EQ(radiance(one, k), radiance(all, k)) << sampler << " sample " << k;
    }
    st.debugSample = -1;
  }
}

// Albedo-1 sphere in a radiance-1 environment: every estimator has mean 1, for each paper method
// (hemisphere domain) and for a lossless reflect+transmit sphere (sphere domain).
TEST(Furnace, EnvironmentValueForEveryPaperMethod) {
  for (const char* scene : {"furnace/furnace-env.json", "furnace/furnace-translucent.json"}) {
    auto s = loadScene(scenePath(scene));
    for (const std::string& method : sph::paperMethodNames()) {
      for (const char* integ : {"bsdf", "mis"}) {
        RenderSettings st = tiny(16, 16, 8);
        st.sampler = method, st.integrator = parseIntegrator(integ), st.maxDepth = 64, st.rng = "pcg32";
        const Mean m = imageMean(render(*s, st));
        // Paths still bouncing at depth 64 are cut: negligible (< 1e-6) for these spheres.
        EXPECT_NEAR(m.value, 1.0, kSigmas * m.sigma + 1e-5) << scene << " " << method << " " << integ;
      }
    }
  }
}

TEST(Furnace, InsideEmissiveSphereMatchesGeometricSeries) {
  auto s = loadScene(scenePath("furnace/furnace-inside.json"));
  for (int depth : {0, 1, 3, 8}) {
    RenderSettings st = tiny(8, 8, 16);
    st.maxDepth = depth;
    const Mean m = imageMean(render(*s, st));
    const double expected = 1.0 - std::pow(0.5, depth + 1);  // Le (1 - a^(D+1)) / (1 - a), a = Le = 0.5
    EXPECT_NEAR(m.value, expected, kSigmas * m.sigma + 1e-6) << "max depth " << depth;
  }
}

std::vector<std::string> bundledScenes() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(std::string(SPH_SOURCE_DIR) + "/scenes"))
    if (e.path().extension() == ".json") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

// The specialised integrator draws the same random numbers as the general one and skips only
// code that is dead for the scene, so the images are bit-identical (which implies statistical
// agreement); checked for both estimators on every bundled scene.
TEST(EffectsAutoVsAll, BitIdenticalOnEveryBundledScene) {
  const auto scenes = bundledScenes();
  ASSERT_GE(scenes.size(), 12u);
  for (const std::string& path : scenes) {
    auto s = loadScene(path);
    for (const char* integ : {"mis", "bsdf"}) {
      RenderSettings st = tiny(12, 12, 3);
      st.integrator = parseIntegrator(integ);
      st.sampler = "quad-sep";
      st.effects = EffectsMode::Auto;
      const RenderOutput a = render(*s, st);
      st.effects = EffectsMode::All;
      const RenderOutput b = render(*s, st);
      EXPECT_EQ(a.image.rgb, b.image.rgb) << path << " " << integ;
      const Mean ma = imageMean(a), mb = imageMean(b);
      EXPECT_NEAR(ma.value, mb.value, kSigmas * std::hypot(ma.sigma, mb.sigma) + 1e-9) << path;
    }
  }
}

// bsdf (directions only from the sampler) and mis (NEE + MIS) estimate the same image.
TEST(Estimators, BsdfAndMisAgreeOnCornellBox) {
  auto s = loadScene(scenePath("cornell-box/cornell-box.json"));
  RenderSettings st = tiny(16, 16, 64);
  st.seed = 3;
  const Mean mis = imageMean(render(*s, st));
  st.integrator = Integrator::Bsdf;
  const Mean bsdf = imageMean(render(*s, st));
  EXPECT_NEAR(mis.value, bsdf.value, kSigmas * std::hypot(mis.sigma, bsdf.sigma));
  EXPECT_GT(mis.value, 0.05);
}

TEST(RayOffsets, OffsetPointIsOnTheNormalSideAtAllScales) {
  for (float scale : {1e-3f, 1.0f, 1e5f}) {
    for (V3 p : {V3(0.3f, 0.2f, 0.1f), V3(-0.7f, 0.01f, 0.9f), V3(1e-3f, -1e-3f, 0.5f)}) {
      const V3 ps = scale * p;
      for (V3 n : {V3(0, 1, 0), normalize(V3(1, -2, 3)), normalize(V3(-1e-3f, 1, 0))}) {
        const V3 o = offsetRayOrigin(ps, n, scale);
        EXPECT_GT(dot(o - ps, n), 0.0f) << scale;
        EXPECT_LT(length(o - ps), 1e-3f * scale) << scale;  // small relative to the scene
      }
    }
  }
}

// The Cornell box at 1e-3 and 1e5 extent (the latter 1e5 from the origin) renders like the unit
// (mm) box: no acne (darkening) and no leaks (brightening).
TEST(RayOffsets, TinyAndHugeCornellBoxMatchTheUnitBox) {
  RenderSettings st = tiny(24, 24, 16);
  const RenderOutput ref = render(*loadScene(scenePath("cornell-box/cornell-box.json")), st);
  const Mean mr = imageMean(ref);
  for (const char* scene : {"hard/tiny-scale.json", "hard/huge-scale.json"}) {
    const RenderOutput r = render(*loadScene(scenePath(scene)), st);
    const Mean m = imageMean(r);
    EXPECT_NEAR(m.value, mr.value, kSigmas * std::hypot(m.sigma, mr.sigma)) << scene;
    EXPECT_NEAR(m.value, mr.value, 0.02 * mr.value) << scene;
    EXPECT_EQ(r.stats.nonFinite, 0u);
  }
}

// The same comparison at a resolution where a 2% shift is far beyond the noise (5 sigma of the
// difference of the two means is checked to be below 2%, so a 5% darkening of the huge box, as
// once reported, fails both bounds by a wide margin). mis only (bsdf would need 4x the samples
// for the same resolution); pcg32 keeps it fast (~1.5 s).
TEST(RayOffsets, ScaledCornellBoxesMatchTheUnitBoxAtLowNoise) {
  RenderSettings st = tiny(96, 96, 64);
  st.rng = "pcg32";
  st.seed = 5;
  for (const char* integ : {"mis"}) {
    st.integrator = parseIntegrator(integ);
    const Mean mr = imageMean(render(*loadScene(scenePath("cornell-box/cornell-box.json")), st));
    for (const char* scene : {"hard/tiny-scale.json", "hard/huge-scale.json"}) {
      const RenderOutput r = render(*loadScene(scenePath(scene)), st);
      const Mean m = imageMean(r);
      const double sigma = std::hypot(m.sigma, mr.sigma);
      ASSERT_LT(kSigmas * sigma, 0.02 * mr.value) << "test lacks resolution: " << scene << " " << integ;
      EXPECT_NEAR(m.value, mr.value, kSigmas * sigma) << scene << " " << integ;
      EXPECT_NEAR(m.value, mr.value, 0.02 * mr.value) << scene << " " << integ;
      EXPECT_EQ(r.stats.nonFinite, 0u);
    }
  }
}

TEST(RayOffsets, IndexMatchedSphereIsInvisible) {
  RenderSettings st = tiny(16, 16, 32);
  const Mean with = imageMean(render(*loadScene(scenePath("hard/index-matched.json")), st));
  const Mean without = imageMean(render(*loadScene(scenePath("hard/no-sphere.json")), st));
  // Crossing the sphere uses two bounces of the depth budget; at depth 8 the loss is tiny.
  EXPECT_NEAR(with.value, without.value, kSigmas * std::hypot(with.sigma, without.sigma) + 0.01 * without.value);
}

// Two facing plates, one of radiance 3e38 (and albedo 0.9): a path that sees the hot plate twice
// overflows float. Those samples are counted, reported with pixel and sample, and excluded, so the
// image stays finite.
TEST(NonFinite, CountedReportedAndExcluded) {
  const auto d = tempDir();
  writeText(d / "hot.json", R"({
  "camera": {"position": [0, 0.025, 0], "look_at": [0, 0, 1], "up": [0, 1, 0], "fov": 60},
  "materials": {"floor": {"diffuse": 0.9}, "hot": {"diffuse": 0.9, "emission": 1}},
  "meshes": [
    {"material": "floor", "vertices": [[-5,0,-5],[5,0,-5],[5,0,5],[-5,0,5]], "triangles": [[0,1,2,3]]},
    {"material": "hot", "vertices": [[-5,0.05,-5],[5,0.05,-5],[5,0.05,5],[-5,0.05,5]], "triangles": [[0,1,2,3]]}
  ]})");
  auto s = loadScene((d / "hot.json").string());
  // The loader refuses emission that overflows float arithmetic, so the guard is reached by
  // raising it in the loaded scene (the bsdf integrator reads only the material's emission).
  for (Material& m : const_cast<Scene&>(*s).materials)
    if (m.emissive()) m.emission = V3(3e38f);
  RenderSettings st = tiny(8, 8, 4);
  st.integrator = Integrator::Bsdf;
  const RenderOutput r = render(*s, st);
  EXPECT_GT(r.stats.nonFinite, 0u);
  EXPECT_LT(r.stats.nonFinite, 8u * 8 * 4);
  ASSERT_FALSE(r.nonFiniteSamples.empty());
  for (const auto& b : r.nonFiniteSamples) {
    EXPECT_LT(b.x, 8);
    EXPECT_LT(b.y, 8);
    EXPECT_LT(b.sample, 4);
  }
  for (float v : r.image.rgb) EXPECT_TRUE(std::isfinite(v));
  EXPECT_EQ(r.metadata.at("nonFinite"), std::to_string(r.stats.nonFinite));
  // The reported sample reproduces as non-finite.
  st.debugX = r.nonFiniteSamples[0].x, st.debugY = r.nonFiniteSamples[0].y, st.debugSample = r.nonFiniteSamples[0].sample;
  EXPECT_EQ(render(*s, st).stats.nonFinite, 1u);
}

TEST(Settings, UnknownNamesListValidOnes) {
  auto s = loadScene(scenePath("furnace/furnace-env.json"));
  RenderSettings st = tiny(4, 4, 1);
  st.sampler = "quad-sepp";
  try {
    render(*s, st);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("quad-sep"), std::string::npos) << e.what();
  }
  st.sampler = "cosine", st.rng = "mt1993";
  EXPECT_THROW(render(*s, st), std::invalid_argument);
  EXPECT_THROW(parseIntegrator("path"), std::invalid_argument);
  EXPECT_THROW(parseEffectsMode("none"), std::invalid_argument);
  for (Integrator i : {Integrator::Bsdf, Integrator::Mis}) EXPECT_EQ(parseIntegrator(toString(i)), i);
  for (EffectsMode e : {EffectsMode::Auto, EffectsMode::All}) EXPECT_EQ(parseEffectsMode(toString(e)), e);
}


}  // namespace

namespace {

// Per-pixel consistency: two renders with different seeds must differ only by their noise, i.e.
// the rms of z = (a - b) / sqrt(var_a + var_b) over all pixel values is about 1. A sampler with
// several slots whose set index at every bounce were tied to the sample index (one cyclic offset
// per pixel and depth) makes each pixel converge to its value given the offsets instead: rms z
// was 12.5 for cosine on the sphere (2 slots) in the translucent furnace at 1024 spp, 1.7 for
// quad-sep and 2.2 for stratified in the Cornell box. Bound: rms z < 1.3 (~1 expected; over ~3000
// values the rms of a unit variable has a standard error of ~0.02).
double rmsZ(const RenderOutput& a, const RenderOutput& b) {
  double s = 0;
  size_t n = 0;
  for (size_t i = 0; i < a.image.rgb.size(); ++i) {
    const double var = double(a.variance.rgb[i]) + double(b.variance.rgb[i]);
    if (!(var > 0)) continue;
    const double z = (double(a.image.rgb[i]) - double(b.image.rgb[i])) / std::sqrt(var);
    s += z * z, ++n;
  }
  return n ? std::sqrt(s / double(n)) : INFINITY;
}

TEST(Consistency, PixelsConvergeToTheExpectationNotToAStratumAssignment) {
  struct Case {
    const char* scene;
    const char* sampler;
    int maxDepth;
  };
  for (const Case& c : {Case{"furnace/furnace-translucent.json", "cosine", 2},
                        Case{"cornell-box/cornell-box.json", "quad-sep", 8},
                        Case{"cornell-box/cornell-box.json", "stratified", 8}}) {
    auto s = loadScene(scenePath(c.scene));
    RenderSettings st = tiny(24, 24, 1024);
    st.sampler = c.sampler, st.rng = "pcg32", st.maxDepth = c.maxDepth, st.seed = 11;
    const RenderOutput a = render(*s, st);
    st.seed = 65537;
    const RenderOutput b = render(*s, st);
    EXPECT_LT(rmsZ(a, b), 1.3) << c.scene << " " << c.sampler;
  }
}


// Every bundled scene x {bsdf, mis} x three direction sources (stream mode; set mode with a
// quasi-random and with a pseudo-random generator), rendered small, against the image and
// variance hashes and ray counts in image-hashes.txt. A refactoring of the renderer must leave
// every line unchanged; a deliberate change of the images regenerates the file from the printed
// lines. Thread count is irrelevant (see BitIdenticalForAnyThreadCount).
TEST(GoldenImages, EveryBundledSceneMatchesRecordedHashes) {
  const std::string manifest = std::string(SPH_SOURCE_DIR) + "/tests/renderer/image-hashes.txt";
  std::ifstream in(manifest);
  ASSERT_TRUE(in) << manifest;
  std::map<std::string, std::string> expected;  // "scene integrator sampler rng" -> "image variance rays"
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string scene, integ, sampler, rng, img, var, rays;
    ASSERT_TRUE(ls >> scene >> integ >> sampler >> rng >> img >> var >> rays) << manifest << ": " << line;
    expected[scene + " " + integ + " " + sampler + " " + rng] = img + " " + var + " " + rays;
  }
  const std::string root = std::string(SPH_SOURCE_DIR) + "/scenes/";
  const auto scenes = bundledScenes();
  ASSERT_GE(scenes.size(), 12u);
  size_t checked = 0;
  for (const std::string& path : scenes) {
    auto s = loadScene(path);
    const std::string rel = path.substr(root.size());
    for (const char* integ : {"bsdf", "mis"}) {
      for (const auto& [sampler, rng] : {std::pair{"cosine", "mt19937"}, {"tri-sep", "halton"}, {"stratified", "pcg32"}}) {
        RenderSettings st = tiny(20, 12, 5);
        st.integrator = parseIntegrator(integ);
        st.sampler = sampler, st.rng = rng, st.seed = 3;
        const RenderOutput r = render(*s, st);
        char got[96];
        std::snprintf(got, sizeof got, "%016llx %016llx %llu", (unsigned long long)floatHash(r.image.rgb),
                      (unsigned long long)floatHash(r.variance.rgb), (unsigned long long)r.stats.rays);
        const std::string key = rel + " " + integ + " " + sampler + " " + rng;
        const auto it = expected.find(key);
        EXPECT_TRUE(it != expected.end() && it->second == got) << "line: " << key << " " << got;
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, expected.size()) << manifest << " lists scenes that are not bundled";
}

}  // namespace
}  // namespace sph::test::renderer
