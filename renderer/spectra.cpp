#include "renderer/spectra.h"

#include <cmath>
#include <stdexcept>

namespace sph::render::spectra {
namespace {

// Piecewise Gaussian of the Wyman-Sloan-Shirley fit: width s1 left of the mean, s2 right of it.
double lobe(double x, double mu, double s1, double s2) {
  const double t = (x - mu) / (x < mu ? s1 : s2);
  return std::exp(-0.5 * t * t);
}

template <class F>
V3 integrateXyz(F radiance) {
  double X = 0, Y = 0, Z = 0;
  for (int nm = 360; nm <= 830; ++nm) {
    const double r = radiance(double(nm));
    const V3 c = cieXyz(double(nm));
    X += r * c.x, Y += r * c.y, Z += r * c.z;
  }
  if (!(Y > 0) || !std::isfinite(Y)) throw std::runtime_error("the spectrum has no luminance (Y = 0)");
  return {float(X / Y), 1.0f, float(Z / Y)};
}

}  // namespace

V3 cieXyz(double nm) {
  // Coefficients of the multi-lobe fit (Wyman, Sloan, Shirley 2013, eq. 2-4).
  const double x = 1.056 * lobe(nm, 599.8, 37.9, 31.0) + 0.362 * lobe(nm, 442.0, 16.0, 26.7) -
                   0.065 * lobe(nm, 501.1, 20.4, 26.2);
  const double y = 0.821 * lobe(nm, 568.8, 46.9, 40.5) + 0.286 * lobe(nm, 530.9, 16.3, 31.1);
  const double z = 1.217 * lobe(nm, 437.0, 11.8, 36.0) + 0.681 * lobe(nm, 459.0, 26.0, 13.8);
  return {float(x), float(y), float(z)};
}

V3 xyzToLinearSrgb(V3 c) {
  // IEC 61966-2-1 (sRGB), XYZ (D65) to linear RGB.
  return {3.2406f * c.x - 1.5372f * c.y - 0.4986f * c.z, -0.9689f * c.x + 1.8758f * c.y + 0.0415f * c.z,
          0.0557f * c.x - 0.2040f * c.y + 1.0570f * c.z};
}

double planck(double nm, double kelvin) {
  if (!(kelvin > 0)) return 0;
  // Planck's law with c = 299792458 m/s, h = 6.62606957e-34 J s, kB = 1.3806488e-23 J/K.
  constexpr double c = 299792458.0, h = 6.62606957e-34, kb = 1.3806488e-23;
  const double l = nm * 1e-9;
  return (2 * h * c * c) / (std::pow(l, 5) * (std::exp((h * c) / (l * kb * kelvin)) - 1));
}

V3 blackbodyRgb(double kelvin) {
  if (!(kelvin > 0) || !std::isfinite(kelvin)) throw std::runtime_error("blackbody temperature must be positive");
  return xyzToLinearSrgb(integrateXyz([&](double nm) { return planck(nm, kelvin); }));
}

double Sampled::at(double nm) const {
  if (points.empty() || nm < points.front().first || nm > points.back().first) return 0;
  for (size_t i = 1; i < points.size(); ++i)
    if (nm <= points[i].first) {
      const auto [l0, v0] = points[i - 1];
      const auto [l1, v1] = points[i];
      return l1 > l0 ? v0 + (v1 - v0) * (nm - l0) / (l1 - l0) : v1;
    }
  return points.back().second;
}

V3 emissionRgb(const Sampled& s) {
  return xyzToLinearSrgb(integrateXyz([&](double nm) { return s.at(nm); }));
}

bool glassIor(const std::string& name, double nm, double& ior) {
  // Sellmeier coefficients B1..B3, C1..C3 (um^2) of SCHOTT N-BK7 (SCHOTT optical glass data
  // sheet); pbrt-v4's other named glasses are not carried (the loader refuses them).
  struct Glass {
    const char* name;
    double b[3], c[3];
  };
  static constexpr Glass kGlasses[] = {
      {"glass-BK7", {1.03961212, 0.231792344, 1.01046945}, {0.00600069867, 0.0200179144, 103.560653}},
  };
  for (const Glass& g : kGlasses) {
    if (name != g.name) continue;
    const double l2 = (nm * 1e-3) * (nm * 1e-3);
    double n2 = 1;
    for (int i = 0; i < 3; ++i) n2 += g.b[i] * l2 / (l2 - g.c[i]);
    ior = std::sqrt(n2);
    return true;
  }
  return false;
}

// pbrt-v4's tables of measured optical constants (its spectrum.cpp Ag/Al/Au/Cu_eta and _k)
// reduced to RGB by their values at 630, 532 and 465 nm (the wavelengths of the BT.2020
// primaries: a point sample per channel, linear between the table's wavelengths; computed once
// from those tables).
bool metalEtaK(const std::string& metal, V3& eta, V3& k) {
  struct Metal {
    const char* name;
    V3 eta, k;
  };
  static constexpr Metal kMetals[] = {
      {"Ag", {0.1342f, 0.1297f, 0.1395f}, {3.9628f, 3.1942f, 2.6135f}},
      {"Al", {1.3571f, 0.8843f, 0.6605f}, {7.5878f, 6.4700f, 5.6536f}},
      {"Au", {0.1837f, 0.4573f, 1.3724f}, {3.0663f, 2.4084f, 1.8250f}},
      {"Cu", {0.2459f, 1.0723f, 1.1569f}, {3.3784f, 2.5907f, 2.4572f}},
  };
  for (const Metal& m : kMetals)
    if (metal == m.name) return eta = m.eta, k = m.k, true;
  return false;
}

}  // namespace sph::render::spectra
