// pbrt-v4's `coateddiffuse` material: a dielectric interface (smooth or rough) over a Lambertian
// base with a homogeneous slab between them, the stochastic layered BSDF of
// renderer/lobes/layered.h (pbrt-v4 CoatedDiffuseBxDF = LayeredBxDF<DielectricBxDF, DiffuseBxDF,
// twoSided>). Parameters and defaults as pbrt-v4's (materials.cpp): reflectance 0.5, roughness 0,
// thickness 0.01, eta 1.5, albedo 0, g 0, maxdepth 10, nsamples 1, remaproughness true.
//
// The lobe's sample is a random walk whose weight is exact for the walk; its pdf is not the
// BSDF's density, so the lobe sets its own weight (kOwnWeight) and gives the walk-independent
// pdf() estimate as the density for MIS. A walk that only met specular events (the reflection at a
// smooth coat) is a Dirac sample. The walks use their own generator (cosine sampling of the base),
// not the pixel's direction source.
#pragma once
#include <array>
#include <cmath>

#include "renderer/lobes/dielectric_bxdf.h"
#include "renderer/lobes/layered.h"
#include "renderer/lobes/lobe.h"

namespace sph::render {

// The sample / evalPdf of a lobe that wraps a two-sided layered BSDF.
template <class LayeredBsdf>
struct LayeredLobe {
  template <class Draw>
  static bool sample(const LayeredBsdf& l, V3 wo, Draw& draw, LobeSample& s) {
    const float uc = draw(LobeU::Fresnel), u0 = draw(LobeU::GlossyU), u1 = draw(LobeU::GlossyV);
    const bxdf::Sample bs = l.sample(wo, uc, u0, u1, bxdf::Mode::Radiance);
    if (!bs.valid || !(bs.wi.z > 0)) return false;  // reflection only: the bases do not transmit
    s.wi = bs.wi;
    s.weight = bs.f * (std::fabs(bs.wi.z) / bs.pdf);
    s.delta = bs.specular;
    s.pdf = bs.specular ? 0.0f : l.pdf(wo, bs.wi, bxdf::Mode::Radiance);
    return s.delta || s.pdf > 0;
  }
  template <bool kPdf>
  static V3 evalPdf(const LayeredBsdf& l, V3 wo, V3 wi, float pSelect, float& pdf) {
    if (!(wo.z > 0 && wi.z > 0)) return V3(0.0f);
    if constexpr (kPdf) pdf += pSelect * l.pdf(wo, wi, bxdf::Mode::Radiance);
    return l.f(wo, wi, bxdf::Mode::Radiance);
  }
};

inline bxdf::LayerParams layerParams(float thickness, V3 albedo, float g, float maxDepth, float nSamples) {
  bxdf::LayerParams p;
  p.thickness = thickness, p.albedo = albedo, p.g = g;
  p.maxDepth = int(std::lround(maxDepth)), p.nSamples = int(std::lround(nSamples));
  return p;
}
inline TrowbridgeReitz remappedDistribution(float u, float v, float remap) {
  if (remap != 0) u = TrowbridgeReitz::roughnessToAlpha(u), v = TrowbridgeReitz::roughnessToAlpha(v);
  return {u, v};
}

struct CoatedDiffuse {
  struct Params {
    Param<V3> reflectance, albedo;
    Param<float> uroughness, vroughness, thickness, eta, g, maxDepth, nSamples, remap;
  };
  static constexpr ParamSpec<Params> kParams[] = {
      {.key = "coateddiffuse.reflectance", .what = "coated diffuse reflectance", .colour = &Params::reflectance,
       .def = 0.5f, .role = ParamRole::Presence, .doc = "Lambertian reflectance of the base"},
      {.key = "coateddiffuse.roughness", .what = "coating roughness", .scalar = &Params::uroughness, .lo = 0, .hi = 1,
       .doc = "microfacet roughness of the coating, both directions"},
      {.key = "coateddiffuse.roughness", .what = "coating roughness", .scalar = &Params::vroughness, .lo = 0, .hi = 1,
       .doc = "(the same key, for the second direction)"},
      {.key = "coateddiffuse.uroughness", .what = "coating u roughness", .scalar = &Params::uroughness, .lo = 0,
       .hi = 1, .doc = "coating roughness along the tangent"},
      {.key = "coateddiffuse.vroughness", .what = "coating v roughness", .scalar = &Params::vroughness, .lo = 0,
       .hi = 1, .doc = "coating roughness along the bitangent"},
      {.key = "coateddiffuse.eta", .what = "coating index of refraction", .scalar = &Params::eta, .lo = 1, .hi = 100,
       .def = 1.5f, .doc = "index of refraction of the coating (1: no interface)"},
      {.key = "coateddiffuse.thickness", .what = "coating thickness", .scalar = &Params::thickness, .lo = 0,
       .hi = 1e3f, .def = 0.01f, .doc = "optical thickness of the slab (sigma_t = 1; absorbing unless albedo > 0)"},
      {.key = "coateddiffuse.albedo", .what = "coating medium albedo", .colour = &Params::albedo,
       .doc = "single-scattering albedo of the slab (0: purely absorbing)"},
      {.key = "coateddiffuse.g", .what = "coating medium asymmetry", .scalar = &Params::g, .lo = -0.999f, .hi = 0.999f,
       .doc = "Henyey-Greenstein asymmetry of the slab"},
      {.key = "coateddiffuse.maxdepth", .what = "coating walk depth", .scalar = &Params::maxDepth, .lo = 1, .hi = 100,
       .def = 10, .doc = "scattering events per random walk (rounded to an integer)"},
      {.key = "coateddiffuse.nsamples", .what = "coating walks", .scalar = &Params::nSamples, .lo = 1, .hi = 64,
       .def = 1, .doc = "random walks per evaluation (rounded to an integer)"},
      {.key = "coateddiffuse.remaproughness", .what = "coating roughness remapping", .scalar = &Params::remap,
       .lo = 0, .hi = 1, .def = 1, .doc = "1: alpha = sqrt(roughness) (pbrt-v4's default), 0: alpha = roughness"},
  };
  static constexpr const char* kName = "R.coated-diffuse";  // in effect summaries
  static constexpr const char* kTraceName = "coated diffuse";
  static constexpr const char* kDescription = "a coated diffuse lobe";
  static constexpr bool kDelta = false, kAlone = true, kDirectionSource = false, kConservesEnergy = false;
  static constexpr bool kOwnWeight = true;
  static constexpr Domain kDomain = Domain::Hemisphere;
  static constexpr std::array<int, 0> kMtlIllum{};  // no MTL illumination model

  using Bsdf = bxdf::Layered<bxdf::Dielectric, bxdf::Diffuse>;
  Bsdf l;
  CoatedDiffuse(const Params& p, const BsdfContext& c)
      : l(bxdf::Dielectric{p.eta.eval(c.at), remappedDistribution(p.uroughness.eval(c.at), p.vroughness.eval(c.at), p.remap.eval(c.at))},
          bxdf::Diffuse{p.reflectance.eval(c.at)},
          layerParams(p.thickness.eval(c.at), p.albedo.eval(c.at), p.g.eval(c.at), p.maxDepth.eval(c.at), p.nSamples.eval(c.at))) {}

  template <class Draw>
  bool sample(V3 wo, Draw& draw, LobeSample& s) const {
    return LayeredLobe<Bsdf>::sample(l, wo, draw, s);
  }
  template <bool kPdf>
  V3 evalPdf(V3 wo, V3 wi, float pSelect, float& pdf, const LobeSample*) const {
    return LayeredLobe<Bsdf>::template evalPdf<kPdf>(l, wo, wi, pSelect, pdf);
  }
};

}  // namespace sph::render
