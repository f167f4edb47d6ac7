// Unbiasedness of the spot, distant and sphere lights at the render level: a diffuse floor lit by
// one kind of light, direct lighting only (max depth 1), against the closed-form radiance averaged
// over each pixel footprint.
//
// Floor y = 0 (|x|, |z| <= 6) with albedo rho, seen straight down from (0, 5, 0) (60 degree field of view: the
// floor |x|, |z| < 2.9). Reflected radiance at a floor point x:
//   spot (position S, intensity I, pbrt-v4's smoothstep falloff s):  rho / pi * I s(w) cos / d^2,
//   distant (radiance L towards the unit direction l):              rho / pi * L max(0, l_y),
//   sphere (centre C, radius r, radiance Le, wholly above the floor): rho Le r^2 C_y / d^3
// (a uniformly bright sphere above the tangent plane gives the irradiance pi Le sin^2(alpha)
// cos(beta), sin(alpha) = r / d, cos(beta) = C_y / d). The emitters are outside the field of
// view, placed so that no object shadows a light anywhere in it.
//
// Statistic: per 4 x 4 block and channel z = (render - reference) / sqrt(var), the render's
// variance floored by the footprint variance (physics_util.h); threshold the two-sided normal
// quantile at the Šidák-corrected level of all blocks x channels x configurations of a test, with
// family-wise alpha 0.01. Fixed seeds: the outcome is deterministic.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "tests/physics/physics_util.h"

namespace sph::test::physics {
namespace {

using D3 = std::array<double, 3>;
constexpr double kAlphaFamily = 0.01;
constexpr int kW = 32;
constexpr double kRho = 0.5;

std::string floorScene(const std::string& extra, const std::string& lights) {
  return R"({"image": {"width": 32, "height": 32},
 "camera": {"position": [0, 5, 0], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov": 60},
 "materials": {"floor": {"diffuse": 0.5}, "hot": {"emission": [400, 200, 100]}, "glow": {"emission": [3, 2, 1]}},
 "meshes": [{"name": "floor", "material": "floor", "vertices": [[-6, 0, -6], [6, 0, -6], [6, 0, 6], [-6, 0, 6]],
             "triangles": [[0, 1, 2, 3]]}])" +
         extra + R"(,
 "lights": [)" + lights + "]}";
}

const Camera& camera() {
  static const Camera cam({0, 5, 0}, {0, 0, 0}, {0, 0, 1}, 60, kW, kW);
  return cam;
}

// The floor point seen through image point (px, py) (the camera looks down: always hits).
D3 floorPoint(double px, double py) {
  const D3 d = camera().dir(px, py), o = camera().pos;
  const double t = -o[1] / d[1];
  return {o[0] + t * d[0], 0, o[2] + t * d[2]};
}

RefImage reference(const std::function<D3(const D3&)>& radiance) {
  return footprintImage(kW, kW, 16, [&](double px, double py) { return radiance(floorPoint(px, py)); });
}

// Renders `json` with the given settings and checks it against ref at the Šidák level of `tests`.
void expectMatches(const std::string& name, const std::string& json, const RefImage& ref,
                   render::LightSampling sampling, uint64_t seed, int spp, double tests) {
  auto scene = render::loadScene(writeTempScene(name + ".json", json));
  RenderSettings st = settings(kW, kW, spp, seed, "mis");
  st.sampler = "cosine", st.rng = "pcg32", st.maxDepth = 1, st.lightSampling = sampling;
  const RenderOutput out = render::render(*scene, st);
  ASSERT_TRUE(allFinite(out)) << name;
  const BlockResult br = compareBlocks(toRefWithFloor(out, ref, spp), ref, 4, 1e-5);
  const double zCrit = normalTwoSided(sidak(kAlphaFamily, tests));
  EXPECT_LT(br.maxAbsZ, zCrit) << name << " " << render::toString(sampling) << ": " << br.describe();
  EXPECT_EQ(br.exactFailures, 0) << name << ": " << br.describe();
  std::printf("%s (%s): %s\n", name.c_str(), std::string(render::toString(sampling)).c_str(), br.describe().c_str());
}

constexpr double kBlockTests = (kW / 4) * (kW / 4) * 3;

double smoothstep(double a, double b, double x) {
  if (a == b) return x < a ? 0 : 1;
  const double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

TEST(Lights, SpotLightMatchesClosedForm) {
  // A tilted spot whose cone edge (30 degrees, fading over the last 10) crosses the image.
  const D3 S{0.4, 2, -0.3}, to{-0.2, 0, 0.3}, I{6, 4, 2};
  const std::string json = floorScene("", R"({"type": "spot", "from": [0.4, 2, -0.3], "to": [-0.2, 0, 0.3],
     "intensity": [6, 4, 2], "coneangle": 30, "conedelta": 10})");
  D3 axis{to[0] - S[0], to[1] - S[1], to[2] - S[2]};
  const double al = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
  for (double& a : axis) a /= al;
  const double cosEnd = std::cos(30 * M_PI / 180), cosStart = std::cos(20 * M_PI / 180);
  const RefImage ref = reference([&](const D3& x) {
    const D3 w{x[0] - S[0], x[1] - S[1], x[2] - S[2]};
    const double d2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2], d = std::sqrt(d2);
    const double s = smoothstep(cosEnd, cosStart, (w[0] * axis[0] + w[1] * axis[1] + w[2] * axis[2]) / d);
    const double cosFloor = S[1] / d;
    D3 v;
    for (int c = 0; c < 3; ++c) v[c] = kRho / M_PI * I[c] * s * cosFloor / d2;
    return v;
  });
  expectMatches("spot", json, ref, render::LightSampling::Area, 11, 16, kBlockTests);
}

TEST(Lights, DistantLightMatchesClosedForm) {
  // Two distant lights, one of them below the horizon (no contribution), chosen by power.
  const std::string json = floorScene("", R"({"type": "distant", "from": [1, 2, 0.5], "to": [0, 0, 0], "radiance": [2, 3, 4]},
     {"type": "distant", "from": [0, -1, 0], "to": [0, 0, 0], "radiance": 5})");
  const double l = std::sqrt(1 + 4 + 0.25), cosL = 2 / l;
  const RefImage ref = reference([&](const D3&) {
    return D3{kRho / M_PI * 2 * cosL, kRho / M_PI * 3 * cosL, kRho / M_PI * 4 * cosL};
  });
  expectMatches("distant", json, ref, render::LightSampling::Area, 12, 64, kBlockTests);
}

// A large sphere near the floor and a tiny one (sin^2 theta_max below pbrt-v4's 1.5 degree
// threshold from every floor point: its Taylor branch), both outside the field of view. Solid
// angle: the cone of directions; area: uniform points on the whole sphere; MIS with the
// BSDF-sampled rays that hit the spheres in both cases.
TEST(Lights, SphereLightConeAndAreaSamplingMatchClosedForm) {
  struct Ball {
    D3 c;
    double r;
    D3 Le;
  };
  const std::vector<Ball> balls = {{{3.6, 0.7, 0.5}, 0.6, {3, 2, 1}}, {{-3.5, 1.2, -0.5}, 0.02, {400, 200, 100}}};
  const std::string json = floorScene(R"(,
 "spheres": [{"center": [3.6, 0.7, 0.5], "radius": 0.6, "material": "glow"},
             {"center": [-3.5, 1.2, -0.5], "radius": 0.02, "material": "hot"}])",
                                      "");
  const RefImage ref = reference([&](const D3& x) {
    D3 v{0, 0, 0};
    for (const Ball& b : balls) {
      const D3 w{b.c[0] - x[0], b.c[1] - x[1], b.c[2] - x[2]};
      const double d = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
      for (int c = 0; c < 3; ++c) v[c] += kRho * b.Le[c] * b.r * b.r * b.c[1] / (d * d * d);
    }
    return v;
  });
  for (auto sampling : {render::LightSampling::SolidAngle, render::LightSampling::Area})
    expectMatches("spheres", json, ref, sampling, 13, 64, 2 * kBlockTests);
}

// Every light kind at once: a quad light (two triangles; one spherical rectangle under solid-angle
// sampling), the two spheres above, a spot, a point and a distant light, chosen by power,
// uniformly and by the light BVH, with area and solid-angle light sampling. The quad is wholly
// above the floor, so its share is rho / pi Le times its projected solid angle. The occluders
// (spheres, quad) lie at |x| >= 3 and the delta lights are seen from the floor in view along
// directions that stay in |x| < 2.9: no shadows.
TEST(Lights, EveryLightKindUnderEverySelectionMatchesClosedForm) {
  const std::string json = floorScene(R"(,
 "spheres": [{"center": [3.6, 0.7, 0.5], "radius": 0.6, "material": "glow"},
             {"center": [-3.5, 1.2, -0.5], "radius": 0.02, "material": "hot"}])",
                                      R"({"type": "spot", "from": [0.4, 2, -0.3], "to": [-0.2, 0, 0.3], "intensity": [6, 4, 2],
       "coneangle": 30, "conedelta": 10},
     {"type": "point", "position": [-1, 1.5, 2], "intensity": [2, 2, 2]},
     {"type": "distant", "from": [0, 2, -1], "to": [0, 0, 0], "radiance": [0.2, 0.3, 0.4]})");
  std::string withQuad = json;
  withQuad.insert(withQuad.find("]}],") + 2, R"(,
  {"name": "quad", "material": "glow", "vertices": [[-3.8, 1.2, 1.4], [-3.2, 1.2, 1.4], [-3.2, 1.2, 2], [-3.8, 1.2, 2]],
   "triangles": [[0, 1, 2, 3]]})");
  const D3 S{0.4, 2, -0.3}, P{-1, 1.5, 2};
  D3 axis{-0.6, -2, 0.6};
  const double al = std::sqrt(0.36 + 4 + 0.36);
  for (double& a : axis) a /= al;
  const double cosEnd = std::cos(30 * M_PI / 180), cosStart = std::cos(20 * M_PI / 180), cosL = 2 / std::sqrt(5.0);
  const RefImage ref = reference([&](const D3& x) {
    D3 v;
    const D3 ws{x[0] - S[0], x[1] - S[1], x[2] - S[2]}, wp{x[0] - P[0], x[1] - P[1], x[2] - P[2]};
    const double ds2 = ws[0] * ws[0] + ws[1] * ws[1] + ws[2] * ws[2], ds = std::sqrt(ds2);
    const double spot = smoothstep(cosEnd, cosStart, (ws[0] * axis[0] + ws[1] * axis[1] + ws[2] * axis[2]) / ds) * S[1] / ds / ds2;
    const double dp2 = wp[0] * wp[0] + wp[1] * wp[1] + wp[2] * wp[2], point = P[1] / std::sqrt(dp2) / dp2;
    const double quad = projectedSolidAngle(x, {0, 1, 0}, {{-3.8, 1.2, 1.4}, {-3.2, 1.2, 1.4}, {-3.2, 1.2, 2}, {-3.8, 1.2, 2}});
    const D3 I{6, 4, 2}, L{0.2, 0.3, 0.4}, glow{3, 2, 1}, hot{400, 200, 100};
    const double g = 0.6 * 0.6 * 0.7, h = 0.02 * 0.02 * 1.2;
    const D3 cg{3.6 - x[0], 0.7, 0.5 - x[2]}, ch{-3.5 - x[0], 1.2, -0.5 - x[2]};
    const double dg = std::sqrt(cg[0] * cg[0] + cg[1] * cg[1] + cg[2] * cg[2]), dh = std::sqrt(ch[0] * ch[0] + ch[1] * ch[1] + ch[2] * ch[2]);
    for (int c = 0; c < 3; ++c)
      v[c] = kRho / M_PI * (I[c] * spot + 2 * point + L[c] * cosL + glow[c] * quad) +
             kRho * (glow[c] * g / (dg * dg * dg) + hot[c] * h / (dh * dh * dh));
    return v;
  });
  // 256 spp: under power selection the tiny sphere is chosen with probability 0.03, and fewer
  // choices per block would leave its share too far from normal for the z-test.
  uint64_t seed = 30;
  for (const char* sel : {"power", "uniform", "bvh"})
    for (auto sampling : {render::LightSampling::Area, render::LightSampling::SolidAngle}) {
      auto scene = render::loadScene(writeTempScene("all-lights.json", withQuad));
      RenderSettings st = settings(kW, kW, 256, seed++, "mis");
      st.sampler = "cosine", st.rng = "pcg32", st.maxDepth = 1, st.lightSampling = sampling;
      st.lightSelection = render::parseLightSelection(sel);
      const RenderOutput out = render::render(*scene, st);
      ASSERT_TRUE(allFinite(out)) << sel;
      const BlockResult br = compareBlocks(toRefWithFloor(out, ref, st.spp), ref, 4, 1e-5);
      EXPECT_LT(br.maxAbsZ, normalTwoSided(sidak(kAlphaFamily, 6 * kBlockTests)))
          << sel << " " << render::toString(sampling) << ": " << br.describe();
      std::printf("all lights, %s, %s: %s\n", sel, std::string(render::toString(sampling)).c_str(), br.describe().c_str());
    }
}

// From inside an emissive sphere the cone is undefined and the point is sampled by area: the
// furnace with an emitting, reflecting inner wall (Le = albedo = 0.5) gives Le (1 - a^(D+1)) / (1 - a).
// Every sample is close to that value, so the allowance includes float rounding (1e-5 relative).
TEST(Lights, InsideEmissiveSphereWithSolidAngleSampling) {
  auto s = render::loadScene(scenePath("furnace/furnace-inside.json"));
  const double zCrit = normalTwoSided(sidak(kAlphaFamily, 4));
  for (int depth : {1, 3, 8}) {
    RenderSettings st = settings(8, 8, 64, 21, "mis");
    st.maxDepth = depth, st.lightSampling = render::LightSampling::SolidAngle;
    const RenderOutput out = render::render(*s, st);
    ASSERT_TRUE(allFinite(out));
    double m = 0, v = 0;
    for (size_t i = 0; i < out.image.rgb.size(); ++i) m += out.image.rgb[i], v += out.variance.rgb[i];
    const double n = double(out.image.rgb.size());
    m /= n, v /= n * n;
    const double expected = 1.0 - std::pow(0.5, depth + 1);
    EXPECT_LT(std::fabs(m - expected), zCrit * std::sqrt(v) + 1e-5 * expected) << "max depth " << depth << ": " << m;
  }
}

}  // namespace
}  // namespace sph::test::physics
