// GGX microfacet reflection without a Fresnel term: f = rho D G1(wo) G1(wi) / (4 cos_o cos_i),
// alpha as given (no roughness^2 remapping); sampled by D(h) cos(theta_h) and reflection about h.
// Walter, Marschner, Li, Torrance 2007, "Microfacet Models for Refraction through Rough
// Surfaces": D (eq. 33), separable Smith G1 (eq. 34), sampling (eqs. 35, 36).
#pragma once
#include "renderer/lobes/lobe.h"

namespace sph::render {

inline float ggxD(float cosH, float a2) {
  const float c2 = cosH * cosH;
  const float d = c2 * (a2 - 1.0f) + 1.0f;
  return a2 / (kPi * d * d);
}
inline float ggxG1(float cosV, float a2) {
  const float c2 = cosV * cosV;
  const float tan2 = std::max(0.0f, 1.0f - c2) / c2;
  return 2.0f / (1.0f + std::sqrt(1.0f + a2 * tan2));
}

// Blinn-Phong exponent -> GGX alpha = sqrt(2 / (Ns + 2)) (Walter et al. 2007, sec. 5.2).
inline float ggxAlphaFromPhong(float ns) { return std::sqrt(2.0f / (std::max(ns, 0.0f) + 2.0f)); }

struct Ggx {
  struct Params {
    Param<V3> reflectance;
    Param<float> alpha;
  };
  static constexpr ParamSpec<Params> kParams[] = {
      {.key = "glossy", .what = "glossy", .colour = &Params::reflectance, .role = ParamRole::Presence,
       .energy = true, .mtlKey = "Ks", .doc = "microfacet reflectance rho"},
      {.key = "roughness", .what = "GGX roughness", .scalar = &Params::alpha, .lo = 1e-3f, .hi = 1.0f,
       .role = ParamRole::Required, .mtlKey = "Ns", .fromMtl = &ggxAlphaFromPhong,
       .doc = "GGX alpha, as given (no roughness^2 remapping); MTL: sqrt(2 / (Ns + 2))"},
  };
  static constexpr const char* kName = "R.glossy";  // in effect summaries
  static constexpr const char* kTraceName = "glossy";
  static constexpr const char* kDescription = "a glossy lobe";
  static constexpr bool kDelta = false, kAlone = false, kDirectionSource = false, kConservesEnergy = false;
  static constexpr Domain kDomain = Domain::Hemisphere;
  static constexpr int kMtlIllum[] = {2};
  static bool present(const Params& p) { return !isBlack(p.reflectance.value); }
  static float selectWeight(const Params& p) { return colourWeight(p.reflectance.value); }

  V3 rho;
  float a2;
  Ggx(const Params& p, const BsdfContext& c) : rho(p.reflectance.eval(c.at)) {
    const float a = p.alpha.eval(c.at);
    a2 = a * a;
  }

  template <class Draw>
  bool sample(V3 wo, Draw& draw, LobeSample& s) const {
    const float u1 = draw(LobeU::GlossyU), u2 = draw(LobeU::GlossyV);
    const float tan2 = a2 * u1 / (1.0f - u1);
    const float cosH = 1.0f / std::sqrt(1.0f + tan2), sinH = std::sqrt(std::max(0.0f, 1.0f - cosH * cosH));
    const float phi = 2 * kPi * u2;
    s.h = {sinH * std::cos(phi), sinH * std::sin(phi), cosH};
    s.haveH = true;
    s.wi = 2.0f * dot(wo, s.h) * s.h - wo;
    return true;
  }
  // The sampled half vector is used when wi came from this lobe: normalize(wo + wi) cancels when
  // wi is close to -wo (back-scattering at grazing incidence) and gives pdfs up to 49% off there.
  template <bool kPdf>
  [[gnu::always_inline]] V3 evalPdf(V3 wo, V3 wi, float pSelect, float& pdf, const LobeSample* own) const {
    if (!(wi.z > 0 && wo.z > 0)) return V3(0.0f);
    const V3 h = own ? own->h : normalize(wo + wi);
    const float D = ggxD(h.z, a2);
    const float G = ggxG1(wo.z, a2) * ggxG1(wi.z, a2);
    if constexpr (kPdf) pdf += pSelect * D * h.z / (4.0f * std::fabs(dot(wo, h)));
    return rho * (D * G / (4.0f * wo.z * wi.z));
  }
};

}  // namespace sph::render
