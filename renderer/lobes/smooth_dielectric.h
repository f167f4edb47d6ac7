// Smooth dielectric: reflection chosen with probability F (Fresnel), so the weight is 1 for
// reflection and tint (etaI/etaT)^2 for refraction (radiance scaling on crossing the interface).
#pragma once
#include "renderer/lobes/lobe.h"

namespace sph::render {

struct SmoothDielectric {
  struct Params {
    Param<float> ior;
    Param<V3> tint, reflectionTint;
  };
  static constexpr ParamSpec<Params> kParams[] = {
      {.key = "ior", .what = "index of refraction", .scalar = &Params::ior, .lo = 0.25f, .hi = 4.0f, .def = 1.5f,
       .role = ParamRole::Presence, .mtlKey = "Ni", .doc = "index of refraction of the inside (the side the geometric normal points away from)"},
      {.key = "tint", .what = "tint", .colour = &Params::tint, .def = 1.0f, .mtlKey = "Tf",
       .doc = "colour of refraction"},
      {.key = "reflection_tint", .what = "reflection tint", .colour = &Params::reflectionTint, .def = 1.0f,
       .doc = "factor on the reflection (Mitsuba `specular_reflectance`; 1 = pbrt-v4)"},
  };
  static constexpr const char* kName = "RT.specular";  // in effect summaries
  static constexpr const char* kTraceName = "dielectric";
  static constexpr const char* kDescription = "a smooth dielectric";
  // Energy is conserved, but the weights carry radiance: refraction scales it by (etaI/etaT)^2, so
  // the mean weight seen from outside is below 1 (test_lobe_delta.cpp checks the weights exactly).
  static constexpr bool kDelta = true, kAlone = true, kDirectionSource = false, kConservesEnergy = false;
  static constexpr Domain kDomain = Domain::Sphere;
  static constexpr int kMtlIllum[] = {4, 6, 7};

  V3 tint, reflectionTint;
  float eta;  // etaI / etaT
  SmoothDielectric(const Params& p, const BsdfContext& c) : tint(p.tint.eval(c.at)), reflectionTint(p.reflectionTint.eval(c.at)) {
    const float ior = p.ior.eval(c.at);
    eta = c.front ? 1.0f / ior : ior;
  }

  template <class Draw>
  bool sample(V3 wo, Draw& draw, LobeSample& s) const {
    float cosT;
    s.fresnel = fresnelDielectric(wo.z, eta, cosT);
    s.delta = true;
    if (draw(LobeU::Fresnel) < s.fresnel) {
      s.wi = {-wo.x, -wo.y, wo.z};
      s.weight = reflectionTint;
    } else {
      s.wi = {-eta * wo.x, -eta * wo.y, -cosT};
      s.weight = (eta * eta) * tint;
      s.transmit = true;
    }
    return true;
  }
};

}  // namespace sph::render
