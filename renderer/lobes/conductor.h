// Conductors as pbrt-v4's `conductor` material (pbrt-v4 ConductorBxDF; PBR 4th ed., sec. 9.4,
// 9.6): a complex index of refraction eta + i k per RGB channel and an anisotropic
// Trowbridge-Reitz roughness. Two lobes share the parameters (a material asks for either through
// the same keys): Conductor, the perfectly specular one (alpha < 1e-3, pbrt's effectively-smooth
// threshold), a mirror weighted by the complex Fresnel reflectance; RoughConductor, the
// Torrance-Sparrow microfacet BRDF with visible-normal sampling (renderer/lobes/conductor_bxdf.h).
#pragma once
#include <array>

#include "renderer/lobes/conductor_bxdf.h"
#include "renderer/lobes/lobe.h"

namespace sph::render {

struct ConductorParams {
  Param<V3> eta, k, tint;
  Param<float> uroughness, vroughness, remap;
  // pbrt-v4: alpha = RoughnessToAlpha(roughness) = sqrt(roughness) unless remaproughness is false.
  TrowbridgeReitz distribution(const ShadingContext& at) const {
    float au = uroughness.eval(at), av = vroughness.eval(at);
    if (remap.eval(at) != 0) au = TrowbridgeReitz::roughnessToAlpha(au), av = TrowbridgeReitz::roughnessToAlpha(av);
    return {au, av};
  }
  bool smooth() const { return distribution({}).effectivelySmooth(); }
};

// "conductor.roughness" sets both roughnesses (the key is listed twice; a later uroughness or
// vroughness overrides one of them). The two conductor lobes share the keys; the rough one holds
// its roughnesses to (0, 1] (it is present only above the smoothness threshold).
template <bool kRough>
inline constexpr ParamSpec<ConductorParams> kConductorParams[] = {
    {.key = "conductor.eta", .what = "conductor index of refraction (real part)", .colour = &ConductorParams::eta,
     .lo = 1e-4f, .hi = 1e3f, .def = 1.0f, .role = ParamRole::Presence,
     .doc = "real part eta of the complex index of refraction, per RGB channel, relative to the outside"},
    {.key = "conductor.k", .what = "conductor absorption coefficient", .colour = &ConductorParams::k, .lo = 0, .hi = 1e4f,
     .role = ParamRole::Required, .doc = "imaginary part k of the complex index of refraction, per RGB channel"},
    {.key = "conductor.roughness", .what = "conductor roughness", .scalar = &ConductorParams::uroughness, .lo = kRough ? 1e-6f : 0.0f,
     .hi = 1, .doc = "microfacet roughness of both directions (pbrt-v4 `roughness`)"},
    {.key = "conductor.roughness", .what = "conductor roughness", .scalar = &ConductorParams::vroughness, .lo = kRough ? 1e-6f : 0.0f,
     .hi = 1, .doc = "(the same key, for the second direction)"},
    {.key = "conductor.uroughness", .what = "conductor u roughness", .scalar = &ConductorParams::uroughness, .lo = kRough ? 1e-6f : 0.0f,
     .hi = 1, .doc = "roughness along the tangent (alpha_x after remapping)"},
    {.key = "conductor.vroughness", .what = "conductor v roughness", .scalar = &ConductorParams::vroughness, .lo = kRough ? 1e-6f : 0.0f,
     .hi = 1, .doc = "roughness along the bitangent (alpha_y after remapping)"},
    {.key = "conductor.remaproughness", .what = "conductor roughness remapping", .scalar = &ConductorParams::remap,
     .lo = 0, .hi = 1, .def = 1, .doc = "1: alpha = sqrt(roughness) (pbrt-v4's default), 0: alpha = roughness"},
    {.key = "conductor.tint", .what = "conductor tint", .colour = &ConductorParams::tint, .def = 1.0f,
     .doc = "factor on the reflection (Mitsuba `specular_reflectance`; 1 = pbrt-v4)"},
};

struct Conductor {
  using Params = ConductorParams;
  static constexpr auto& kParams = kConductorParams<false>;
  static constexpr const char* kName = "R.specular-conductor";  // in effect summaries
  static constexpr const char* kTraceName = "conductor";
  static constexpr const char* kDescription = "a conductor";
  static constexpr bool kDelta = true, kAlone = true, kDirectionSource = false, kConservesEnergy = false;
  static constexpr Domain kDomain = Domain::Hemisphere;
  static constexpr std::array<int, 0> kMtlIllum{};  // no MTL illumination model
  static bool present(const Params& p) { return p.smooth(); }

  V3 eta, k, tint;
  Conductor(const Params& p, const BsdfContext& c) : eta(p.eta.eval(c.at)), k(p.k.eval(c.at)), tint(p.tint.eval(c.at)) {}

  template <class Draw>
  bool sample(V3 wo, Draw&, LobeSample& s) const {
    s.wi = {-wo.x, -wo.y, wo.z};
    s.weight = frComplex(wo.z, eta, k) * tint;  // f = F tint / |cos|, pdf 1
    s.delta = true;
    return true;
  }
};

struct RoughConductor {
  using Params = ConductorParams;
  static constexpr auto& kParams = kConductorParams<true>;
  static constexpr const char* kName = "R.glossy-conductor";  // in effect summaries
  static constexpr const char* kTraceName = "rough conductor";
  static constexpr const char* kDescription = "a rough conductor";
  static constexpr bool kDelta = false, kAlone = true, kDirectionSource = false, kConservesEnergy = false;
  static constexpr Domain kDomain = Domain::Hemisphere;
  static constexpr std::array<int, 0> kMtlIllum{};  // no MTL illumination model
  static bool present(const Params& p) { return !p.smooth(); }

  bxdf::Conductor b;
  V3 tint;
  RoughConductor(const Params& p, const BsdfContext& c)
      : b{p.distribution(c.at), p.eta.eval(c.at), p.k.eval(c.at)}, tint(p.tint.eval(c.at)) {}

  template <class Draw>
  bool sample(V3 wo, Draw& draw, LobeSample& s) const {
    const float u0 = draw(LobeU::GlossyU), u1 = draw(LobeU::GlossyV);
    const bxdf::Sample bs = b.sample(wo, 0, u0, u1, bxdf::Mode::Radiance);
    if (!bs.valid) return false;
    s.wi = bs.wi, s.h = bs.wm, s.haveH = true, s.pdf = bs.pdf;
    return true;
  }
  // With the lobe's own sample, its half vector (normalize(wo + wi) cancels near wi = -wo).
  template <bool kPdf>
  V3 evalPdf(V3 wo, V3 wi, float pSelect, float& pdf, const LobeSample* own) const {
    if (!(wo.z > 0 && wi.z > 0)) return V3(0.0f);
    if (own) {
      if constexpr (kPdf) pdf += pSelect * b.pdfHalf(wo, own->h);
      return b.evalHalf(wo, wi, own->h) * tint;
    }
    if constexpr (kPdf) pdf += pSelect * b.pdf(wo, wi, bxdf::Mode::Radiance);
    return b.f(wo, wi, bxdf::Mode::Radiance) * tint;
  }
};

}  // namespace sph::render
