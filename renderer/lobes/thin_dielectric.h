// A thin dielectric sheet (Mitsuba 3 src/bsdfs/thindielectric.cpp; pbrt-v4 ThinDielectricBxDF,
// PBR 4th ed., sec. 9.5.3): two parallel interfaces so close that the transmitted ray leaves
// undeflected (wi = -wo). The reflections between them sum in closed form: with R the Fresnel
// reflectance of one interface at |cos_o|, the sheet reflects R' = R + T^2 R / (1 - R^2) =
// 2R / (1 + R) and transmits 1 - R'. Reflection is chosen with probability R', so the weights
// are the tints alone: `thindielectric.reflectance` and `thindielectric.transmittance` (Mitsuba's
// specular_reflectance and specular_transmittance; 1 = pbrt-v4, which has neither). The sheet is
// the same seen from either side (Mitsuba and pbrt-v4 both take |cos_o| and eta as given).
#pragma once
#include <array>
#include <cmath>

#include "renderer/lobes/lobe.h"

namespace sph::render {

struct ThinDielectric {
  struct Params {
    Param<float> ior;
    Param<V3> reflectance, transmittance;
  };
  static constexpr ParamSpec<Params> kParams[] = {
      {.key = "thindielectric.ior", .what = "thin dielectric index of refraction", .scalar = &Params::ior, .lo = 0.01f,
       .hi = 100.0f, .def = 1.5f, .role = ParamRole::Presence, .doc = "index of the sheet relative to its surroundings"},
      {.key = "thindielectric.reflectance", .what = "thin dielectric reflection tint", .colour = &Params::reflectance,
       .def = 1.0f, .doc = "factor on the reflection (Mitsuba `specular_reflectance`)"},
      {.key = "thindielectric.transmittance", .what = "thin dielectric transmission tint",
       .colour = &Params::transmittance, .def = 1.0f, .doc = "factor on the transmission (Mitsuba `specular_transmittance`)"},
  };
  static constexpr const char* kName = "RT.thin-dielectric";  // in effect summaries
  static constexpr const char* kTraceName = "thin dielectric";
  static constexpr const char* kDescription = "a thin dielectric";
  // No radiance scaling (the ray leaves into the medium it came from): white tints give weight 1.
  static constexpr bool kDelta = true, kAlone = true, kDirectionSource = false, kConservesEnergy = true;
  static constexpr Domain kDomain = Domain::Sphere;
  static constexpr std::array<int, 0> kMtlIllum{};  // no MTL illumination model

  V3 reflectance, transmittance;
  float eta;  // outside over inside, as fresnelDielectric takes it
  ThinDielectric(const Params& p, const BsdfContext& c)
      : reflectance(p.reflectance.eval(c.at)), transmittance(p.transmittance.eval(c.at)), eta(1.0f / p.ior.eval(c.at)) {}

  // The sheet's reflectance R' = 2R / (1 + R) at |cos_o|.
  float sheetReflectance(float cosO) const {
    float cosT;
    const float r = fresnelDielectric(std::fabs(cosO), eta, cosT);
    return 2.0f * r / (1.0f + r);
  }

  template <class Draw>
  bool sample(V3 wo, Draw& draw, LobeSample& s) const {
    s.fresnel = sheetReflectance(wo.z);
    s.delta = true;
    if (draw(LobeU::Fresnel) < s.fresnel) {
      s.wi = {-wo.x, -wo.y, wo.z};
      s.weight = reflectance;
    } else {
      s.wi = -wo;
      s.weight = transmittance;
      s.transmit = true;
    }
    return true;
  }
};

}  // namespace sph::render
