// pbrt-v4's `coatedconductor` material: a dielectric interface over a conductor base with a
// homogeneous slab between them (pbrt-v4 CoatedConductorBxDF = LayeredBxDF<DielectricBxDF,
// ConductorBxDF, twoSided>; renderer/lobes/layered.h). As in pbrt-v4 (materials.cpp) the
// conductor's eta and k are divided by the interface's eta (the base sits in the coating).
// Defaults as pbrt-v4's except the conductor's index, which has no default here (pbrt-v4 takes
// copper's spectrum): interface roughness 0, interface eta 1.5, thickness 0.01, conductor
// roughness 0, albedo 0, g 0, maxdepth 10, nsamples 1, remaproughness true.
#pragma once
#include "renderer/lobes/coated_diffuse.h"
#include "renderer/lobes/conductor_bxdf.h"

namespace sph::render {

struct CoatedConductor : CoatedLobe<bxdf::Dielectric, bxdf::Conductor> {
  struct Params {
    Param<V3> eta, k, albedo;
    Param<float> iu, iv, ieta, cu, cv, thickness, g, maxDepth, nSamples, remap;
  };
  static constexpr ParamSpec<Params> kParams[] = {
      {.key = "coatedconductor.conductor.eta", .what = "base conductor index of refraction", .colour = &Params::eta,
       .lo = 1e-4f, .hi = 1e3f, .def = 1, .role = ParamRole::Presence,
       .doc = "real part of the conductor's complex index of refraction, per RGB channel (relative to air)"},
      {.key = "coatedconductor.conductor.k", .what = "base conductor absorption", .colour = &Params::k, .lo = 0,
       .hi = 1e4f, .role = ParamRole::Required, .doc = "imaginary part of the conductor's index"},
      {.key = "coatedconductor.conductor.roughness", .what = "base conductor roughness", .scalar = &Params::cu,
       .lo = 0, .hi = 1, .doc = "microfacet roughness of the conductor, both directions"},
      {.key = "coatedconductor.conductor.roughness", .what = "base conductor roughness", .scalar = &Params::cv,
       .lo = 0, .hi = 1, .doc = "(the same key, for the second direction)"},
      {.key = "coatedconductor.conductor.uroughness", .what = "base conductor u roughness", .scalar = &Params::cu,
       .lo = 0, .hi = 1, .doc = "conductor roughness along the tangent"},
      {.key = "coatedconductor.conductor.vroughness", .what = "base conductor v roughness", .scalar = &Params::cv,
       .lo = 0, .hi = 1, .doc = "conductor roughness along the bitangent"},
      {.key = "coatedconductor.interface.roughness", .what = "coating roughness", .scalar = &Params::iu, .lo = 0,
       .hi = 1, .doc = "microfacet roughness of the coating, both directions"},
      {.key = "coatedconductor.interface.roughness", .what = "coating roughness", .scalar = &Params::iv, .lo = 0,
       .hi = 1, .doc = "(the same key, for the second direction)"},
      {.key = "coatedconductor.interface.uroughness", .what = "coating u roughness", .scalar = &Params::iu, .lo = 0,
       .hi = 1, .doc = "coating roughness along the tangent"},
      {.key = "coatedconductor.interface.vroughness", .what = "coating v roughness", .scalar = &Params::iv, .lo = 0,
       .hi = 1, .doc = "coating roughness along the bitangent"},
      {.key = "coatedconductor.interface.eta", .what = "coating index of refraction", .scalar = &Params::ieta,
       .lo = 1, .hi = 100, .def = 1.5f, .doc = "index of refraction of the coating (1: no interface)"},
      {.key = "coatedconductor.thickness", .what = "coating thickness", .scalar = &Params::thickness, .lo = 0,
       .hi = 1e3f, .def = 0.01f, .doc = "optical thickness of the slab (sigma_t = 1; absorbing unless albedo > 0)"},
      {.key = "coatedconductor.albedo", .what = "coating medium albedo", .colour = &Params::albedo,
       .doc = "single-scattering albedo of the slab (0: purely absorbing)"},
      {.key = "coatedconductor.g", .what = "coating medium asymmetry", .scalar = &Params::g, .lo = -0.999f,
       .hi = 0.999f, .doc = "Henyey-Greenstein asymmetry of the slab"},
      {.key = "coatedconductor.maxdepth", .what = "coating walk depth", .scalar = &Params::maxDepth, .lo = 1,
       .hi = 100, .def = 10, .doc = "scattering events per random walk (rounded to an integer)"},
      {.key = "coatedconductor.nsamples", .what = "coating walks", .scalar = &Params::nSamples, .lo = 1, .hi = 64,
       .def = 1, .doc = "random walks per evaluation (rounded to an integer)"},
      {.key = "coatedconductor.remaproughness", .what = "coating roughness remapping", .scalar = &Params::remap,
       .lo = 0, .hi = 1, .def = 1, .doc = "1: alpha = sqrt(roughness) for both layers (pbrt-v4's default), 0: as given"},
  };
  static constexpr const char* kName = "R.coated-conductor";  // in effect summaries
  static constexpr const char* kTraceName = "coated conductor";
  static constexpr const char* kDescription = "a coated conductor lobe";
  CoatedConductor(const Params& p, const BsdfContext& c) : CoatedLobe(top(p, c.at), base(p, c.at), p, c.at) {}

 private:
  static bxdf::Dielectric top(const Params& p, const ShadingContext& at) {
    return {p.ieta.eval(at), remappedDistribution(p.iu.eval(at), p.iv.eval(at), p.remap.eval(at))};
  }
  static bxdf::Conductor base(const Params& p, const ShadingContext& at) {
    const float ieta = p.ieta.eval(at);
    return {remappedDistribution(p.cu.eval(at), p.cv.eval(at), p.remap.eval(at)), p.eta.eval(at) / ieta, p.k.eval(at) / ieta};
  }
};

}  // namespace sph::render
