// Mitsuba 3's `roughplastic` (Mitsuba 3 src/bsdfs/roughplastic.cpp): a rough dielectric
// interface of relative index eta = int_ior / ext_ior (isotropic Beckmann or GGX microfacets of
// roughness alpha, Smith masking G = G1(wo) G1(wi)) over a Lambertian base R:
//   specular  f = F(wo.h) D(h) G1(wo) G1(wi) / (4 cos_o cos_i) specular_reflectance
//   diffuse   f = R / (1 - Rint) T(cos_o) T(cos_i) / (eta^2 pi)
// with T(cos) the rough interface's transmittance seen from outside and Rint its diffuse
// reflectance seen from inside (`nonlinear`: R Rint in its place, as the smooth plastic). Mitsuba
// tabulates both when the material is made (renderer/lobes/rough_plastic.cpp computes them by
// quadrature) and interpolates T linearly between 64 cosines.
//
// As for the smooth plastic (renderer/lobes/plastic.h), two lobes share the parameters: the
// diffuse base draws its directions from the sphere sampler (the direction source), the specular
// lobe from hashed numbers (visible normals for GGX, D cos for Beckmann: the same expected image
// as Mitsuba's visible-normal sampling). Mitsuba chooses between them by (1 - T(cos_o)) w_s
// against T(cos_o) (1 - w_s) with its specular sampling weight w_s = s / (s + d) (s, d: the mean
// specular and diffuse reflectances); the lobe choice here is fixed per material, so it takes
// the cosine-weighted hemispherical mean of T in place of T(cos_o) (same expected image).
#pragma once
#include <algorithm>
#include <array>

#include "renderer/lobes/lobe.h"
#include "renderer/lobes/microfacet.h"

namespace sph::render {

// The rough interface's tables of one (distribution, alpha, eta), as Mitsuba 3 defines them
// (roughplastic.cpp, parameters_changed; include/mitsuba/render/microfacet.h, eval_transmittance
// and eval_reflectance), each entry an expectation over the visible normals m of wi:
//   T(mu)  = E[(1 - F(wi.m, eta)) G1(wt)]  (wt refracted into the base; 0 if it does not go in)
//   Rint   = 2 mean_k R(mu_k, 1 / eta) mu_k,  R(mu, eta) = E[F(wi.m, eta) G1(wr)] (wr reflected)
// at Mitsuba's 64 nodes mu_k = max(1e-6, k / 63). Rint is Mitsuba's mean over the nodes (not the
// exact integral 2 int R mu dmu, 1.5 % larger at eta 1.49): the images agree with Mitsuba's.
struct RoughInterfaceTables {
  static constexpr int kNodes = 64;
  std::array<float, kNodes> transmittance{};
  float internalReflectance = 0;  // Rint
  float meanTransmittance = 0;    // 2 int T(mu) mu dmu, for the lobe choice

  // T at cos_theta in [0, 1], linear between the nodes (Mitsuba's lerp_gather).
  float transmittanceAt(float cosTheta) const {
    const float x = std::clamp(cosTheta, 0.0f, 1.0f) * float(kNodes - 1);
    const int i = std::min(int(x), kNodes - 2);
    const float w = x - float(i);
    return (1.0f - w) * transmittance[size_t(i)] + w * transmittance[size_t(i) + 1];
  }
};

// The tables of (ggx ? GGX : Beckmann, alpha, eta), computed on first use and kept for the
// process: materials with the same parameters share them (thread-safe).
const RoughInterfaceTables& roughInterfaceTables(bool ggx, float alpha, float eta);

// The interface's microfacet distribution, isotropic: Mitsuba's Beckmann (renderer/lobes/
// microfacet.h) or GGX (Trowbridge-Reitz; separable masking, as Mitsuba's roughplastic).
struct RoughPlasticInterface {
  bool ggx;
  float alpha;
  float D(V3 h) const { return ggx ? TrowbridgeReitz(alpha, alpha).D(h) : Beckmann(alpha, alpha).D(h); }
  float G1(V3 w) const { return ggx ? TrowbridgeReitz(alpha, alpha).G1(w) : Beckmann(alpha, alpha).G1(w); }
  V3 sampleWm(V3 wo, float u0, float u1) const {
    return ggx ? TrowbridgeReitz(alpha, alpha).sampleWm(wo, u0, u1) : Beckmann(alpha, alpha).sampleWm(wo, u0, u1);
  }
  // Density of sampleWm's normal h for wo (wo.z > 0, wo.h > 0) given D(h): the visible normals'
  // G1(wo) (wo.h) D / cos_o for GGX, D cos_h for Beckmann (renderer/lobes/microfacet.h).
  float pdfWm(V3 wo, V3 h, float d) const { return ggx ? G1(wo) * dot(wo, h) * d / wo.z : d * h.z; }
};

struct RoughPlasticParams {
  Param<V3> diffuse, specular;
  Param<float> alpha, ior, nonlinear, ggx;
  // Derived when the material is finalized (prepare): the interface's tables.
  const RoughInterfaceTables* tables = nullptr;
  RoughPlasticInterface interface() const { return {ggx.value != 0, alpha.value}; }
};

// Both lobes have the keys; "roughplastic.diffuse" requests them both (a black base leaves the
// specular lobe alone, a black specular_reflectance the diffuse one). alpha, ior and the
// distribution make the tables: one value per material (a texture is refused).
inline constexpr ParamSpec<RoughPlasticParams> kRoughPlasticParams[] = {
    {.key = "roughplastic.diffuse", .what = "rough plastic diffuse reflectance", .colour = &RoughPlasticParams::diffuse,
     .def = 0.5f, .role = ParamRole::Presence, .doc = "reflectance R of the Lambertian base (Mitsuba `diffuse_reflectance`)"},
    {.key = "roughplastic.specular", .what = "rough plastic specular reflectance", .colour = &RoughPlasticParams::specular,
     .def = 1.0f, .doc = "factor on the coating's microfacet reflection (Mitsuba `specular_reflectance`)"},
    {.key = "roughplastic.alpha", .what = "rough plastic alpha", .scalar = &RoughPlasticParams::alpha, .lo = 1e-4f, .hi = 1,
     .def = 0.1f, .perMaterial = true,
     .doc = "microfacet roughness of the coating, not remapped (Mitsuba `alpha`; Mitsuba holds it to >= 1e-4); one value per material (no texture)"},
    {.key = "roughplastic.ior", .what = "rough plastic index of refraction", .scalar = &RoughPlasticParams::ior, .lo = 1,
     .hi = 10.0f, .def = 1.49f, .perMaterial = true,
     .doc = "relative index of the coating, int_ior / ext_ior (Mitsuba's default: polypropylene / air); in [1, 10]: below 1 "
            "the tabulated T jumps at the critical angle and its interpolation lets a white base return up to 1 % more than it receives; one value per material (no texture)"},
    {.key = "roughplastic.nonlinear", .what = "rough plastic nonlinear colour shift", .scalar = &RoughPlasticParams::nonlinear,
     .lo = 0, .hi = 1, .doc = "1: the internal reflections shift the base colour (Mitsuba `nonlinear`), 0: they do not"},
    {.key = "roughplastic.ggx", .what = "rough plastic distribution", .scalar = &RoughPlasticParams::ggx, .lo = 0, .hi = 1,
     .perMaterial = true, .doc = "1: GGX (Mitsuba `distribution=\"ggx\"`), 0: Beckmann (Mitsuba's default); one value per material (no texture)"},
};

// The tables of a requested material (Material::finalize).
inline void prepareRoughPlastic(RoughPlasticParams& p) {
  p.tables = &roughInterfaceTables(p.ggx.value != 0, p.alpha.value, p.ior.value);
}

struct RoughPlasticSpecular {
  using Params = RoughPlasticParams;
  static constexpr auto& kParams = kRoughPlasticParams;
  static constexpr const char* kName = "R.roughplastic-specular";  // in effect summaries
  static constexpr const char* kTraceName = "rough plastic specular";
  static constexpr const char* kDescription = "a rough plastic's specular coating";
  static constexpr bool kDelta = false, kAlone = false, kDirectionSource = false, kConservesEnergy = false;
  static constexpr Domain kDomain = Domain::Hemisphere;
  static constexpr std::array<int, 0> kMtlIllum{};  // no MTL illumination model
  static void prepare(Params& p) { prepareRoughPlastic(p); }
  static bool present(const Params& p) { return p.tables && !isBlack(p.specular.value); }
  static float selectWeight(const Params& p) { return (1.0f - p.tables->meanTransmittance) * colourWeight(p.specular.value); }

  V3 specular;
  float eta;  // inside over outside
  RoughPlasticInterface mf;
  RoughPlasticSpecular(const Params& p, const BsdfContext& c)
      : specular(p.specular.eval(c.at)), eta(p.ior.value), mf(p.interface()) {}

  template <class Draw>
  bool sample(V3 wo, Draw& draw, LobeSample& s) const {
    const float u0 = draw(LobeU::GlossyU), u1 = draw(LobeU::GlossyV);
    s.h = mf.sampleWm(wo, u0, u1), s.haveH = true;
    s.wi = 2.0f * dot(wo, s.h) * s.h - wo;
    return s.wi.z > 0;
  }
  // The sampled half vector when wi came from this lobe (normalize(wo + wi) cancels near -wo).
  template <bool kPdf>
  V3 evalPdf(V3 wo, V3 wi, float pSelect, float& pdf, const LobeSample* own) const {
    if (!(wi.z > 0 && wo.z > 0)) return V3(0.0f);
    const V3 h = own ? own->h : normalize(wo + wi);
    const float woh = dot(wo, h);
    if (!(woh > 0)) return V3(0.0f);
    const float D = mf.D(h);
    if constexpr (kPdf) pdf += pSelect * mf.pdfWm(wo, h, D) / (4.0f * woh);
    float cosT;
    const float F = fresnelDielectric(woh, 1.0f / eta, cosT);
    return specular * (F * D * mf.G1(wo) * mf.G1(wi) / (4.0f * wo.z * wi.z));
  }
};

struct RoughPlasticDiffuse {
  using Params = RoughPlasticParams;
  static constexpr auto& kParams = kRoughPlasticParams;
  static constexpr const char* kName = "R.roughplastic-diffuse";  // in effect summaries
  static constexpr const char* kTraceName = "rough plastic diffuse";
  static constexpr const char* kDescription = "a rough plastic's diffuse base";
  static constexpr bool kDelta = false, kAlone = false, kDirectionSource = true, kConservesEnergy = false;
  static constexpr Domain kDomain = Domain::Hemisphere;
  static constexpr std::array<int, 0> kMtlIllum{};  // no MTL illumination model
  static void prepare(Params& p) { prepareRoughPlastic(p); }
  static bool present(const Params& p) { return p.tables && !isBlack(p.diffuse.value); }
  static float selectWeight(const Params& p) { return p.tables->meanTransmittance * colourWeight(p.diffuse.value); }

  V3 base;  // R / (1 - Rint) / (eta^2 pi)
  const RoughInterfaceTables* tables;
  const Method* method;
  RoughPlasticDiffuse(const Params& p, const BsdfContext& c) : tables(p.tables), method(c.method) {
    const float eta = p.ior.value, rint = tables->internalReflectance;
    const V3 r = p.diffuse.eval(c.at);
    const V3 denom = p.nonlinear.eval(c.at) != 0 ? V3(1.0f) - rint * r : V3(1.0f - rint);
    base = V3(r.x / denom.x, r.y / denom.y, r.z / denom.z) * (kInvPi / (eta * eta));
  }

  template <class Draw>
  [[gnu::always_inline]] bool sample(V3, Draw& draw, LobeSample& s) const {
    return drawByMethod<kDomain>(draw, s);
  }
  template <bool kPdf>
  V3 evalPdf(V3 wo, V3 wi, float pSelect, float& pdf, const LobeSample* own) const {
    if constexpr (kPdf) pdf += pSelect * methodPdf<kDomain>(method, wi, own);
    if (!(wo.z > 0 && wi.z > 0)) return V3(0.0f);
    return base * (tables->transmittanceAt(wo.z) * tables->transmittanceAt(wi.z));
  }
};

}  // namespace sph::render
