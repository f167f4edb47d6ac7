// Perfect mirror: wi = reflection of wo, weight = the mirror colour (the Bsdf divides by the
// probability of choosing the lobe).
#pragma once
#include "renderer/lobes/lobe.h"

namespace sph::render {

struct Mirror {
  struct Params {
    Param<V3> reflectance;
  };
  static constexpr ParamSpec<Params> kParams[] = {
      {.key = "mirror", .what = "mirror", .colour = &Params::reflectance, .role = ParamRole::Presence,
       .energy = true, .mtlKey = "Ks", .doc = "mirror reflectance"},
  };
  static constexpr const char* kName = "R.specular";  // in effect summaries
  static constexpr const char* kTraceName = "mirror";
  static constexpr const char* kDescription = "a mirror lobe";
  static constexpr bool kDelta = true, kAlone = false, kDirectionSource = false, kConservesEnergy = true;
  static constexpr Domain kDomain = Domain::Hemisphere;
  static constexpr int kMtlIllum[] = {3, 5};
  static bool present(const Params& p) { return !isBlack(p.reflectance.value); }
  static float selectWeight(const Params& p) { return colourWeight(p.reflectance.value); }

  V3 rho;
  Mirror(const Params& p, const BsdfContext& c) : rho(p.reflectance.eval(c.at)) {}

  template <class Draw>
  bool sample(V3 wo, Draw&, LobeSample& s) const {
    s.wi = {-wo.x, -wo.y, wo.z};
    s.weight = rho;
    s.delta = true;
    return true;
  }
};

}  // namespace sph::render
