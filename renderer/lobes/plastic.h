// Mitsuba 3's smooth `plastic` (Mitsuba 3 src/bsdfs/plastic.cpp): a smooth dielectric interface
// of relative index eta = int_ior / ext_ior over a Lambertian base, the internal scattering
// between them folded into a closed form instead of a random walk:
//   specular  Dirac reflection weighted by F(cos_o) specular_reflectance
//   diffuse   f = R / (1 - Fdr_int) (1 - F(cos_o)) (1 - F(cos_i)) / (eta^2 pi)
// with R the base reflectance, F the dielectric Fresnel reflectance seen from outside and Fdr_int
// the diffuse (cosine-weighted hemispherical) Fresnel reflectance of the interface seen from
// inside; `nonlinear` replaces Fdr_int by R Fdr_int (the colour shift of repeated bounces).
// Two lobes share the parameters: the diffuse part draws its directions from the sphere sampler
// (the direction source), so the material is their sum chosen by fixed weights. Mitsuba chooses
// by F(cos_o) times its specular sampling weight; a weight fixed per material cannot depend on
// cos_o, so the lobes use the hemispherical average Fdr_ext in its place (same expected image).
#pragma once
#include <array>

#include "renderer/lobes/lobe.h"

namespace sph::render {

// Diffuse Fresnel reflectance Fdr(eta) of an interface of relative index eta (the light arrives
// from the side of index 1), by the fits Mitsuba 3 uses (include/mitsuba/render/fresnel.h):
// eta < 1 after Egan and Hilgeman 1973 ("Optical Properties of Inhomogeneous Materials"),
// eta >= 1 after d'Eon and Irving 2011 ("A Quantized-Diffusion Model for Rendering
// Translucent Materials", max relative error 0.2% up to eta = 10).
inline float fresnelDiffuseReflectance(float eta) {
  if (eta < 1) return -1.4399f * eta * eta + 0.7099f * eta + 0.6681f + 0.0636f / eta;
  const float r = 1.0f / eta;
  return 0.919317f + r * (-3.4793f + r * (6.75335f + r * (-7.80989f + r * (4.98554f - 1.36881f * r))));
}

// The index is held to [0.5, 2]: there the two fits agree with the reciprocity
// 1 - Fdr(eta) = eta^2 (1 - Fdr(1/eta)) within 0.15%, so a white plastic keeps what it receives;
// beyond 2 the Egan-Hilgeman fit drifts (Mitsuba: 9.5% error up to 5): at eta 2.5 a white plastic
// returns 103.5% at normal incidence, and from eta 4 on Fdr_int > 1 makes the diffuse term negative.
struct PlasticParams {
  Param<V3> diffuse, specular;
  Param<float> ior, nonlinear;
  float fdrExt() const { return fresnelDiffuseReflectance(ior.value); }
};

// Both lobes have the keys; "plastic.diffuse" requests them both (a black base leaves the
// specular lobe alone, a black specular_reflectance the diffuse one).
inline constexpr ParamSpec<PlasticParams> kPlasticParams[] = {
    {.key = "plastic.diffuse", .what = "plastic diffuse reflectance", .colour = &PlasticParams::diffuse, .def = 0.5f,
     .role = ParamRole::Presence, .doc = "reflectance R of the Lambertian base (Mitsuba `diffuse_reflectance`)"},
    {.key = "plastic.specular", .what = "plastic specular reflectance", .colour = &PlasticParams::specular, .def = 1.0f,
     .doc = "factor on the coating's Fresnel reflection (Mitsuba `specular_reflectance`)"},
    {.key = "plastic.ior", .what = "plastic index of refraction", .scalar = &PlasticParams::ior, .lo = 0.5f, .hi = 2.0f,
     .def = 1.49f, .doc = "relative index of the coating, int_ior / ext_ior (Mitsuba's default: polypropylene / air); "
                          "in [0.5, 2], where Mitsuba's Fdr fits hold"},
    {.key = "plastic.nonlinear", .what = "plastic nonlinear colour shift", .scalar = &PlasticParams::nonlinear, .lo = 0,
     .hi = 1, .doc = "1: the internal reflections shift the base colour (Mitsuba `nonlinear`), 0: they do not"},
};

struct PlasticSpecular {
  using Params = PlasticParams;
  static constexpr auto& kParams = kPlasticParams;
  static constexpr const char* kName = "R.plastic-specular";  // in effect summaries
  static constexpr const char* kTraceName = "plastic specular";
  static constexpr const char* kDescription = "a plastic's specular coating";
  static constexpr bool kDelta = true, kAlone = false, kDirectionSource = false, kConservesEnergy = false;
  static constexpr Domain kDomain = Domain::Hemisphere;
  static constexpr std::array<int, 0> kMtlIllum{};  // no MTL illumination model
  static bool present(const Params& p) { return !isBlack(p.specular.value); }
  static float selectWeight(const Params& p) { return p.fdrExt() * colourWeight(p.specular.value); }

  V3 specular;
  float eta;  // outside over inside, as fresnelDielectric takes it
  PlasticSpecular(const Params& p, const BsdfContext& c) : specular(p.specular.eval(c.at)), eta(1.0f / p.ior.eval(c.at)) {}

  template <class Draw>
  bool sample(V3 wo, Draw&, LobeSample& s) const {
    float cosT;
    s.wi = {-wo.x, -wo.y, wo.z};
    s.weight = fresnelDielectric(wo.z, eta, cosT) * specular;
    s.delta = true;
    return true;
  }
};

struct PlasticDiffuse {
  using Params = PlasticParams;
  static constexpr auto& kParams = kPlasticParams;
  static constexpr const char* kName = "R.plastic-diffuse";  // in effect summaries
  static constexpr const char* kTraceName = "plastic diffuse";
  static constexpr const char* kDescription = "a plastic's diffuse base";
  static constexpr bool kDelta = false, kAlone = false, kDirectionSource = true, kConservesEnergy = false;
  static constexpr Domain kDomain = Domain::Hemisphere;
  static constexpr std::array<int, 0> kMtlIllum{};  // no MTL illumination model
  static bool present(const Params& p) { return !isBlack(p.diffuse.value); }
  static float selectWeight(const Params& p) { return (1.0f - p.fdrExt()) * colourWeight(p.diffuse.value); }

  V3 base;    // R / (1 - Fdr_int) / (eta^2 pi)
  float eta;  // outside over inside
  const Method* method;
  PlasticDiffuse(const Params& p, const BsdfContext& c) : method(c.method) {
    const float ior = p.ior.eval(c.at), fdrInt = fresnelDiffuseReflectance(1.0f / ior);
    const V3 r = p.diffuse.eval(c.at);
    const V3 denom = p.nonlinear.eval(c.at) != 0 ? V3(1.0f) - fdrInt * r : V3(1.0f - fdrInt);
    base = V3(r.x / denom.x, r.y / denom.y, r.z / denom.z) * (kInvPi / (ior * ior));
    eta = 1.0f / ior;
  }

  template <class Draw>
  [[gnu::always_inline]] bool sample(V3, Draw& draw, LobeSample& s) const {
    return drawByMethod<kDomain>(draw, s);
  }
  template <bool kPdf>
  V3 evalPdf(V3 wo, V3 wi, float pSelect, float& pdf, const LobeSample* own) const {
    if constexpr (kPdf) pdf += pSelect * methodPdf<kDomain>(method, wi, own);
    if (!(wo.z > 0 && wi.z > 0)) return V3(0.0f);
    float cosT;
    const float to = 1.0f - fresnelDielectric(wo.z, eta, cosT), ti = 1.0f - fresnelDielectric(wi.z, eta, cosT);
    return base * (to * ti);
  }
};

}  // namespace sph::render
