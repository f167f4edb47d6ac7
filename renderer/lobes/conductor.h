// Conductors as pbrt-v4's `conductor` material (pbrt-v4 ConductorBxDF; PBR 4th ed., sec. 9.4,
// 9.6): a complex index of refraction eta + i k per RGB channel and an anisotropic
// Trowbridge-Reitz roughness. Two lobes share the parameters (a material asks for either through
// the same keys): Conductor, the perfectly specular one (alpha < 1e-3, pbrt's effectively-smooth
// threshold), a mirror weighted by the complex Fresnel reflectance; RoughConductor, the
// Torrance-Sparrow microfacet BRDF with visible-normal sampling (renderer/lobes/conductor_bxdf.h).
#pragma once
#include <array>
#include <type_traits>

#include "renderer/lobes/conductor_bxdf.h"
#include "renderer/lobes/lobe.h"

namespace sph::render {

struct ConductorParams {
  Param<V3> eta, k, tint;
  Param<float> uroughness, vroughness, remap;
  Param<float> bu, bv;  // Beckmann roughnesses (alpha); 0: the Trowbridge-Reitz lobes
  // pbrt-v4: alpha = RoughnessToAlpha(roughness) = sqrt(roughness) unless remaproughness is false.
  TrowbridgeReitz distribution(const ShadingContext& at) const {
    float au = uroughness.eval(at), av = vroughness.eval(at);
    if (remap.eval(at) != 0) au = TrowbridgeReitz::roughnessToAlpha(au), av = TrowbridgeReitz::roughnessToAlpha(av);
    return {au, av};
  }
  Beckmann beckmann(const ShadingContext& at) const { return {bu.eval(at), bv.eval(at)}; }
  bool smooth() const { return distribution({}).effectivelySmooth(); }
  bool isBeckmann() const { return !beckmann({}).effectivelySmooth(); }
};

enum class ConductorKind { Smooth, TrowbridgeReitz, Beckmann };

// "conductor.roughness" sets both roughnesses (the key is listed twice; a later uroughness or
// vroughness overrides one of them). The conductor lobes share the keys; each rough one holds its
// own roughnesses to (0, 1] (it is present only above the smoothness threshold).
template <ConductorKind kKind>
inline constexpr ParamSpec<ConductorParams> kConductorParams[] = {
    {.key = "conductor.eta", .what = "conductor index of refraction (real part)", .colour = &ConductorParams::eta,
     .lo = 1e-4f, .hi = 1e3f, .def = 1.0f, .role = ParamRole::Presence,
     .doc = "real part eta of the complex index of refraction, per RGB channel, relative to the outside"},
    {.key = "conductor.k", .what = "conductor absorption coefficient", .colour = &ConductorParams::k, .lo = 0, .hi = 1e4f,
     .role = ParamRole::Required, .doc = "imaginary part k of the complex index of refraction, per RGB channel"},
    {.key = "conductor.roughness", .what = "conductor roughness", .scalar = &ConductorParams::uroughness,
     .lo = kKind == ConductorKind::TrowbridgeReitz ? 1e-6f : 0.0f, .hi = 1, .doc = "microfacet roughness of both directions (pbrt-v4 `roughness`)"},
    {.key = "conductor.roughness", .what = "conductor roughness", .scalar = &ConductorParams::vroughness,
     .lo = kKind == ConductorKind::TrowbridgeReitz ? 1e-6f : 0.0f, .hi = 1, .doc = "(the same key, for the second direction)"},
    {.key = "conductor.uroughness", .what = "conductor u roughness", .scalar = &ConductorParams::uroughness,
     .lo = kKind == ConductorKind::TrowbridgeReitz ? 1e-6f : 0.0f, .hi = 1, .doc = "roughness along the tangent (alpha_x after remapping)"},
    {.key = "conductor.vroughness", .what = "conductor v roughness", .scalar = &ConductorParams::vroughness,
     .lo = kKind == ConductorKind::TrowbridgeReitz ? 1e-6f : 0.0f, .hi = 1, .doc = "roughness along the bitangent (alpha_y after remapping)"},
    {.key = "conductor.remaproughness", .what = "conductor roughness remapping", .scalar = &ConductorParams::remap,
     .lo = 0, .hi = 1, .def = 1, .doc = "1: alpha = sqrt(roughness) (pbrt-v4's default), 0: alpha = roughness"},
    {.key = "conductor.beckmann.alpha", .what = "conductor Beckmann alpha", .scalar = &ConductorParams::bu,
     .lo = kKind == ConductorKind::Beckmann ? 1e-6f : 0.0f, .hi = 1,
     .doc = "Beckmann microfacet alpha of both directions, not remapped (Mitsuba 3's `distribution=\"beckmann\"`); 0: Trowbridge-Reitz"},
    {.key = "conductor.beckmann.alpha", .what = "conductor Beckmann alpha", .scalar = &ConductorParams::bv,
     .lo = kKind == ConductorKind::Beckmann ? 1e-6f : 0.0f, .hi = 1, .doc = "(the same key, for the second direction)"},
    {.key = "conductor.beckmann.alpha_u", .what = "conductor Beckmann u alpha", .scalar = &ConductorParams::bu,
     .lo = kKind == ConductorKind::Beckmann ? 1e-6f : 0.0f, .hi = 1, .doc = "Beckmann alpha along the tangent"},
    {.key = "conductor.beckmann.alpha_v", .what = "conductor Beckmann v alpha", .scalar = &ConductorParams::bv,
     .lo = kKind == ConductorKind::Beckmann ? 1e-6f : 0.0f, .hi = 1, .doc = "Beckmann alpha along the bitangent"},
    {.key = "conductor.tint", .what = "conductor tint", .colour = &ConductorParams::tint, .def = 1.0f,
     .doc = "factor on the reflection (Mitsuba `specular_reflectance`; 1 = pbrt-v4)"},
};

struct Conductor {
  using Params = ConductorParams;
  static constexpr auto& kParams = kConductorParams<ConductorKind::Smooth>;
  static constexpr const char* kName = "R.specular-conductor";  // in effect summaries
  static constexpr const char* kTraceName = "conductor";
  static constexpr const char* kDescription = "a conductor";
  static constexpr bool kDelta = true, kAlone = true, kDirectionSource = false, kConservesEnergy = false;
  static constexpr Domain kDomain = Domain::Hemisphere;
  static constexpr std::array<int, 0> kMtlIllum{};  // no MTL illumination model
  static bool present(const Params& p) { return p.smooth() && !p.isBeckmann(); }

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

// The rough conductor over microfacet distribution MF: Trowbridge-Reitz (pbrt-v4's) or Beckmann
// (Mitsuba 3's, with its separable masking; present when a Beckmann alpha is given).
template <class MF>
struct RoughConductorOf {
  static constexpr bool kBeckmann = std::is_same_v<MF, Beckmann>;
  using Params = ConductorParams;
  static constexpr auto& kParams = kConductorParams<kBeckmann ? ConductorKind::Beckmann : ConductorKind::TrowbridgeReitz>;
  static constexpr const char* kName = kBeckmann ? "R.glossy-conductor-beckmann" : "R.glossy-conductor";  // in effect summaries
  static constexpr const char* kTraceName = kBeckmann ? "rough conductor (Beckmann)" : "rough conductor";
  static constexpr const char* kDescription = kBeckmann ? "a rough Beckmann conductor" : "a rough conductor";
  static constexpr bool kDelta = false, kAlone = true, kDirectionSource = false, kConservesEnergy = false;
  static constexpr Domain kDomain = Domain::Hemisphere;
  static constexpr std::array<int, 0> kMtlIllum{};  // no MTL illumination model
  static bool present(const Params& p) { return kBeckmann ? p.isBeckmann() : !p.smooth() && !p.isBeckmann(); }

  bxdf::MicrofacetConductor<MF> b;
  V3 tint;
  RoughConductorOf(const Params& p, const BsdfContext& c)
      : b{distributionOf(p, c.at), p.eta.eval(c.at), p.k.eval(c.at)}, tint(p.tint.eval(c.at)) {}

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

 private:
  static MF distributionOf(const Params& p, const ShadingContext& at) {
    if constexpr (kBeckmann) return p.beckmann(at);
    else return p.distribution(at);
  }
};

using RoughConductor = RoughConductorOf<TrowbridgeReitz>;
using RoughConductorBeckmann = RoughConductorOf<Beckmann>;

}  // namespace sph::render
