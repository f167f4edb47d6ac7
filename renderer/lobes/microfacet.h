// The anisotropic Trowbridge-Reitz (GGX) microfacet distribution in pbrt-v4's conventions
// (pbrt-v4 src/pbrt/util/scattering.h, TrowbridgeReitzDistribution; PBR 4th ed., sec. 9.6):
//   D(wm) = 1 / (pi ax ay (x^2/ax^2 + y^2/ay^2 + z^2)^2)                (Trowbridge & Reitz 1975;
//           Walter, Marschner, Li, Torrance 2007, eq. 33, generalised to two roughnesses)
//   Lambda(w) = (sqrt(1 + alpha(phi)^2 tan^2 theta) - 1) / 2, alpha(phi)^2 = cos^2 ax^2 + sin^2 ay^2
//   G1 = 1 / (1 + Lambda),  G(wo, wi) = 1 / (1 + Lambda(wo) + Lambda(wi))  (height-correlated Smith)
//   D_w(wm) = G1(w) max(0, w.wm) D(wm) / |w.z|    (the distribution of visible normals)
// and sampling of D_w after Heitz 2018, "Sampling the GGX Distribution of Visible Normals",
// JCGT 7(4). Directions are in the local frame (z = the surface normal); D is even in wm.
#pragma once
#include <algorithm>
#include <cmath>

#include "renderer/vecmath.h"

namespace sph::render {

struct TrowbridgeReitz {
  float ax = 1, ay = 1;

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

}  // namespace sph::render
