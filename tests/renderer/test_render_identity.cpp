// The render's identity (renderIdentity, renderer/render.h), from which the EXR metadata, the
// checkpoint key and the study's run key are made: every RenderSettings field is either in it or
// listed here as one that does not change the image, each identifying setting changes its own
// field and no other, and a render's metadata holds every field.
#include <gtest/gtest.h>

#include <cstddef>
#include <iterator>
#include <map>
#include <set>
#include <string>

#include "renderer/render.h"
#include "tests/renderer/test_support.h"

namespace sph::test::renderer {
using namespace sph::render;
using sph::render::render;  // the function, not the namespace
namespace {

// The number of fields of an aggregate: the most initialisers it takes, each of which converts
// to any member type (implicitly, by design).
struct AnyField {
  template <class T>
  operator T() const {
    return T{};
  }
};
template <class T, class... A>
constexpr size_t fieldCount() {
  if constexpr (requires { T{A{}..., AnyField{}}; }) return fieldCount<T, A..., AnyField>();
  else return sizeof...(A);
}

// Each setting that changes the image, the identity field it shows in, and a change of it.
struct Flip {
  const char* setting;
  const char* field;
  void (*apply)(RenderSettings&);
};
constexpr Flip kIdentifying[] = {
    {"sampler", "sampler", [](RenderSettings& s) { s.sampler = "uniform"; }},
    {"rng", "rng", [](RenderSettings& s) { s.rng = "halton"; }},
    {"spp", "spp", [](RenderSettings& s) { s.spp = 17; }},
    {"seed", "seed", [](RenderSettings& s) { s.seed = 5; }},
    {"pathSeed", "pathSeed", [](RenderSettings& s) { s.pathSeed = 0; }},
    {"maxDepth", "maxDepth", [](RenderSettings& s) { s.maxDepth = 3; }},
    {"integrator", "integrator", [](RenderSettings& s) { s.integrator = Integrator::Bsdf; }},
    {"effects", "effectsMode", [](RenderSettings& s) { s.effects = EffectsMode::All; }},
    {"pixelSample", "pixelSample", [](RenderSettings& s) { s.pixelSample = PixelSample::Center; }},
    {"width", "size", [](RenderSettings& s) { s.width = 31; }},
    {"height", "size", [](RenderSettings& s) { s.height = 29; }},
    {"pathSampler", "pathSampler", [](RenderSettings& s) { s.pathSampler = PathSamplerKind::ZSobol; }},
    {"lightSampling", "lightSampling", [](RenderSettings& s) { s.lightSampling = LightSampling::SolidAngle; }},
    {"lightSelection", "lightSelection", [](RenderSettings& s) { s.lightSelection = LightSelection::Bvh; }},
    {"diffusePoints", "diffusePoints", [](RenderSettings& s) { s.diffusePoints = DiffusePoints::PathSampler; }},
};
// The settings that choose how or which pixels are rendered, not their values.
constexpr Flip kNotIdentifying[] = {
    {"threads", "", [](RenderSettings& s) { s.threads = 3; }},
    {"debugX", "", [](RenderSettings& s) { s.debugX = 1; }},
    {"debugY", "", [](RenderSettings& s) { s.debugY = 2; }},
    {"debugSample", "", [](RenderSettings& s) { s.debugSample = 0; }},
    {"rowBegin", "", [](RenderSettings& s) { s.rowBegin = 8; }},
    {"rowEnd", "", [](RenderSettings& s) { s.rowEnd = 16; }},
};

static_assert(fieldCount<RenderSettings>() == std::size(kIdentifying) + std::size(kNotIdentifying),
              "RenderSettings has a field neither list above names: if it changes the image, add it to "
              "renderIdentity() (renderer/render.cpp) and to kIdentifying, else to kNotIdentifying");

// The identity as the renderer resolves it: width and height 0 are the scene's (here 40 x 30).
std::map<std::string, std::string> identityOf(const RenderSettings& st) {
  std::map<std::string, std::string> m;
  for (const IdentityField& f : renderIdentity(st, st.width > 0 ? st.width : 40, st.height > 0 ? st.height : 30))
    EXPECT_TRUE(m.emplace(std::string(f.name), f.value).second) << "field " << f.name << " twice";
  return m;
}

// Each identifying setting changes its own field (or brings it in) and no other one.
TEST(RenderIdentity, EverySettingIsIdentifyingOrSaidNotToBe) {
  const RenderSettings base;
  const auto before = identityOf(base);
  std::set<std::string> seen;
  for (const Flip& flip : kIdentifying) {
    RenderSettings st = base;
    flip.apply(st);
    const auto after = identityOf(st);
    ASSERT_TRUE(after.count(flip.field)) << flip.setting;
    EXPECT_TRUE(!before.count(flip.field) || before.at(flip.field) != after.at(flip.field)) << flip.setting;
    for (const auto& [name, value] : after) {
      if (name == flip.field) continue;
      EXPECT_EQ(before.count(name) ? before.at(name) : "", value) << flip.setting << ": " << name;
    }
    seen.insert(flip.field);
  }
  for (const auto& [name, value] : before) EXPECT_TRUE(seen.count(name)) << name << " is in no flip";
  for (const Flip& flip : kNotIdentifying) {
    RenderSettings st = base;
    flip.apply(st);
    EXPECT_EQ(identityOf(st), before) << flip.setting;
  }
}

// The settings added after files named them are named only when not at their defaults.
TEST(RenderIdentity, LaterSettingsAreNamedOnlyWhenNotDefault) {
  const auto names = identityOf(RenderSettings{});
  for (const char* n : {"pathSeed", "pixelSample", "lightSelection"}) EXPECT_EQ(names.count(n), 0u) << n;
  const std::string text = identityText(renderIdentity(RenderSettings{}, 4, 3), ";", {"sampler", "rng"});
  EXPECT_EQ(text, "spp=16;seed=0;maxDepth=8;integrator=mis;effectsMode=auto;pathSampler=independent;"
                  "lightSampling=area;diffusePoints=generator;size=4x3");
}

// A render's metadata holds every identity field but the size (the image's own dimensions).
TEST(RenderIdentity, MetadataHoldsTheIdentity) {
  auto scene = loadScene(scenePath("cornell-box/cornell-box.json"));
  RenderSettings st;
  st.width = 8, st.height = 6, st.spp = 2, st.threads = 1;
  st.pixelSample = PixelSample::Center, st.pathSeed = 9, st.lightSelection = LightSelection::Uniform;
  const RenderOutput out = render(*scene, st);
  for (const IdentityField& f : renderIdentity(st, 8, 6)) {
    const auto it = out.metadata.find(std::string(f.name));
    if (!f.inMetadata) {
      EXPECT_EQ(it, out.metadata.end()) << f.name;
      continue;
    }
    ASSERT_NE(it, out.metadata.end()) << f.name;
    EXPECT_EQ(it->second, f.value) << f.name;
  }
}

}  // namespace
}  // namespace sph::test::renderer
