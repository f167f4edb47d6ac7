// Diffuse transmission with optional Lambertian reflection: f = R / pi above, T / pi below (the
// BTDF does not depend on which side is inside); directions from the sampler method over the
// whole sphere. A material with 'diffuse' and 'translucent' has this one lobe, not a Lambert
// lobe besides it.
#pragma once
#include "renderer/lobes/lambert.h"
#include "renderer/lobes/lobe.h"

namespace sph::render {

struct DiffuseTransmission {
  struct Params {
    Param<V3> reflectance, transmittance;
  };
  static constexpr ParamSpec<Params> kParams[] = {
      {.key = "diffuse", .what = "diffuse", .colour = &Params::reflectance, .energy = true, .mtlKey = "Kd",
       .doc = "reflectance R above the surface (f = R / pi)"},
      {.key = "translucent", .what = "translucent", .colour = &Params::transmittance, .role = ParamRole::Presence,
       .energy = true, .doc = "transmittance T below the surface (f = T / pi)"},
  };
  static constexpr const char* kName = "T.diffuse";  // in effect summaries
  static constexpr const char* kTraceName = "diffuse";
  static constexpr const char* kDescription = "a diffuse transmission lobe";
  static constexpr bool kDelta = false, kAlone = false, kDirectionSource = true, kConservesEnergy = true;
  static constexpr Domain kDomain = Domain::Sphere;
  static constexpr std::span<const int> kMtlIllum{};  // no MTL illumination model means it
  using Replaces = Lambert;
  static bool present(const Params& p) { return !isBlack(p.transmittance.value); }
  static float selectWeight(const Params& p) {
    return colourWeight(p.reflectance.value) + colourWeight(p.transmittance.value);
  }

  V3 r, t;
  const Method* method;
  DiffuseTransmission(const Params& p, const BsdfContext& c)
      : r(p.reflectance.eval(c.at)), t(p.transmittance.eval(c.at)), method(c.method) {}

  template <class Draw>
  [[gnu::always_inline]] bool sample(V3, Draw& draw, LobeSample& s) const {
    return drawByMethod<kDomain>(draw, s);
  }
  template <bool kPdf>
  [[gnu::always_inline]] V3 evalPdf(V3, V3 wi, float pSelect, float& pdf, const LobeSample* own) const {
    if constexpr (kPdf) pdf += pSelect * methodPdf<kDomain>(method, wi, own);
    return wi.z > 0 ? r * kInvPi : t * kInvPi;
  }
};

}  // namespace sph::render
