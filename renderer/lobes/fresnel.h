// Fresnel reflectance of a smooth interface for unpolarised light, in pbrt-v4's conventions
// (Pharr, Jakob, Humphreys, "Physically Based Rendering", 4th ed., sec. 9.3; pbrt-v4
// src/pbrt/util/scattering.h): `eta` is the relative index of refraction n_t / n_i of the side
// the normal points away from over the side it points to, and cosI is measured against that
// normal, so a negative cosI means light arrives from the inside (eta is then inverted).
#pragma once
#include <algorithm>
#include <cmath>
#include <complex>

#include "renderer/vecmath.h"

namespace sph::render {

// Dielectric: 1 on total internal reflection. Fresnel equations (Born & Wolf, Principles of
// Optics, sec. 1.5.2) with the transmitted side's index normalised to eta.
inline float frDielectric(float cosI, float eta) {
  cosI = std::clamp(cosI, -1.0f, 1.0f);
  if (cosI < 0) {
    eta = 1.0f / eta;
    cosI = -cosI;
  }
  // cos^2(theta_t) = 1 - (1 - cos^2(theta_i)) / eta^2, written without the cancellation of
  // 1 - sin^2 near eta = 1 and grazing incidence; <= 0 is total internal reflection.
  const float cos2T = ((eta - 1.0f) * (eta + 1.0f) + cosI * cosI) / (eta * eta);
  if (cos2T <= 0) return 1.0f;
  const float cosT = std::sqrt(cos2T);
  const float rParl = (eta * cosI - cosT) / (eta * cosI + cosT);
  const float rPerp = (cosI - eta * cosT) / (cosI + eta * cosT);
  return 0.5f * (rParl * rParl + rPerp * rPerp);
}

// Conductor: the same equations with the complex index eta + i k (Snell's law with a complex
// refracted cosine). Only the outside is lit, so cosI is clamped to [0, 1].
inline float frComplex(float cosI, std::complex<float> eta) {
  using C = std::complex<float>;
  cosI = std::clamp(cosI, 0.0f, 1.0f);
  // cos^2(theta_t) = 1 - sin^2(theta_i) / eta^2 without the cancellation (as frDielectric).
  const C cosT = std::sqrt(((eta - 1.0f) * (eta + 1.0f) + cosI * cosI) / (eta * eta));
  const C rParl = (eta * cosI - cosT) / (eta * cosI + cosT);
  const C rPerp = (C(cosI) - eta * cosT) / (C(cosI) + eta * cosT);
  return 0.5f * (std::norm(rParl) + std::norm(rPerp));
}

// Per RGB channel: eta and k are the real and imaginary parts of each channel's index.
inline V3 frComplex(float cosI, V3 eta, V3 k) {
  return {frComplex(cosI, {eta.x, k.x}), frComplex(cosI, {eta.y, k.y}), frComplex(cosI, {eta.z, k.z})};
}

}  // namespace sph::render
