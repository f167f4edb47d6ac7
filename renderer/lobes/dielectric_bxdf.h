// A dielectric interface in pbrt-v4's general form (pbrt-v4 DielectricBxDF, PBR 4th ed.,
// sec. 9.5 and 9.7): smooth (alpha < 1e-3 or eta = 1) specular reflection and refraction chosen
// by the Fresnel reflectance; rough: Walter, Marschner, Li, Torrance 2007, "Microfacet Models for
// Refraction through Rough Surfaces", with
//   the generalized half vector  wm = normalize(eta' wi + wo), faced to +z
//     (eta' = 1 for reflection, eta' = eta when wo is outside, 1/eta when inside);
//   reflection    f = D G F / (4 |cos_o cos_i|)                                (eq. 20)
//   transmission  f = D G (1 - F) |wi.wm wo.wm| / (|cos_o cos_i| (wi.wm + wo.wm/eta')^2)
//                   (eq. 21), divided by eta'^2 in radiance mode (eq. 41 and Veach 1997);
// wm sampled from the visible normals of wo, reflect or refract chosen with probability F vs 1-F.
// eta = n_inside / n_outside, the inside being the side the normal points away from (-z).
#pragma once
#include <cmath>

#include "renderer/lobes/bxdf.h"
#include "renderer/lobes/fresnel.h"
#include "renderer/lobes/microfacet.h"

namespace sph::render::bxdf {

template <class MF>
struct MicrofacetDielectric {
  float eta = 1.5f;
  MF mf;

  bool isSpecular() const { return eta == 1 || mf.effectivelySmooth(); }

  V3 f(V3 wo, V3 wi, Mode mode) const {
    V3 wm;
    float etap;
    if (isSpecular() || !halfVector(wo, wi, wm, etap)) return V3(0.0f);
    return V3(fHalf(wo, wi, wm, etap, mode));
  }

  float pdf(V3 wo, V3 wi, Mode, ReflTrans rt = kAll) const {
    V3 wm;
    float etap;
    if (isSpecular() || !halfVector(wo, wi, wm, etap)) return 0;
    return pdfHalf(wo, wi, wm, etap, rt);
  }

  // f and pdf with a known microfacet normal wm (z > 0; a sample's own): the half vector
  // recomputed from a transmitted float direction is ill-conditioned. 0 for a wm that cannot
  // produce (wo, wi).
  float fPdfHalf(V3 wo, V3 wi, V3 wm, Mode mode, float& pdf) const {
    pdf = 0;
    if (isSpecular() || wo.z == 0 || wi.z == 0) return 0;
    if (dot(wm, wi) * wi.z < 0 || dot(wm, wo) * wo.z < 0) return 0;
    const float etap = wi.z * wo.z > 0 ? 1.0f : (wo.z > 0 ? eta : 1.0f / eta);
    pdf = pdfHalf(wo, wi, wm, etap, kAll);
    return fHalf(wo, wi, wm, etap, mode);
  }

  Sample sample(V3 wo, float uc, float u0, float u1, Mode mode, ReflTrans rt = kAll) const {
    return isSpecular() ? sampleSmooth(wo, uc, mode, rt) : sampleRough(wo, uc, u0, u1, mode, rt);
  }

 private:
  static float sq(float x) { return x * x; }

  // The generalized half vector of (wo, wi) faced to +z, and eta' (1: reflection). False for
  // configurations no microfacet produces (grazing, wm on the back of wo or wi).
  bool halfVector(V3 wo, V3 wi, V3& wm, float& etap) const {
    const float cosO = wo.z, cosI = wi.z;
    if (cosI == 0 || cosO == 0) return false;
    const bool reflect = cosI * cosO > 0;
    etap = reflect ? 1.0f : (cosO > 0 ? eta : 1.0f / eta);
    wm = wi * etap + wo;
    if (dot(wm, wm) == 0) return false;
    wm = normalize(wm);
    if (wm.z < 0) wm = -wm;
    return !(dot(wm, wi) * cosI < 0 || dot(wm, wo) * cosO < 0);
  }

  float fHalf(V3 wo, V3 wi, V3 wm, float etap, Mode mode) const {
    const float F = frDielectric(dot(wo, wm), eta);
    if (etap == 1) return mf.D(wm) * mf.G(wo, wi) * F / std::fabs(4.0f * wi.z * wo.z);
    const float denom = sq(dot(wi, wm) + dot(wo, wm) / etap) * wi.z * wo.z;
    float ft = mf.D(wm) * (1.0f - F) * mf.G(wo, wi) * std::fabs(dot(wi, wm) * dot(wo, wm) / denom);
    if (mode == Mode::Radiance) ft /= sq(etap);
    return ft;
  }

  // Reflection: the visible-normal density times the reflection Jacobian 1 / (4 |wo.wm|);
  // transmission: times |wi.wm| / (wi.wm + wo.wm / eta')^2 (Walter et al. eq. 17).
  float pdfHalf(V3 wo, V3 wi, V3 wm, float etap, ReflTrans rt) const {
    const float R = frDielectric(dot(wo, wm), eta), T = 1.0f - R;
    const float pr = (rt & kReflection) ? R : 0.0f, pt = (rt & kTransmission) ? T : 0.0f;
    if (pr == 0 && pt == 0) return 0;
    if (etap == 1) return mf.pdf(wo, wm) / (4.0f * std::fabs(dot(wo, wm))) * pr / (pr + pt);
    const float dwmDwi = std::fabs(dot(wi, wm)) / sq(dot(wi, wm) + dot(wo, wm) / etap);
    return mf.pdf(wo, wm) * dwmDwi * pt / (pr + pt);
  }

  Sample sampleSmooth(V3 wo, float uc, Mode mode, ReflTrans rt) const {
    Sample s;
    const float R = frDielectric(wo.z, eta), T = 1.0f - R;
    const float pr = (rt & kReflection) ? R : 0.0f, pt = (rt & kTransmission) ? T : 0.0f;
    if ((pr == 0 && pt == 0) || wo.z == 0) return s;
    s.specular = true;
    if (uc < pr / (pr + pt)) {
      s.wi = {-wo.x, -wo.y, wo.z};
      s.f = V3(R / std::fabs(s.wi.z));
      s.pdf = pr / (pr + pt);
      s.valid = true;
      return s;
    }
    float etap;
    if (!refract(wo, V3(0.0f, 0.0f, 1.0f), eta, etap, s.wi) || s.wi.z == 0) return s;
    float ft = T / std::fabs(s.wi.z);
    if (mode == Mode::Radiance) ft /= sq(etap);
    s.f = V3(ft), s.pdf = pt / (pr + pt), s.reflection = false, s.etap = etap, s.valid = true;
    return s;
  }

  Sample sampleRough(V3 wo, float uc, float u0, float u1, Mode mode, ReflTrans rt) const {
    Sample s;
    if (wo.z == 0) return s;
    const V3 wm = mf.sampleWm(wo, u0, u1);
    const float R = frDielectric(dot(wo, wm), eta), T = 1.0f - R;
    const float pr = (rt & kReflection) ? R : 0.0f, pt = (rt & kTransmission) ? T : 0.0f;
    if (pr == 0 && pt == 0) return s;
    s.wm = wm;
    if (uc < pr / (pr + pt)) {
      s.wi = reflect(wo, wm);
      if (!sameHemisphere(wo, s.wi)) return s;
      s.pdf = mf.pdf(wo, wm) / (4.0f * std::fabs(dot(wo, wm))) * pr / (pr + pt);
      s.f = V3(mf.D(wm) * mf.G(wo, s.wi) * R / std::fabs(4.0f * s.wi.z * wo.z));
      s.valid = s.pdf > 0;
      return s;
    }
    float etap;
    if (!refract(wo, wm, eta, etap, s.wi) || sameHemisphere(wo, s.wi) || s.wi.z == 0) return s;
    const float denom = sq(dot(s.wi, wm) + dot(wo, wm) / etap);
    s.pdf = mf.pdf(wo, wm) * (std::fabs(dot(s.wi, wm)) / denom) * pt / (pr + pt);
    float ft = T * mf.D(wm) * mf.G(wo, s.wi) * std::fabs(dot(s.wi, wm) * dot(wo, wm) / (s.wi.z * wo.z * denom));
    if (mode == Mode::Radiance) ft /= sq(etap);
    s.f = V3(ft), s.reflection = false, s.etap = etap;
    s.valid = s.pdf > 0;
    return s;
  }
};

using Dielectric = MicrofacetDielectric<TrowbridgeReitz>;

}  // namespace sph::render::bxdf
