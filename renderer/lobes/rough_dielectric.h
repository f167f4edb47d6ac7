// A rough dielectric as pbrt-v4's `dielectric` material with roughness (pbrt-v4 DielectricBxDF;
// Walter, Marschner, Li, Torrance 2007; renderer/lobes/dielectric_bxdf.h): reflection and
// refraction through a Trowbridge-Reitz microsurface, reflect or refract chosen by the Fresnel
// reflectance of the sampled visible normal, radiance scaled by 1/eta'^2 on refraction. It shares
// `ior` and `tint` with the smooth dielectric, which it replaces when the roughness is at or above
// pbrt-v4's effectively-smooth threshold (alpha >= 1e-3); below it the material is the smooth
// dielectric, as in pbrt-v4. `tint` multiplies the transmission (1 = pbrt-v4).
#pragma once
#include <array>
#include <type_traits>

#include "renderer/lobes/dielectric_bxdf.h"
#include "renderer/lobes/lobe.h"
#include "renderer/lobes/smooth_dielectric.h"

namespace sph::render {

// Over microfacet distribution MF: Trowbridge-Reitz (pbrt-v4's) or Beckmann (Mitsuba 3's, with
// its separable masking; present when a Beckmann alpha is given).
template <class MF>
struct RoughDielectricOf {
  static constexpr bool kBeckmann = std::is_same_v<MF, Beckmann>;
  struct Params {
    Param<float> ior;
    Param<V3> tint, reflectionTint;
    Param<float> uroughness, vroughness, remap;
    Param<float> bu, bv;  // Beckmann alphas; 0: the Trowbridge-Reitz lobe
    TrowbridgeReitz distribution(const ShadingContext& at) const {
      float au = uroughness.eval(at), av = vroughness.eval(at);
      if (remap.eval(at) != 0) au = TrowbridgeReitz::roughnessToAlpha(au), av = TrowbridgeReitz::roughnessToAlpha(av);
      return {au, av};
    }
    Beckmann beckmann(const ShadingContext& at) const { return {bu.eval(at), bv.eval(at)}; }
    bool isBeckmann() const { return !beckmann({}).effectivelySmooth(); }
    MF own(const ShadingContext& at) const {
      if constexpr (kBeckmann) return beckmann(at);
      else return distribution(at);
    }
  };
  static constexpr float kGgxLo = kBeckmann ? 0.0f : 1e-6f, kBeckmannLo = kBeckmann ? 1e-6f : 0.0f;
  // "dielectric.roughness" is listed twice: it sets both directions. The roughnesses are held to
  // (0, 1]: the lobe is present only above the smoothness threshold (0 is the smooth dielectric).
  static constexpr ParamSpec<Params> kParams[] = {
      {.key = "ior", .what = "index of refraction", .scalar = &Params::ior, .lo = 0.01f, .hi = 100.0f, .def = 1.5f,
       .role = ParamRole::Presence, .doc = "index of refraction of the inside (the side the geometric normal points away from)"},
      {.key = "tint", .what = "tint", .colour = &Params::tint, .def = 1.0f, .doc = "colour of refraction"},
      {.key = "reflection_tint", .what = "reflection tint", .colour = &Params::reflectionTint, .def = 1.0f,
       .doc = "factor on the reflection (Mitsuba `specular_reflectance`; 1 = pbrt-v4)"},
      {.key = "dielectric.roughness", .what = "dielectric roughness", .scalar = &Params::uroughness, .lo = kGgxLo, .hi = 1,
       .doc = "microfacet roughness of both directions (pbrt-v4 `roughness`)"},
      {.key = "dielectric.roughness", .what = "dielectric roughness", .scalar = &Params::vroughness, .lo = kGgxLo, .hi = 1,
       .doc = "(the same key, for the second direction)"},
      {.key = "dielectric.uroughness", .what = "dielectric u roughness", .scalar = &Params::uroughness, .lo = kGgxLo, .hi = 1,
       .doc = "roughness along the tangent (alpha_x after remapping)"},
      {.key = "dielectric.vroughness", .what = "dielectric v roughness", .scalar = &Params::vroughness, .lo = kGgxLo, .hi = 1,
       .doc = "roughness along the bitangent (alpha_y after remapping)"},
      {.key = "dielectric.remaproughness", .what = "dielectric roughness remapping", .scalar = &Params::remap, .lo = 0,
       .hi = 1, .def = 1, .doc = "1: alpha = sqrt(roughness) (pbrt-v4's default), 0: alpha = roughness"},
      {.key = "dielectric.beckmann.alpha", .what = "dielectric Beckmann alpha", .scalar = &Params::bu, .lo = kBeckmannLo, .hi = 1,
       .doc = "Beckmann microfacet alpha of both directions, not remapped (Mitsuba 3's `distribution=\"beckmann\"`); 0: Trowbridge-Reitz"},
      {.key = "dielectric.beckmann.alpha", .what = "dielectric Beckmann alpha", .scalar = &Params::bv, .lo = kBeckmannLo, .hi = 1,
       .doc = "(the same key, for the second direction)"},
      {.key = "dielectric.beckmann.alpha_u", .what = "dielectric Beckmann u alpha", .scalar = &Params::bu, .lo = kBeckmannLo, .hi = 1,
       .doc = "Beckmann alpha along the tangent"},
      {.key = "dielectric.beckmann.alpha_v", .what = "dielectric Beckmann v alpha", .scalar = &Params::bv, .lo = kBeckmannLo, .hi = 1,
       .doc = "Beckmann alpha along the bitangent"},
  };
  static constexpr const char* kName = kBeckmann ? "RT.glossy-beckmann" : "RT.glossy";  // in effect summaries
  static constexpr const char* kTraceName = kBeckmann ? "rough dielectric (Beckmann)" : "rough dielectric";
  static constexpr const char* kDescription = kBeckmann ? "a rough Beckmann dielectric" : "a rough dielectric";
  static constexpr bool kDelta = false, kAlone = true, kDirectionSource = false, kConservesEnergy = false;
  static constexpr Domain kDomain = Domain::Sphere;
  static constexpr std::array<int, 0> kMtlIllum{};  // no MTL illumination model
  // The transmission carries radiance scaling (1/eta'^2): not symmetric under swapping wo and wi.
  static constexpr bool kRadianceScaled = true;
  using Replaces = SmoothDielectric;
  // eta = 1 is an interface that does not scatter: pbrt-v4 (and the smooth dielectric) pass it.
  static bool present(const Params& p) {
    const bool rough = kBeckmann ? p.isBeckmann() : !p.distribution({}).effectivelySmooth() && !p.isBeckmann();
    return rough && p.ior.value != 1.0f;
  }

  bxdf::MicrofacetDielectric<MF> b;
  V3 tint, reflectionTint;
  // pbrt's eta is inside over outside with the normal outside; the shading frame's z is on the
  // viewer's side, so from inside the relative index is inverted.
  RoughDielectricOf(const Params& p, const BsdfContext& c)
      : b{c.front ? p.ior.eval(c.at) : 1.0f / p.ior.eval(c.at), p.own(c.at)}, tint(p.tint.eval(c.at)),
        reflectionTint(p.reflectionTint.eval(c.at)) {}

  template <class Draw>
  bool sample(V3 wo, Draw& draw, LobeSample& s) const {
    const float uc = draw(LobeU::Fresnel), u0 = draw(LobeU::GlossyU), u1 = draw(LobeU::GlossyV);
    const bxdf::Sample bs = b.sample(wo, uc, u0, u1, bxdf::Mode::Radiance);
    if (!bs.valid) return false;
    s.wi = bs.wi, s.h = bs.wm, s.haveH = true, s.pdf = bs.pdf, s.transmit = !bs.reflection;
    return true;
  }
  template <bool kPdf>
  V3 evalPdf(V3 wo, V3 wi, float pSelect, float& pdf, const LobeSample* own) const {
    float p = 0, f;
    if (own) {
      f = b.fPdfHalf(wo, wi, own->h, bxdf::Mode::Radiance, p);
    } else {
      f = b.f(wo, wi, bxdf::Mode::Radiance).x;
      if constexpr (kPdf) p = b.pdf(wo, wi, bxdf::Mode::Radiance);
    }
    if constexpr (kPdf) pdf += pSelect * p;
    return wi.z < 0 ? f * tint : f * reflectionTint;
  }
};

using RoughDielectric = RoughDielectricOf<TrowbridgeReitz>;
using RoughDielectricBeckmann = RoughDielectricOf<Beckmann>;

}  // namespace sph::render
