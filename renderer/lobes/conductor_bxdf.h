// A conductor in pbrt-v4's general form (pbrt-v4 ConductorBxDF, PBR 4th ed., sec. 9.4 and 9.6):
// smooth (alpha < 1e-3): a mirror with the complex Fresnel reflectance; rough: the
// Torrance-Sparrow BRDF  f = D(wm) F(|wo.wm|) G(wo, wi) / (4 |cos_o| |cos_i|), wm = the half
// vector, sampled from the visible normals of wo and reflected (Trowbridge-Reitz; Beckmann draws
// from D cos, see microfacet.h).
#pragma once
#include <cmath>

#include "renderer/lobes/bxdf.h"
#include "renderer/lobes/fresnel.h"
#include "renderer/lobes/microfacet.h"

namespace sph::render::bxdf {

template <class MF>
struct MicrofacetConductor {
  MF mf;
  V3 eta{1.f}, k{0.f};  // complex index per channel, relative to the medium above

  bool isSpecular() const { return mf.effectivelySmooth(); }

  V3 f(V3 wo, V3 wi, Mode) const {
    if (!sameHemisphere(wo, wi) || isSpecular()) return V3(0.0f);
    const float cosO = std::fabs(wo.z), cosI = std::fabs(wi.z);
    if (cosI == 0 || cosO == 0) return V3(0.0f);
    V3 wm = wi + wo;
    if (dot(wm, wm) == 0) return V3(0.0f);
    wm = normalize(wm);
    return evalHalf(wo, wi, wm);
  }
  // f with a known half vector (a sample's own: normalize(wo + wi) cancels near wi = -wo).
  V3 evalHalf(V3 wo, V3 wi, V3 wm) const {
    const V3 F = frComplex(std::fabs(dot(wo, wm)), eta, k);
    return F * (mf.D(wm) * mf.G(wo, wi) / (4.0f * std::fabs(wi.z) * std::fabs(wo.z)));
  }

  float pdf(V3 wo, V3 wi, Mode, ReflTrans rt = kAll) const {
    if (!(rt & kReflection) || !sameHemisphere(wo, wi) || isSpecular()) return 0;
    V3 wm = wo + wi;
    if (dot(wm, wm) == 0) return 0;
    wm = normalize(wm);
    if (wm.z < 0) wm = -wm;
    return pdfHalf(wo, wm);
  }
  float pdfHalf(V3 wo, V3 wm) const { return mf.pdf(wo, wm) / (4.0f * std::fabs(dot(wo, wm))); }

  Sample sample(V3 wo, float, float u0, float u1, Mode, ReflTrans rt = kAll) const {
    Sample s;
    if (!(rt & kReflection)) return s;
    if (isSpecular()) {
      s.wi = {-wo.x, -wo.y, wo.z};
      if (wo.z == 0) return s;
      s.f = frComplex(std::fabs(wo.z), eta, k) / std::fabs(wo.z);
      s.pdf = 1, s.specular = true, s.valid = true;
      return s;
    }
    if (wo.z == 0) return s;
    const V3 wm = mf.sampleWm(wo, u0, u1);
    const V3 wi = reflect(wo, wm);
    if (!sameHemisphere(wo, wi) || wi.z == 0) return s;
    s.wi = wi, s.wm = wm;
    s.pdf = pdfHalf(wo, wm);
    s.f = evalHalf(wo, wi, wm);
    s.valid = s.pdf > 0;
    return s;
  }
};

using Conductor = MicrofacetConductor<TrowbridgeReitz>;

}  // namespace sph::render::bxdf
