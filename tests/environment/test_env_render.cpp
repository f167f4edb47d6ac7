// Environment lights at the render level: the furnace per environment kind (constant drawn by
// the sphere methods' sets, from generator or path-sampler points; image maps of both mappings),
// unbiasedness of map importance sampling against brute-force uniform BSDF sampling (block
// z-test), the illuminance and scale keys, the JSON errors, the D(N) line of the environment's
// sets, and the bundled sky maps (reproduced from tests/environment/sky.h).
//
// Statistics: as tests/physics (furnace: z of the image mean from the pixel spread; blocks: 4 x 4
// block means with their variances from the variance images, the pixels being independent), at
// the Šidák-corrected level of each test's comparisons with family-wise alpha 0.01.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "image/image.h"
#include "tests/support/support.h"
#include "tests/environment/sky.h"
#include "tests/physics/physics_util.h"

namespace sph::test::environment {
namespace {

using sph::test::physics::allFinite;
using sph::test::physics::normalTwoSided;
using sph::test::physics::settings;
using sph::test::physics::sidak;
using render::RenderOutput;
using render::RenderSettings;

constexpr double kAlphaFamily = 0.01;

std::string sceneDir() { return std::string(SPH_SOURCE_DIR) + "/scenes/env-sky/"; }

// Mean of the image and its standard error from the spread of the pixel values.
double pixelMean(const RenderOutput& r, int c, double* se) {
  const size_t n = r.image.rgb.size() / 3;
  double s = 0, s2 = 0;
  for (size_t i = 0; i < n; ++i) s += r.image.rgb[3 * i + c], s2 += double(r.image.rgb[3 * i + c]) * r.image.rgb[3 * i + c];
  const double m = s / n;
  *se = std::sqrt(std::max(0.0, (s2 - n * m * m) / (n - 1)) / n);
  return m;
}

// A white sphere that fills the image, in the environment `light` (a JSON object).
std::string furnace(const std::string& light) {
  return R"({"image": {"width": 16, "height": 16},
 "camera": {"position": [0, 0, -4], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov": 20},
 "materials": {"m": {"diffuse": [1, 1, 1]}},
 "spheres": [{"center": [0, 0, 0], "radius": 1, "material": "m"}],
 "lights": [)" + light + "]}";
}

std::string writeMap(const std::string& name, const image::Image& img) {
  const std::string p = sph::test::physics::writeTempScene(name, "");
  image::writeExr(p, img, {});
  return p;
}

image::Image flat(int w, int h, float v) {
  image::Image img;
  img.width = w, img.height = h;
  img.rgb.assign(img.values(), v);
  return img;
}

struct Furnace {
  std::string name, light;
  double mu;
};

// Every pixel of a white sphere in a uniform environment of radiance L is L, whatever the
// environment's kind and whoever draws its directions.
TEST(EnvironmentFurnace, EveryKindAndDirectionSourceGivesTheEnvironmentsRadiance) {
  const std::string ea = writeMap("flat-ea.exr", flat(8, 8, 0.75f)), ll = writeMap("flat-ll.exr", flat(16, 8, 0.75f));
  const std::vector<Furnace> cases = {
      {"constant", R"({"type": "environment", "radiance": [0.75, 0.75, 0.75]})", 0.75},
      {"equal-area", R"({"type": "environment", "image": ")" + ea + R"(", "mapping": "equal-area"})", 0.75},
      {"latlong", R"({"type": "environment", "image": ")" + ll +
                      R"(", "mapping": "latlong", "to_world": [[0, 1, 0], [0, 0, 1], [1, 0, 0]]})", 0.75},
      {"mitsuba-latlong", R"({"type": "environment", "image": ")" + ll + R"(", "mapping": "mitsuba-latlong"})", 0.75},
      {"scaled", R"({"type": "environment", "image": ")" + ea + R"(", "mapping": "equal-area", "scale": 2})", 1.5},
  };
  struct Source {
    std::string sampler, rng;
    render::DiffusePoints points;
  };
  const std::vector<Source> sources = {{"quad-sep", "sobol-owen", render::DiffusePoints::Generator},
                                       {"tri-sep", "pcg32", render::DiffusePoints::Generator},
                                       {"uniform", "pcg32", render::DiffusePoints::Generator},  // stream mode
                                       {"combined-sep", "pcg32", render::DiffusePoints::PathSampler}};
  const double zCrit = normalTwoSided(sidak(kAlphaFamily, double(cases.size() * sources.size() * 2)));
  for (const Furnace& f : cases) {
    auto scene = render::loadScene(sph::test::physics::writeTempScene(f.name + ".json", furnace(f.light)));
    for (const Source& src : sources)
      for (const char* integ : {"mis", "bsdf"}) {
        RenderSettings st = settings(16, 16, 16, 5, integ);
        st.sampler = src.sampler, st.rng = src.rng, st.diffusePoints = src.points;
        const RenderOutput out = render::render(*scene, st);
        ASSERT_TRUE(allFinite(out));
        double se;
        const double m = pixelMean(out, 1, &se);
        EXPECT_NEAR(m, f.mu, zCrit * se + 1e-5 * f.mu) << f.name << " " << src.sampler << "/" << src.rng << " " << integ;
      }
  }
}

// pbrt-v4's illuminance: a constant L is scaled to E / (pi lum(L)), a map to E over its upward
// illuminance; the white sphere's top then shows the same radiance E / pi for both.
TEST(EnvironmentFurnace, IlluminanceScalesToTheRequestedValue) {
  const std::string ea = writeMap("flat.exr", flat(16, 16, 3.0f));
  for (const std::string& light : {std::string(R"({"type": "environment", "radiance": [2, 2, 2], "illuminance": 5})"),
                                   R"({"type": "environment", "image": ")" + ea +
                                       R"(", "mapping": "equal-area", "illuminance": 5})"}) {
    auto scene = render::loadScene(sph::test::physics::writeTempScene("e.json", furnace(light)));
    const RenderOutput out = render::render(*scene, settings(16, 16, 16, 3, "bsdf"));
    double se;
    // The map's upward illuminance uses texel-centre cosines: within 2% of pi L at 16 x 16.
    EXPECT_NEAR(pixelMean(out, 0, &se), 5 / M_PI, 0.02 * 5 / M_PI) << light;
  }
}

// Importance sampling of the sky map (next-event estimation with MIS) against directions drawn
// only uniformly over the hemisphere (--integrator=bsdf --sampler=uniform), block by block.
TEST(EnvironmentUnbiased, MapSamplingAgreesWithUniformBruteForceSlow) {
  const int w = 16;
  const double zCrit = normalTwoSided(sidak(kAlphaFamily, 2 * 16 * 3));
  for (const char* file : {"env-sky-equal-area.json", "env-sky-latlong.json"}) {
    auto scene = render::loadScene(sceneDir() + file);
    RenderSettings a = settings(w, w, 256, 21, "mis");
    a.sampler = "cosine", a.rng = "pcg32";
    RenderSettings b = settings(w, w, 4096, 22, "bsdf");
    b.sampler = "uniform", b.rng = "pcg32";
    const RenderOutput ra = render::render(*scene, a), rb = render::render(*scene, b);
    ASSERT_TRUE(allFinite(ra));
    ASSERT_TRUE(allFinite(rb));
    const sph::test::physics::BlockResult br = sph::test::physics::compareBlocks(sph::test::physics::toRef(ra), sph::test::physics::toRef(rb), 4, 1e-5);
    EXPECT_LT(br.maxAbsZ, zCrit) << file << ": " << br.describe();
    std::printf("%s: MIS with map sampling vs uniform brute force: %s\n", file, br.describe().c_str());
  }
}

// The same comparison at a smaller cost (runs in the default suite): whole-image means.
TEST(EnvironmentUnbiased, MapSamplingMeanAgreesWithUniformBruteForce) {
  const double zCrit = normalTwoSided(sidak(kAlphaFamily, 2 * 3));
  for (const char* file : {"env-sky-equal-area.json", "env-sky-latlong.json"}) {
    auto scene = render::loadScene(sceneDir() + file);
    RenderSettings a = settings(8, 8, 64, 31, "mis");
    a.sampler = "cosine", a.rng = "pcg32";
    RenderSettings b = settings(8, 8, 1024, 32, "bsdf");
    b.sampler = "uniform", b.rng = "pcg32";
    const RenderOutput ra = render::render(*scene, a), rb = render::render(*scene, b);
    for (int c = 0; c < 3; ++c) {
      double sa, sb;
      const double ma = pixelMean(ra, c, &sa), mb = pixelMean(rb, c, &sb);
      // Pixels differ in expectation: the standard errors come from the variance images.
      double va = 0, vb = 0;
      for (size_t i = c; i < ra.variance.rgb.size(); i += 3) va += ra.variance.rgb[i], vb += rb.variance.rgb[i];
      const double n = double(ra.variance.rgb.size() / 3);
      const double se = std::sqrt(va / (n * n) + vb / (n * n));
      EXPECT_NEAR(ma, mb, zCrit * se) << file << " channel " << c;
    }
  }
}

std::string loadError(const std::string& json) {
  try {
    render::loadScene(sph::test::physics::writeTempScene("bad.json", json));
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "(loaded)";
}

TEST(EnvironmentScene, BadKeysAreErrorsNamingFileLineAndParameter) {
  const std::string ea = writeMap("ok.exr", flat(4, 4, 1));
  struct Case {
    std::string light, expect;
  };
  const std::vector<Case> cases = {
      {R"({"type": "environment"})", "either 'radiance' or 'image'"},
      {R"({"type": "environment", "radiance": 1, "image": ")" + ea + R"("})", "either 'radiance' or 'image'"},
      {R"({"type": "environment", "image": ")" + ea + R"("})", "needs 'mapping'"},
      {R"({"type": "environment", "image": ")" + ea + R"(", "mapping": "cube"})", "unknown environment mapping 'cube'"},
      {R"({"type": "environment", "image": "missing.exr", "mapping": "latlong"})", "missing.exr"},
      {R"({"type": "environment", "image": ")" + ea + R"(", "mapping": "latlong", "to_world": [[2, 0, 0], [0, 1, 0], [0, 0, 1]]})",
       "must be a rotation"},
      {R"({"type": "environment", "radiance": 1, "mapping": "latlong"})", "applies to an image environment only"},
      {R"({"type": "environment", "radiance": 0, "illuminance": 2})", "non-zero luminance"},
      {R"({"type": "environment", "radiance": 1, "blur": 2})", "unknown environment light parameter 'blur'"},
  };
  for (const Case& c : cases) {
    const std::string e = loadError(furnace(c.light));
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.light << "\n-> " << e;
    EXPECT_NE(e.find("bad.json:"), std::string::npos) << e;
  }
  // A map whose texels cannot be radiance.
  image::Image neg = flat(4, 4, 1);
  neg.rgb[5] = -2;
  const std::string e = loadError(furnace(R"({"type": "environment", "image": ")" + writeMap("neg.exr", neg) +
                                          R"(", "mapping": "equal-area"})"));
  EXPECT_NE(e.find("negative or not finite"), std::string::npos) << e;
}

// The render's D(N) lines name the environment's sphere sets where NEE draws from them.
TEST(EnvironmentCli, DiscrepancyLineReportsTheEnvironmentsSphereSets) {
  const auto d = sph::test::support::tempDir("sph-env-");
  const std::string furnaceEnv = std::string(SPH_SOURCE_DIR) + "/scenes/furnace/furnace-env.json";
  const std::string cmd = std::string(SPH_RENDER_EXE) + " " + furnaceEnv + " --spp 4 --width 8 --height 8 --sampler=quad-sep -o " +
                          (d / "o.exr").string() + " 2>&1";
  sph::test::support::CommandResult r = sph::test::support::runCommand(cmd);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("hemisphere:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(", sphere (environment): "), std::string::npos) << r.out;
  r = sph::test::support::runCommand(cmd + " --integrator=bsdf");
  EXPECT_EQ(r.out.find("(environment)"), std::string::npos) << r.out;  // no NEE, no environment sets
  r = sph::test::support::runCommand(std::string(SPH_RENDER_EXE) + " " + sceneDir() + "env-sky-latlong.json --spp 4 --width 8 --height 8 -o " +
                       (d / "p.exr").string() + " 2>&1");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(r.out.find("(environment)"), std::string::npos) << r.out;  // an image map samples itself
}

// The bundled maps are sky.h's skies at texel centres; SPH_WRITE_ENV_MAPS=1 rewrites them.
TEST(EnvironmentScene, BundledSkyMapsAreTheAnalyticSky) {
  struct Map {
    const char* file;
    render::EnvMapping mapping;
    int w, h;
    V3 (*radiance)(V3);
  };
  for (const Map& m : {Map{"sky-equal-area.exr", render::EnvMapping::EqualArea, 32, 32, skyRadiance},
                       Map{"sky-latlong.exr", render::EnvMapping::LatLong, 64, 32, skyRadiance},
                       Map{"soft-sky-equal-area.exr", render::EnvMapping::EqualArea, 64, 64, softSkyRadiance},
                       Map{"soft-sky-latlong.exr", render::EnvMapping::MitsubaLatLong, 128, 64, softSkyRadiance}}) {
    const image::Image want = skyMap(m.mapping, m.w, m.h, m.radiance);
    const std::string path = sceneDir() + m.file;
    if (const char* w = std::getenv("SPH_WRITE_ENV_MAPS"); w && std::string(w) == "1") image::writeExr(path, want, {});
    const image::Image got = image::readExr(path);
    ASSERT_EQ(got.width, m.w);
    ASSERT_EQ(got.height, m.h);
    EXPECT_EQ(got.rgb, want.rgb) << path;
  }
}

}  // namespace
}  // namespace sph::test::environment
