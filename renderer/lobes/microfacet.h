// The anisotropic Trowbridge-Reitz (GGX) microfacet distribution in pbrt-v4's conventions
// (pbrt-v4 src/pbrt/util/scattering.h, TrowbridgeReitzDistribution; PBR 4th ed., sec. 9.6):
//   D(wm) = 1 / (pi ax ay (x^2/ax^2 + y^2/ay^2 + z^2)^2)                (Trowbridge & Reitz 1975;
//           Walter, Marschner, Li, Torrance 2007, eq. 33, generalised to two roughnesses)
//   Lambda(w) = (sqrt(1 + alpha(phi)^2 tan^2 theta) - 1) / 2, alpha(phi)^2 = cos^2 ax^2 + sin^2 ay^2
//   G1 = 1 / (1 + Lambda),  G(wo, wi) = 1 / (1 + Lambda(wo) + Lambda(wi))  (height-correlated Smith)
//   D_w(wm) = G1(w) max(0, w.wm) D(wm) / |w.z|    (the distribution of visible normals)
// and sampling of D_w after Heitz 2018, "Sampling the GGX Distribution of Visible Normals",
// JCGT 7(4). Directions are in the local frame (z = the surface normal); D is even in wm.
// Below it, the Beckmann distribution as Mitsuba 3 evaluates it. Both offer the interface the
// microfacet BxDFs use: D, G, pdf (of sampleWm), sampleWm, effectivelySmooth.
#pragma once
#include <algorithm>
#include <cmath>

#include "renderer/vecmath.h"

namespace sph::render {

struct TrowbridgeReitz {
  float ax = 1, ay = 1;
  static constexpr const char* kName = "Trowbridge-Reitz";

  TrowbridgeReitz() = default;
  TrowbridgeReitz(float alphaX, float alphaY) : ax(alphaX), ay(alphaY) {}

  // pbrt-v4's `remaproughness` mapping from a user roughness to alpha.
  static float roughnessToAlpha(float roughness) { return std::sqrt(roughness); }
  // pbrt-v4 treats alpha < 1e-3 as a perfectly smooth (specular) surface.
  bool effectivelySmooth() const { return std::min(ax, ay) < 1e-3f; }

  // The homogeneous form of D has no tan(theta) or cos^4(theta) factor, so it stays finite up to
  // z = 0 (pbrt-v4 returns 0 once cos^4 < 1e-16; the two differ only on a set of measure < 1e-8).
  float D(V3 wm) const {
    const float s = sq(wm.x / ax) + sq(wm.y / ay) + sq(wm.z);
    if (!(s > 0)) return 0;
    return 1.0f / (kPi * ax * ay * s * s);
  }
  // (sqrt(1 + t) - 1) / 2 written as t / (2 (1 + sqrt(1 + t))): no cancellation for small t.
  // w.z = 0 gives 0 as in pbrt-v4 (only an exactly grazing direction).
  float lambda(V3 w) const {
    if (w.z == 0) return 0;
    const float t = (sq(w.x * ax) + sq(w.y * ay)) / sq(w.z);
    if (std::isinf(t)) return INFINITY;
    return t / (2.0f * (1.0f + std::sqrt(1.0f + t)));
  }
  float G1(V3 w) const { return 1.0f / (1.0f + lambda(w)); }
  float G(V3 wo, V3 wi) const { return 1.0f / (1.0f + lambda(wo) + lambda(wi)); }
  // Density of visible normals D_w(wm) (a density over wm's solid angle).
  float visibleD(V3 w, V3 wm) const { return w.z == 0 ? 0 : G1(w) * std::max(0.0f, dot(w, wm)) * D(wm) / std::fabs(w.z); }
  // Density of sampleWm(w, u) at an upper-hemisphere wm (w on either side).
  float pdf(V3 w, V3 wm) const { return w.z == 0 ? 0 : G1(w) * std::fabs(dot(w, wm)) * D(wm) / std::fabs(w.z); }

  // A visible normal for w (Heitz 2018, listing 1; u in [0, 1)^2): stretch w to the unit-roughness
  // configuration, sample the projected hemisphere there, unstretch. The normal is always in the
  // upper hemisphere (pbrt-v4): for w below the surface it is a normal visible from -w.
  V3 sampleWm(V3 w, float u0, float u1) const {
    V3 wh = normalize(V3(ax * w.x, ay * w.y, w.z));
    if (wh.z < 0) wh = -wh;
    const V3 t1 = wh.z < 0.99999f ? normalize(V3(-wh.y, wh.x, 0.0f)) : V3(1.0f, 0.0f, 0.0f);
    const V3 t2 = cross(wh, t1);
    // Uniform point on the disk (polar), then the warp that leaves the projected area of the
    // half-hemisphere seen from wh uniform.
    const float r = std::sqrt(u0), phi = 2.0f * kPi * u1;
    const float px = r * std::cos(phi);
    float py = r * std::sin(phi);
    const float h = std::sqrt(std::max(0.0f, 1.0f - px * px));
    const float s = 0.5f * (1.0f + wh.z);
    py = (1.0f - s) * h + s * py;
    const float pz = std::sqrt(std::max(0.0f, 1.0f - px * px - py * py));
    const V3 nh = px * t1 + py * t2 + pz * wh;
    return normalize(V3(ax * nh.x, ay * nh.y, std::max(1e-6f, nh.z)));
  }

 private:
  static float sq(float x) { return x * x; }
};

// The anisotropic Beckmann distribution in Mitsuba 3's form (include/mitsuba/render/microfacet.h,
// MicrofacetType::Beckmann; Walter, Marschner, Li, Torrance 2007, eqs. 25-28):
//   D(wm) = exp(-(x^2/ax^2 + y^2/ay^2) / z^2) / (pi ax ay z^4)
//   G1(w) = Smith's Beckmann masking by Walter et al.'s rational approximation (< 0.35 % error):
//           a = |w.z| / sqrt(ax^2 w.x^2 + ay^2 w.y^2); 1 for a >= 1.6, else
//           (3.535 a + 2.181 a^2) / (1 + 2.276 a + 2.577 a^2)
//   G(wo, wi) = G1(wo) G1(wi)   (Mitsuba's separable masking-shadowing)
// Normals are drawn from D(wm) cos(theta_m) (Mitsuba's sampling without visible normals), so
// pdf(w, wm) = D(wm) |wm.z| for every w; Mitsuba's visible-normal sampling draws the same
// distribution of reflected light with less noise (same expected image).
struct Beckmann {
  float ax = 1, ay = 1;
  static constexpr const char* kName = "Beckmann";

  Beckmann() = default;
  Beckmann(float alphaX, float alphaY) : ax(alphaX), ay(alphaY) {}

  bool effectivelySmooth() const { return std::min(ax, ay) < 1e-3f; }

  float D(V3 wm) const {
    const float z2 = wm.z * wm.z;
    if (!(z2 > 0)) return 0;
    const float d = std::exp(-(sq(wm.x / ax) + sq(wm.y / ay)) / z2) / (kPi * ax * ay * z2 * z2);
    return d * std::fabs(wm.z) > 1e-20f ? d : 0.0f;  // Mitsuba's guard against denormal densities
  }
  float G1(V3 w) const {
    const float xy = sq(ax * w.x) + sq(ay * w.y);
    if (xy == 0) return 1;  // normal incidence: no masking
    const float a = std::fabs(w.z) / std::sqrt(xy);
    if (a >= 1.6f) return 1;
    return (3.535f * a + 2.181f * a * a) / (1.0f + 2.276f * a + 2.577f * a * a);
  }
  float G(V3 wo, V3 wi) const { return G1(wo) * G1(wi); }
  float pdf(V3, V3 wm) const { return D(wm) * std::fabs(wm.z); }

  // Mitsuba's inversion: the azimuth from u1 (stretched by ay / ax when anisotropic), then
  // tan^2 theta = -alpha(phi)^2 log(1 - u0).
  V3 sampleWm(V3, float u0, float u1) const {
    float sinPhi, cosPhi, alpha2;
    if (ax == ay) {
      sinPhi = std::sin(2.0f * kPi * u1), cosPhi = std::cos(2.0f * kPi * u1);
      alpha2 = ax * ax;
    } else {
      const float t = ay / ax * std::tan(2.0f * kPi * u1);
      cosPhi = std::copysign(1.0f / std::sqrt(t * t + 1.0f), std::fabs(u1 - 0.5f) - 0.25f);
      sinPhi = cosPhi * t;
      alpha2 = 1.0f / (sq(cosPhi / ax) + sq(sinPhi / ay));
    }
    const float cosTheta = 1.0f / std::sqrt(1.0f - alpha2 * std::log1p(-u0));
    const float sinTheta = std::sqrt(std::max(0.0f, 1.0f - cosTheta * cosTheta));
    return {cosPhi * sinTheta, sinPhi * sinTheta, cosTheta};
  }

 private:
  static float sq(float x) { return x * x; }
};

}  // namespace sph::render
