// pbrt-v4's `coateddiffuse` material: a dielectric interface (smooth or rough) over a Lambertian
// base with a homogeneous slab between them, the stochastic layered BSDF of
// renderer/lobes/layered.h (pbrt-v4 CoatedDiffuseBxDF = LayeredBxDF<DielectricBxDF, DiffuseBxDF,
// twoSided>; the lobe's traits, sample and evalPdf are CoatedLobe's). Parameters and defaults as
// pbrt-v4's (materials.cpp): reflectance 0.5, roughness 0, thickness 0.01, eta 1.5, albedo 0, g 0,
// maxdepth 10, nsamples 1, remaproughness true. The walks sample the base by cosine sampling from
// their own generator, not from the pixel's direction source.
#pragma once
#include "renderer/lobes/dielectric_bxdf.h"
#include "renderer/lobes/layered.h"
#include "renderer/lobes/lobe.h"

namespace sph::render {

struct CoatedDiffuse : CoatedLobe<bxdf::Dielectric, bxdf::Diffuse> {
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
  CoatedDiffuse(const Params& p, const BsdfContext& c)
      : CoatedLobe(bxdf::Dielectric{p.eta.eval(c.at), remappedDistribution(p.uroughness.eval(c.at),
                                                                          p.vroughness.eval(c.at), p.remap.eval(c.at))},
                   bxdf::Diffuse{p.reflectance.eval(c.at)}, p, c.at) {}
};

}  // namespace sph::render
