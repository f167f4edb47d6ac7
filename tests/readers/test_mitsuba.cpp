// Mitsuba 3 reader: parameters (<default>, -D, $name), transforms in Mitsuba's order, the camera's
// fov axes, includes and references, the plugin mappings and their refusals, hostile documents,
// and images: scenes/mitsuba/spheres.xml against its JSON twin, the field's Cornell box.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "image/image.h"
#include "renderer/rays.h"
#include "renderer/readers/mitsuba.h"
#include "renderer/render.h"
#include "renderer/scene.h"
#include "tools/imgcheck/imgcheck.h"

namespace sph::test::readers {
using namespace sph::render;
using sph::render::render;  // the function, not the namespace
namespace {

namespace fs = std::filesystem;

struct Dir {
  fs::path p;
  Dir() {
    p = fs::temp_directory_path() / ("sph_mitsuba_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(p);
    fs::create_directories(p);
  }
  ~Dir() { fs::remove_all(p); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(p / name, std::ios::binary) << text;
    return (p / name).string();
  }
};

const char* kCamera = R"(
  <sensor type="perspective">
    <float name="fov" value="40"/>
    <transform name="to_world"><lookat origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="32"/><integer name="height" value="16"/><rfilter type="box"/></film>
  </sensor>)";

// prefix + number (appends: GCC 12 warns falsely, -Wrestrict, on "text" + std::string temporaries).
std::string numbered(const char* prefix, int i) {
  std::string s(prefix);
  return s.append(std::to_string(i));
}

std::string scene(const std::string& body) { return std::string("<scene version=\"3.0.0\">") + kCamera + body + "</scene>"; }
const char* kQuad = "<shape type=\"rectangle\"><bsdf type=\"twosided\"><bsdf type=\"diffuse\"/></bsdf></shape>";

std::shared_ptr<Scene> read(const std::string& path, const SceneParameters& params = {}) {
  return sph::render::readers::readMitsubaScene(path, params);
}

std::string errorOf(const std::string& path, const SceneParameters& params = {}) {
  try {
    read(path, params);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(Mitsuba, DefaultsParametersAndLongestNameFirst) {
  Dir d;
  const std::string f = d.write("s.xml", scene(std::string(R"(
    <default name="sp" value="7"/><default name="spp" value="3"/>
    <integrator type="path"><integer name="max_depth" value="$sp"/></integrator>
    <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler>)") + kQuad));
  // The sampler belongs inside the sensor: at the top level it is refused.
  EXPECT_NE(errorOf(f).find("at the top level"), std::string::npos) << errorOf(f);
  const std::string g = d.write("t.xml", std::string(R"(<scene version="3.0.0">
    <default name="sp" value="7"/><default name="spp" value="3"/>
    <integrator type="path"><integer name="max_depth" value="$sp"/></integrator>
    <sensor type="perspective"><float name="fov" value="40"/>
      <sampler type="independent"><integer name="sample_count" value="$spp"/></sampler></sensor>)") + kQuad + "</scene>");
  auto s = read(g);
  EXPECT_EQ(s->fileSettings.spp, 3);       // $spp, not $sp followed by "p"
  EXPECT_EQ(s->fileSettings.maxDepth, 6);  // Mitsuba max_depth 7 = 6 scattering events
  s = read(g, {{"spp", "11"}, {"sp", "2"}});  // -D wins over <default>
  EXPECT_EQ(s->fileSettings.spp, 11);
  EXPECT_EQ(s->fileSettings.maxDepth, 1);  // max_depth 2: direct lighting
  EXPECT_EQ(s->width, 768);         // no film: hdrfilm's default size
  EXPECT_EQ(s->height, 576);
}

TEST(Mitsuba, UndefinedParameterNamesFileAndLine) {
  Dir d;
  const std::string f = d.write("s.xml", "<scene version=\"3.0.0\">\n\n<integrator type=\"path\">\n<integer name=\"max_depth\" value=\"$depth\"/></integrator></scene>");
  const std::string e = errorOf(f);
  EXPECT_NE(e.find("s.xml:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("undefined parameter '$depth'"), std::string::npos) << e;
}

TEST(Mitsuba, TransformsComposeInDocumentOrder) {
  Dir d;
  // rotate -90 about x (the rectangle faces +y), then scale 2, then translate: (1,1,0) -> (2,-1,-2).
  const std::string f = d.write("s.xml", scene(R"(<shape type="rectangle"><transform name="to_world">
      <rotate x="1" angle="-90"/><scale value="2"/><translate y="-1"/></transform></shape>)"));
  auto s = read(f);
  ASSERT_EQ(s->meshes.size(), 1u);
  const Mesh& m = s->meshes[0];
  ASSERT_EQ(m.positions.size(), 4u);
  const V3 want[4] = {{-2, -1, 2}, {2, -1, 2}, {2, -1, -2}, {-2, -1, -2}};
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR((&m.positions[i].x)[k], (&want[i].x)[k], 1e-6) << i;
  const V3 n = cross(m.positions[m.indices[1]] - m.positions[m.indices[0]], m.positions[m.indices[2]] - m.positions[m.indices[0]]);
  EXPECT_GT(n.y, 0);  // the transformed normal +y
  // A mirroring transform keeps a rectangle's normal the transformed one (inverse transpose).
  const std::string g = d.write("t.xml", scene(R"(<shape type="rectangle"><transform name="to_world"><scale x="-1"/></transform></shape>)"));
  s = read(g);
  const Mesh& r = s->meshes[0];
  EXPECT_GT(cross(r.positions[r.indices[1]] - r.positions[r.indices[0]], r.positions[r.indices[2]] - r.positions[r.indices[0]]).z, 0);
}

TEST(Mitsuba, CameraFovAxesAndLookAt) {
  Dir d;
  auto fovY = [&](const std::string& axis, int w, int h) {
    const std::string f = d.write("s.xml", std::string("<scene version=\"3.0.0\"><sensor type=\"perspective\"><float name=\"fov\" value=\"40\"/>"
                                                       "<string name=\"fov_axis\" value=\"") + axis + "\"/><film type=\"hdrfilm\"><integer name=\"width\" value=\"" +
                                           std::to_string(w) + "\"/><integer name=\"height\" value=\"" + std::to_string(h) + "\"/></film></sensor>" + kQuad + "</scene>");
    return double(read(f)->camera.fovDeg);
  };
  const double t = std::tan(20.0 * kPi / 180);
  auto deg = [](double tanHalf) { return 2 * std::atan(tanHalf) * 180 / kPi; };
  EXPECT_NEAR(fovY("x", 200, 100), deg(t / 2), 1e-4);
  EXPECT_NEAR(fovY("y", 200, 100), 40, 1e-4);
  EXPECT_NEAR(fovY("smaller", 200, 100), 40, 1e-4);        // the smaller axis is y
  EXPECT_NEAR(fovY("larger", 200, 100), deg(t / 2), 1e-4);  // the larger is x
  EXPECT_NEAR(fovY("diagonal", 200, 100), deg(t / std::sqrt(5.0)), 1e-4);
  EXPECT_NE(errorOf(d.write("b.xml", scene(kQuad).replace(scene(kQuad).find("\"40\"/>"), 6, "\"40\"/><string name=\"fov_axis\" value=\"z\"/>"))).find("fov_axis"),
            std::string::npos);
  auto s = read(d.write("c.xml", scene(kQuad)));
  EXPECT_NEAR(s->camera.position.z, 5, 1e-6);
  EXPECT_NEAR(s->camera.lookAt.z, 4, 1e-6);
  EXPECT_NEAR(s->camera.up.y, 1, 1e-6);
  // Scale in the camera's transform is refused, as in Mitsuba.
  const std::string e = errorOf(d.write("e.xml", std::string("<scene version=\"3.0.0\"><sensor type=\"perspective\"><transform name=\"to_world\"><scale value=\"2\"/></transform></sensor>") + kQuad + "</scene>"));
  EXPECT_NE(e.find("scale factors"), std::string::npos) << e;
}

TEST(Mitsuba, IncludesReferencesAliasesAndTheirErrors) {
  Dir d;
  d.write("m.xml", "<scene version=\"3.0.0\"><bsdf type=\"diffuse\" id=\"red\"><rgb name=\"reflectance\" value=\"0.5, 0, 0\"/></bsdf></scene>");
  auto s = read(d.write("s.xml", scene(R"(<include filename="m.xml"/><alias id="red" as="crimson"/>
      <shape type="cube"><ref id="crimson"/></shape><shape type="disk"><ref id="red"/></shape>)")));
  ASSERT_EQ(s->meshes.size(), 1u);
  ASSERT_EQ(s->disks.size(), 1u);
  EXPECT_EQ(s->meshes[0].materials[0], s->disks[0].material);  // one material for both
  EXPECT_FLOAT_EQ(s->materials[s->meshes[0].materials[0]].paramsOf<Lambert>().reflectance.value.x, 0.5f);
  EXPECT_NEAR(s->disks[0].area, kPi, 1e-6);  // the exact unit disk
  EXPECT_NE(errorOf(d.write("u.xml", scene("<shape type=\"cube\"><ref id=\"nope\"/></shape>"))).find("unknown object id 'nope'"), std::string::npos);
  const std::string dup = errorOf(d.write("v.xml", scene("<bsdf type=\"diffuse\" id=\"a\"/>\n<bsdf type=\"diffuse\" id=\"a\"/>") ));
  EXPECT_NE(dup.find("duplicate id 'a'"), std::string::npos) << dup;
  EXPECT_NE(errorOf(d.write("w.xml", scene("<include filename=\"missing.xml\"/>"))).find("not found"), std::string::npos);
  d.write("a.xml", "<scene version=\"3.0.0\"><include filename=\"b.xml\"/></scene>");
  d.write("b.xml", "<scene version=\"3.0.0\"><include filename=\"a.xml\"/></scene>");
  const std::string cyc = errorOf((d.p / "a.xml").string());
  EXPECT_NE(cyc.find("include cycle: a.xml -> b.xml -> a.xml"), std::string::npos) << cyc;
}

TEST(Mitsuba, PluginMappings) {
  Dir d;
  auto s = read(d.write("s.xml", scene(R"(
    <shape type="sphere"><float name="radius" value="2"/><bsdf type="dielectric"><string name="int_ior" value="water"/><float name="ext_ior" value="1.1"/></bsdf></shape>
    <shape type="cube"><bsdf type="conductor"><rgb name="specular_reflectance" value="0.9"/></bsdf></shape>
    <shape type="cube"><bsdf type="roughconductor"><string name="distribution" value="ggx"/><float name="alpha" value="0.3"/></bsdf>
      <emitter type="area"><rgb name="radiance" value="2, 3, 4"/></emitter></shape>
    <emitter type="point"><point name="position" value="1 2 3"/><spectrum name="intensity" value="5"/></emitter>
    <emitter type="constant"><rgb name="radiance" value="0.25"/></emitter>)")));
  ASSERT_EQ(s->spheres.size(), 1u);
  EXPECT_FLOAT_EQ(s->spheres[0].radius, 2);
  const Material& glass = s->materials[s->spheres[0].material];
  EXPECT_NE(glass.lobes & kSpecularT, 0u);
  EXPECT_NEAR(glass.paramsOf<SmoothDielectric>().ior.value, 1.3330 / 1.1, 1e-6);
  EXPECT_FLOAT_EQ(s->materials[s->meshes[0].materials[0]].paramsOf<Mirror>().reflectance.value.y, 0.9f);
  const Material& rough = s->materials[s->meshes[1].materials[0]];
  EXPECT_FLOAT_EQ(rough.paramsOf<Ggx>().alpha.value, 0.3f);
  EXPECT_FLOAT_EQ(rough.paramsOf<Ggx>().reflectance.value.x, 1);
  EXPECT_FLOAT_EQ(rough.emission.z, 4);
  ASSERT_EQ(s->pointLights.size(), 1u);
  EXPECT_FLOAT_EQ(s->pointLights[0].position.z, 3);
  EXPECT_FLOAT_EQ(s->pointLights[0].intensity.x, 5);
  EXPECT_TRUE(s->hasEnv);
  EXPECT_FLOAT_EQ(s->envRadiance.y, 0.25f);
  EXPECT_EQ(s->fileSettings.maxDepth, 1024);  // no integrator: Mitsuba's path tracer of unbounded depth
  // Complex indices: the conductor lobes; a rough dielectric: its lobe, alpha as given.
  s = read(d.write("t.xml", scene(R"(
    <shape type="cube"><bsdf type="conductor"><rgb name="eta" value="0.2, 0.9, 1.1"/><rgb name="k" value="3.9, 2.4, 2.2"/></bsdf></shape>
    <shape type="cube"><bsdf type="roughconductor"><string name="distribution" value="ggx"/><float name="alpha" value="0.25"/>
      <rgb name="eta" value="0.2"/><rgb name="k" value="3"/></bsdf></shape>
    <shape type="cube"><bsdf type="roughdielectric"><string name="distribution" value="ggx"/><float name="alpha" value="0.3"/></bsdf></shape>)")));
  ASSERT_EQ(s->meshes.size(), 3u);
  const Material& smooth = s->materials[s->meshes[0].materials[0]];
  EXPECT_NE(smooth.lobeSet & (1u << BsdfLobes::indexOf<Conductor>()), 0u);
  EXPECT_FLOAT_EQ(smooth.paramsOf<Conductor>().k.value.x, 3.9f);
  const Material& roughC = s->materials[s->meshes[1].materials[0]];
  EXPECT_NE(roughC.lobeSet & (1u << BsdfLobes::indexOf<RoughConductor>()), 0u);
  EXPECT_FLOAT_EQ(roughC.paramsOf<RoughConductor>().distribution({}).ax, 0.25f);
  const Material& roughD = s->materials[s->meshes[2].materials[0]];
  EXPECT_NE(roughD.lobeSet & (1u << BsdfLobes::indexOf<RoughDielectric>()), 0u);
  EXPECT_NEAR(roughD.paramsOf<RoughDielectric>().ior.value, 1.5046 / 1.000277, 1e-5);
  // Beckmann (Mitsuba's default distribution): the Beckmann lobes, alpha as given; material
  // "none" is the Beckmann conductor of eta 1e-4, k 1.
  s = read(d.write("b.xml", scene(R"(
    <shape type="cube"><bsdf type="roughconductor"><float name="alpha_u" value="0.2"/><float name="alpha_v" value="0.4"/>
      <string name="material" value="Au"/></bsdf></shape>
    <shape type="cube"><bsdf type="roughconductor"/></shape>
    <shape type="cube"><bsdf type="roughdielectric"><float name="alpha" value="0.3"/></bsdf></shape>)")));
  ASSERT_EQ(s->meshes.size(), 3u);
  const Material& bc = s->materials[s->meshes[0].materials[0]];
  EXPECT_EQ(bc.lobeSet, 1u << BsdfLobes::indexOf<RoughConductorBeckmann>());
  EXPECT_FLOAT_EQ(bc.paramsOf<RoughConductorBeckmann>().beckmann({}).ax, 0.2f);
  EXPECT_FLOAT_EQ(bc.paramsOf<RoughConductorBeckmann>().beckmann({}).ay, 0.4f);
  const Material& bn = s->materials[s->meshes[1].materials[0]];
  EXPECT_EQ(bn.lobeSet, 1u << BsdfLobes::indexOf<RoughConductorBeckmann>());
  EXPECT_FLOAT_EQ(bn.paramsOf<RoughConductorBeckmann>().beckmann({}).ax, 0.1f);  // Mitsuba's default alpha
  EXPECT_NEAR(frComplex(0.5f, bn.paramsOf<RoughConductorBeckmann>().eta.value, bn.paramsOf<RoughConductorBeckmann>().k.value).x, 1.0f, 2e-4f);
  const Material& bd = s->materials[s->meshes[2].materials[0]];
  EXPECT_EQ(bd.lobeSet, 1u << BsdfLobes::indexOf<RoughDielectricBeckmann>());
  EXPECT_FLOAT_EQ(bd.paramsOf<RoughDielectricBeckmann>().beckmann({}).ax, 0.3f);
}

// plastic, thindielectric, tints, named and anisotropic conductors; spot (Mitsuba's falloff),
// directional and envmap emitters.
TEST(Mitsuba, MaterialsAndEmittersBeyondPbrt) {
  Dir d;
  {
    image::Image env;
    env.width = 4, env.height = 3, env.rgb.assign(4 * 3 * 3, 0.5f);  // Mitsuba needs 2 x 3 texels
    image::writeExr((d.p / "sky.exr").string(), env, {});
  }
  auto s = read(d.write("s.xml", scene(R"(
    <shape type="cube"><bsdf type="plastic"><rgb name="diffuse_reflectance" value="0.2, 0.3, 0.4"/>
      <float name="int_ior" value="1.6"/><boolean name="nonlinear" value="true"/></bsdf></shape>
    <shape type="cube"><bsdf type="thindielectric"><rgb name="specular_transmittance" value="0.5"/></bsdf></shape>
    <shape type="cube"><bsdf type="dielectric"><rgb name="specular_reflectance" value="0.7"/></bsdf></shape>
    <shape type="cube"><bsdf type="conductor"><string name="material" value="Au"/><rgb name="specular_reflectance" value="0.8"/></bsdf></shape>
    <shape type="cube"><bsdf type="roughconductor"><string name="distribution" value="ggx"/><float name="alpha_u" value="0.1"/>
      <float name="alpha_v" value="0.4"/><string name="material" value="Cu"/></bsdf></shape>
    <emitter type="spot"><transform name="to_world"><lookat origin="0, 4, 0" target="0, 0, 0" up="0, 0, 1"/></transform>
      <float name="cutoff_angle" value="30"/><rgb name="intensity" value="7"/></emitter>
    <emitter type="directional"><vector name="direction" value="0, -2, 0"/><rgb name="irradiance" value="3"/></emitter>
    <emitter type="envmap"><string name="filename" value="sky.exr"/><float name="scale" value="2"/></emitter>)")));
  ASSERT_EQ(s->meshes.size(), 5u);
  const Material& pl = s->materials[s->meshes[0].materials[0]];
  EXPECT_EQ(pl.lobeSet, kLobeBit<PlasticSpecular> | kLobeBit<PlasticDiffuse>);
  EXPECT_FLOAT_EQ(pl.paramsOf<PlasticDiffuse>().diffuse.value.z, 0.4f);
  EXPECT_NEAR(pl.paramsOf<PlasticDiffuse>().ior.value, 1.6 / 1.000277, 1e-6);
  EXPECT_EQ(pl.paramsOf<PlasticDiffuse>().nonlinear.value, 1.0f);
  const Material& thin = s->materials[s->meshes[1].materials[0]];
  EXPECT_EQ(thin.lobeSet, kLobeBit<ThinDielectric>);
  EXPECT_NEAR(thin.paramsOf<ThinDielectric>().ior.value, 1.5046 / 1.000277, 1e-6);
  EXPECT_FLOAT_EQ(thin.paramsOf<ThinDielectric>().transmittance.value.x, 0.5f);
  EXPECT_FLOAT_EQ(s->materials[s->meshes[2].materials[0]].paramsOf<SmoothDielectric>().reflectionTint.value.y, 0.7f);
  const Material& au = s->materials[s->meshes[3].materials[0]];
  EXPECT_EQ(au.lobeSet, kLobeBit<Conductor>);
  EXPECT_FLOAT_EQ(au.paramsOf<Conductor>().eta.value.x, 0.1837f);  // the renderer's gold (renderer/spectra.h)
  EXPECT_FLOAT_EQ(au.paramsOf<Conductor>().tint.value.x, 0.8f);
  const TrowbridgeReitz cu = s->materials[s->meshes[4].materials[0]].paramsOf<RoughConductor>().distribution({});
  EXPECT_FLOAT_EQ(cu.ax, 0.1f);
  EXPECT_FLOAT_EQ(cu.ay, 0.4f);
  ASSERT_EQ(s->spotLights.size(), 1u);
  const SpotLight& sl = s->spotLights[0];
  EXPECT_EQ(sl.kind, SpotFalloff::LinearAngle);
  EXPECT_NEAR(sl.axis.y, -1, 1e-6);
  EXPECT_FLOAT_EQ(sl.position.y, 4);
  // beam_width 3/4 of the cutoff: full inside 22.5 degrees, linear in the angle to 0 at 30.
  auto at = [&](double deg) { return sl.falloff({float(std::sin(deg * kPi / 180)), -float(std::cos(deg * kPi / 180)), 0}); };
  EXPECT_EQ(at(20), 1.0f);
  EXPECT_NEAR(at(26.25), 0.5, 1e-4);
  EXPECT_NEAR(at(28.125), 0.25, 1e-4);
  EXPECT_EQ(at(31), 0.0f);
  ASSERT_EQ(s->distantLights.size(), 1u);
  EXPECT_FLOAT_EQ(s->distantLights[0].toLight.y, 1);
  EXPECT_FLOAT_EQ(s->distantLights[0].radiance.x, 3);
  ASSERT_TRUE(s->envMap != nullptr);
  EXPECT_EQ(s->envMap->mapping(), EnvMapping::MitsubaLatLong);
  EXPECT_FLOAT_EQ(s->envRadiance.x, 2);
  EXPECT_FALSE(s->warnings.empty());  // the anisotropic conductor's tangent frame
}

// An envmap of a uniform image (0.5, scale 2, rotated) lights a scene as a constant emitter of
// radiance 1 does: the same image within noise (imgcheck: alpha 0.01 per pixel, 99% of pixels).
TEST(Mitsuba, UniformEnvmapMatchesConstant) {
  Dir d;
  {
    image::Image env;
    env.width = 16, env.height = 8, env.rgb.assign(16 * 8 * 3, 0.5f);
    image::writeExr((d.p / "grey.exr").string(), env, {});
  }
  const std::string body = R"(<shape type="sphere"><float name="radius" value="0.8"/><bsdf type="twosided"><bsdf type="diffuse"/></bsdf></shape>
    <shape type="rectangle"><transform name="to_world"><scale value="3"/><rotate x="1" angle="-90"/><translate y="-0.8"/></transform>
      <bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="0.7"/></bsdf></bsdf></shape>)";
  auto env = loadScene(d.write("e.xml", scene(body + R"(<emitter type="envmap"><string name="filename" value="grey.exr"/>
    <float name="scale" value="2"/><transform name="to_world"><rotate y="1" angle="40"/></transform></emitter>)")));
  auto constant = loadScene(d.write("c.xml", scene(body + R"(<emitter type="constant"><rgb name="radiance" value="1"/></emitter>)")));
  ASSERT_TRUE(env->envMap != nullptr);
  RenderSettings st;
  st.spp = 64, st.maxDepth = 3, st.seed = 1;
  const RenderOutput a = render(*env, st);
  st.seed = 2;
  const RenderOutput b = render(*constant, st);
  const imgcheck::Result r = imgcheck::compare(a.image, b.image, b.variance, &a.variance, imgcheck::Options{});
  EXPECT_TRUE(r.ok) << "pass fraction " << r.passFraction() << ", max |z| " << r.maxAbsZ;
}

// Mitsuba's spot emits I times its falloff integrated over the sphere:
// 2 pi I (1 - (sin c - sin b) / (c - b)) for beam b < cutoff c, 2 pi I (1 - cos c) when equal.
TEST(Mitsuba, SpotPowerIsItsFalloffIntegral) {
  for (auto [cutoff, beam] : {std::pair{30.0, 22.5}, std::pair{60.0, 10.0}, std::pair{25.0, 25.0}}) {
    const SpotLight l = makeMitsubaSpotLight({0, 0, 0}, {0, 0, 1}, V3(1.0f), float(cutoff), float(beam));
    double sum = 0;
    constexpr int kSteps = 200000;
    for (int i = 0; i < kSteps; ++i) {  // midpoint rule over cos(theta)
      const double z = -1 + (i + 0.5) * 2.0 / kSteps;
      sum += l.falloff({float(std::sqrt(1 - z * z)), 0, float(z)});
    }
    EXPECT_NEAR(l.power(), 2 * kPi * sum * 2.0 / kSteps, 2e-4 * l.power()) << cutoff << " / " << beam;
  }
}

// Sampled spectra reduce to RGB as Mitsuba's RGB modes do: the equal-energy spectrum E is
// Mitsuba 3's disk: the unit disk at z = 0 under to_world, exact; its normal the transformed +z
// (inverse transpose), reversed by flip_normals and not by a mirror; Mitsuba's (u, v) = (r,
// phi / 2 pi) at a hit.
TEST(Mitsuba, DiskIsExactWithItsNormalAndParameters) {
  Dir d;
  auto s = read(d.write("s.xml", scene(R"(
    <shape type="disk"><transform name="to_world"><scale x="2" y="1"/><translate z="1"/></transform></shape>
    <shape type="disk"><boolean name="flip_normals" value="true"/><transform name="to_world"><translate z="-3"/></transform></shape>
    <shape type="disk"><transform name="to_world"><scale z="-1"/><translate z="-5"/></transform></shape>)")));
  ASSERT_EQ(s->disks.size(), 3u);
  s->build();
  EXPECT_NEAR(s->disks[0].area, 2 * kPi, 1e-5);
  EXPECT_EQ(s->disks[0].n.z, 1.0f);
  EXPECT_EQ(s->disks[1].n.z, -1.0f);
  EXPECT_EQ(s->disks[2].n.z, -1.0f);  // the transformed normal of a mirror in z: not turned back
  const RayQuery<kAllEffects> rays(*s);
  Hit h;
  // World (1, 0.5) is object (0.5, 0.5): r = sqrt(1/2), phi = 45 degrees.
  ASSERT_TRUE(rays.intersect({1, 0.5f, 4}, {0, 0, -1}, h));
  ASSERT_EQ(h.disk, &s->disks[0]);
  EXPECT_EQ(h.p.z, 1.0f);
  EXPECT_NEAR(h.uv.u, std::sqrt(0.5), 1e-6);
  EXPECT_NEAR(h.uv.v, 1 - 0.125, 1e-6);  // Mitsuba's v = phi / 2 pi, read from the top row
  EXPECT_FALSE(rays.intersect({1.9f, 0.5f, 4}, {0, 0, -1}, h));  // object r = 1.07
  const std::string e = errorOf(d.write("e.xml", scene(R"(<shape type="disk"><transform name="to_world"><scale y="0"/></transform></shape>)")));
  EXPECT_NE(e.find("disk: the transform is singular"), std::string::npos) << e;
}

// XYZ = (1, 1, 1) per unit value, linear sRGB (1.2049, 0.9483, 0.9088) (IEC 61966-2-1 matrix);
// reflectances are clamped to 1, emitters' spectra only at 0. Tolerance: the CIE fit's error.
TEST(Mitsuba, SampledSpectraReduceAsMitsubaDoes) {
  Dir d;
  d.write("e.spd", "# equal energy\n360 10\n830 10\n");
  auto s = read(d.write("s.xml", scene(R"(
    <shape type="cube"><bsdf type="diffuse"><spectrum name="reflectance" value="360:0.5, 830:0.5"/></bsdf></shape>
    <shape type="disk"><bsdf type="diffuse"><spectrum name="reflectance" value="360:2, 830:2"/></bsdf>
      <emitter type="area"><spectrum name="radiance" filename="e.spd"/></emitter></shape>)")));
  const V3 r = s->materials[s->meshes[0].materials[0]].paramsOf<Lambert>().reflectance.value;
  EXPECT_NEAR(r.x, 0.5 * 1.2049, 5e-3);
  EXPECT_NEAR(r.y, 0.5 * 0.9483, 5e-3);
  EXPECT_NEAR(r.z, 0.5 * 0.9088, 5e-3);
  const Material& lit = s->materials[s->disks[0].material];
  EXPECT_FLOAT_EQ(lit.paramsOf<Lambert>().reflectance.value.x, 1.0f);  // 2 * 1.2049 clamped
  EXPECT_NEAR(lit.emission.x, 10 * 1.2049, 0.05);                      // not clamped
  EXPECT_NEAR(lit.emission.y, 10 * 0.9483, 0.05);
}

TEST(Mitsuba, RefusalsNameFileLineAndPlugin) {
  Dir d;
  struct Case {
    const char* body;
    const char* needle;
  } cases[] = {
      {"\n<shape type=\"cube\"><bsdf type=\"principled\"/></shape>", ":2: <bsdf type=\"principled\">: unsupported bsdf"},
      {"\n<shape type=\"cube\"><bsdf type=\"roughconductor\"><string name=\"distribution\" value=\"phong\"/></bsdf></shape>", "distribution 'phong' (valid: beckmann, ggx)"},
      {"\n<shape type=\"cube\"><bsdf type=\"diffuse\"><texture type=\"bitmap\" name=\"reflectance\"/></bsdf></shape>", "<texture type=\"bitmap\">: needs a 'filename'"},
      {"\n<emitter type=\"area\"/>", ":2: <emitter type=\"area\">: an area emitter belongs inside a <shape>"},
      {"\n<emitter type=\"projector\"/>", ":2: <emitter type=\"projector\">: unsupported emitter"},
      {"\n<emitter type=\"spot\"><float name=\"cutoff_angle\" value=\"10\"/><float name=\"beam_width\" value=\"20\"/></emitter>", "must not exceed 'cutoff_angle'"},
      {"\n<emitter type=\"envmap\"/>", "needs a 'filename'"},
      {"\n<shape type=\"cube\"><bsdf type=\"conductor\"><string name=\"material\" value=\"Cr\"/></bsdf></shape>", "conductor 'Cr' has no data in the renderer"},
      {"\n<shape type=\"cube\"><bsdf type=\"conductor\"><string name=\"material\" value=\"Xy\"/></bsdf></shape>", "unknown conductor material 'Xy'"},
      {"\n<shape type=\"cube\"><float name=\"radius\" value=\"1\"/></shape>", ":2: unreferenced property 'radius'"},
      {"\n<shape type=\"cube\"><bsdf type=\"diffuse\"><spectrum name=\"reflectance\" value=\"700:0.1, 400:0.5\"/></bsdf></shape>", "wavelengths must increase"},
      {"\n<shape type=\"sphere\"><transform name=\"to_world\"><scale x=\"2\"/></transform></shape>", "scale uniformly"},
      {"\n<shape type=\"cube\"><bogus/></shape>", ":2: unexpected tag <bogus>"},
      {"\n<integrator type=\"path\"><integer name=\"max_depth\" value=\"0\"/></integrator>", "black image"},
  };
  for (const Case& c : cases) {
    const std::string e = errorOf(d.write("s.xml", std::string("<scene version=\"3.0.0\">") + c.body + kCamera + kQuad + "</scene>"));
    EXPECT_NE(e.find(c.needle), std::string::npos) << c.body << "\n -> " << e;
  }
  EXPECT_NE(errorOf(d.write("v.xml", "<scene><shape type=\"cube\"/></scene>")).find("missing version"), std::string::npos);
}

TEST(Mitsuba, HostileDocumentsFailBounded) {
  Dir d;
  // 10^5 nested elements: pugixml parses them iteratively; the reader refuses past its depth limit.
  std::string deep = "<scene version=\"3.0.0\">";
  for (int i = 0; i < 100000; ++i) deep += "<shape type=\"obj\">";
  for (int i = 0; i < 100000; ++i) deep += "</shape>";
  deep += "</scene>";
  EXPECT_NE(errorOf(d.write("deep.xml", deep)).find("nested deeper than 64"), std::string::npos);
  // Parameters that double at every level: bounded by the attribute-size limit, not memory.
  std::string laugh = "<scene version=\"3.0.0\"><default name=\"a0\" value=\"xxxxxxxxxxxxxxxx\"/>";
  for (int i = 1; i < 40; ++i)
    laugh.append(numbered("<default name=\"a", i)).append(numbered("\" value=\"$a", i - 1)).append(numbered("$a", i - 1)).append("\"/>");
  laugh += "<integrator type=\"path\"><string name=\"x\" value=\"$a39\"/></integrator></scene>";
  EXPECT_NE(errorOf(d.write("laugh.xml", laugh)).find("grows beyond"), std::string::npos);
  // A diamond of includes (each file includes the next twice: 2^12 reads) is bounded by the
  // include count; a chain deeper than 15 by the include depth.
  for (int i = 0; i < 12; ++i) {
    const std::string next = numbered("i", i + 1).append(".xml");
    std::string text = "<scene version=\"3.0.0\">";
    for (int k = 0; k < 2; ++k) text.append("<include filename=\"").append(next).append("\"/>");
    d.write(numbered("i", i).append(".xml"), text.append("</scene>"));
  }
  d.write("i12.xml", "<scene version=\"3.0.0\"/>");
  const std::string e = errorOf((d.p / "i0.xml").string());
  EXPECT_NE(e.find("more than 1024 included files"), std::string::npos) << e;
  for (int i = 0; i < 20; ++i)
    d.write(numbered("c", i).append(".xml"), std::string("<scene version=\"3.0.0\"><include filename=\"").append(numbered("c", i + 1)).append(".xml\"/></scene>"));
  d.write("c20.xml", "<scene version=\"3.0.0\"/>");
  const std::string chain = errorOf((d.p / "c0.xml").string());
  EXPECT_NE(chain.find("deeper than 15"), std::string::npos) << chain;
  EXPECT_NE(errorOf(d.write("bad.xml", "<scene version=\"3.0.0\"><shape type=\"cube\"></scene>")).find("bad.xml:1: XML:"), std::string::npos);
}

// spheres.xml and its JSON twin are the same scene: per-pixel z-test of two renders of
// independent seeds, each pixel's both variances (alpha 0.01 per pixel, 99% of pixels must pass).
TEST(Mitsuba, SpheresSceneMatchesItsJsonTwin) {
  const std::string dir = std::string(SPH_SOURCE_DIR) + "/scenes/mitsuba/";
  auto xml = loadScene(dir + "spheres.xml", {{"spp", "64"}});
  auto json = loadScene(dir + "spheres.json");
  const SceneFileSettings h = sceneFileSettings(*xml);
  ASSERT_EQ(h.spp, 64);
  ASSERT_EQ(h.maxDepth, 5);
  RenderSettings st;
  st.spp = *h.spp, st.maxDepth = *h.maxDepth, st.width = 80, st.height = 60;
  st.seed = 1;
  const RenderOutput a = render(*xml, st);
  st.seed = 2;
  const RenderOutput b = render(*json, st);
  imgcheck::Options opt;
  const imgcheck::Result r = imgcheck::compare(a.image, b.image, b.variance, &a.variance, opt);
  EXPECT_TRUE(r.ok) << "pass fraction " << r.passFraction() << ", max |z| " << r.maxAbsZ;
}

TEST(Mitsuba, FieldCornellBoxReads) {
  const std::string f = std::string(SPH_SOURCE_DIR) + "/../shared/scenes/field/bitterli/cornell-box/mitsuba/scene_v3.xml";
  if (!fs::exists(f)) GTEST_SKIP() << "field scene not present: " << f;
  auto s = read(f, {{"resx", "64"}, {"resy", "48"}});
  EXPECT_EQ(s->width, 64);
  EXPECT_EQ(s->height, 48);
  EXPECT_EQ(s->fileSettings.spp, 64);
  EXPECT_EQ(s->fileSettings.maxDepth, 64);  // max_depth 65
  EXPECT_EQ(s->meshes.size(), 8u);   // five walls, two boxes, the light
  EXPECT_NEAR(s->camera.position.z, 6.8, 1e-5);
  EXPECT_NEAR(s->camera.position.y, 1, 1e-5);
  EXPECT_LT(s->camera.lookAt.z, s->camera.position.z);  // looks along -z
  // fov 19.5 on x at 64x48: the vertical one is narrower.
  EXPECT_NEAR(s->camera.fovDeg, 2 * std::atan(std::tan(19.5 / 2 * kPi / 180) * 48 / 64) * 180 / kPi, 1e-4);
}

}  // namespace
}  // namespace sph::test::readers
