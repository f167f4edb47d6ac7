// Scattering functions in pbrt-v4's general form (pbrt-v4 src/pbrt/bxdfs.h; PBR 4th ed., ch. 9):
// directions in the local frame on either side of the surface (z = the surface normal, not the
// side of wo), a transport mode, and sampling restricted to reflection or transmission. The
// renderer's lobes (the other files of renderer/lobes/) wrap them for the path tracer's frame,
// where wo.z > 0; the layered BSDF (layered.h) calls them from inside its layer, where both
// sides occur.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "renderer/vecmath.h"

namespace sph::render::bxdf {

// Radiance: wo is towards the camera (the renderer's paths). Importance: the adjoint (the layered
// BSDF's walk from the light side), which differs by the 1/eta^2 factor on refraction (Veach 1997,
// "Robust Monte Carlo Methods for Light Transport Simulation", sec. 5.2).
enum class Mode { Radiance, Importance };
constexpr Mode adjoint(Mode m) { return m == Mode::Radiance ? Mode::Importance : Mode::Radiance; }

// Which of reflection / transmission a sample may return.
enum ReflTrans : uint8_t { kReflection = 1, kTransmission = 2, kAll = 3 };

struct Sample {
  bool valid = false;
  V3 f{0.f};        // the BSDF value (specular: the weight's f, as in pbrt: F / |cos|)
  V3 wi{0.f};
  float pdf = 0;    // solid-angle density; specular: the probability of the discrete choice
  bool specular = false;
  bool reflection = true;
  float etap = 1;   // relative index along the path (transmission)
  V3 wm{0.f};       // the microfacet normal the direction came from (rough lobes)
  // The layered walk: f / pdf is the walk's throughput, but pdf is not the density of wi.
  bool pdfIsProportional = false;
};

inline bool sameHemisphere(V3 a, V3 b) { return a.z * b.z > 0; }
inline V3 reflect(V3 wo, V3 n) { return -wo + 2.0f * dot(wo, n) * n; }

// Snell refraction of wi about n (pbrt-v4 Refract): eta = n_t / n_i relative to n's side; wi
// below n flips both. False on total internal reflection; etap: the eta actually crossed.
inline bool refract(V3 wi, V3 n, float eta, float& etap, V3& wt) {
  float cosI = dot(n, wi);
  if (cosI < 0) {
    eta = 1.0f / eta;
    cosI = -cosI;
    n = -n;
  }
  const float cos2T = ((eta - 1.0f) * (eta + 1.0f) + cosI * cosI) / (eta * eta);  // see frDielectric
  if (cos2T <= 0) return false;
  const float cosT = std::sqrt(cos2T);
  // Unit in exact arithmetic; normalised because for eta << 1 (inside a dense medium) the two
  // terms are large and cancel.
  wt = normalize(-wi / eta + (cosI / eta - cosT) * n);
  etap = eta;
  return true;
}

// Lambertian reflection, cosine-weighted sampling (pbrt-v4 DiffuseBxDF): the layered BSDF's
// diffuse base. Its random numbers are the walk's own, not the renderer's direction sampler.
struct Diffuse {
  V3 r{0.f};
  bool isSpecular() const { return false; }
  V3 f(V3 wo, V3 wi, Mode) const { return sameHemisphere(wo, wi) ? r * kInvPi : V3(0.0f); }
  float pdf(V3 wo, V3 wi, Mode, ReflTrans rt = kAll) const {
    if (!(rt & kReflection) || !sameHemisphere(wo, wi)) return 0;
    return std::fabs(wi.z) * kInvPi;
  }
  Sample sample(V3 wo, float, float u0, float u1, Mode, ReflTrans rt = kAll) const {
    Sample s;
    if (!(rt & kReflection) || isBlack(r)) return s;
    // Malley's method: a uniform disk point lifted to the hemisphere.
    const float rad = std::sqrt(u0), phi = 2.0f * kPi * u1;
    const float x = rad * std::cos(phi), y = rad * std::sin(phi);
    const float z = std::sqrt(std::max(0.0f, 1.0f - x * x - y * y));
    s.wi = {x, y, wo.z < 0 ? -z : z};
    s.pdf = z * kInvPi;
    s.f = r * kInvPi;
    s.valid = s.pdf > 0;
    return s;
  }
};

}  // namespace sph::render::bxdf
