// Lambertian reflection, f = R / pi on the upper hemisphere; directions from the sampler method
// over the hemisphere, density method.pdf().
#pragma once
#include "renderer/lobes/lobe.h"

namespace sph::render {

struct Lambert {
  struct Params {
    Param<V3> reflectance;
  };
  static constexpr ParamSpec<Params> kParams[] = {
      {.key = "diffuse", .what = "diffuse", .colour = &Params::reflectance, .role = ParamRole::Presence,
       .energy = true, .mtlKey = "Kd", .doc = "Lambertian reflectance R (f = R / pi)"},
  };
  static constexpr const char* kName = "R.diffuse";  // in effect summaries
  static constexpr const char* kTraceName = "diffuse";
  static constexpr const char* kDescription = "a diffuse lobe";
  static constexpr bool kDelta = false, kAlone = false, kDirectionSource = true, kConservesEnergy = true;
  static constexpr Domain kDomain = Domain::Hemisphere;
  static constexpr int kMtlIllum[] = {0, 1, 2, 3, 5};
  static bool present(const Params& p) { return !isBlack(p.reflectance.value); }
  static float selectWeight(const Params& p) { return colourWeight(p.reflectance.value); }

  V3 r;
  const Method* method;
  Lambert(const Params& p, const BsdfContext& c) : r(p.reflectance.eval(c.at)), method(c.method) {}

  template <class Draw>
  [[gnu::always_inline]] bool sample(V3, Draw& draw, LobeSample& s) const {
    return drawByMethod<kDomain>(draw, s);
  }
  template <bool kPdf>
  [[gnu::always_inline]] V3 evalPdf(V3, V3 wi, float pSelect, float& pdf, const LobeSample* own) const {
    if constexpr (kPdf) pdf += pSelect * methodPdf<kDomain>(method, wi, own);
    return wi.z > 0 ? r * kInvPi : V3(0.0f);
  }
};

}  // namespace sph::render
