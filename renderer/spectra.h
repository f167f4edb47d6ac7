// Spectra reduced to the renderer's linear sRGB (Rec. 709 primaries, D65 white): Planck's
// blackbody, piecewise-linear sampled spectra (pbrt-v4's "spectrum" values and .spd files) and the
// refractive index of a named glass. Method: the CIE 1931 2-degree colour matching functions by
// the multi-lobe fit of Wyman, Sloan and Shirley 2013 ("Simple Analytic Approximations to the CIE
// XYZ Color Matching Functions", JCGT 2(2)), integrated at 1 nm over 360..830 nm, then XYZ to
// linear sRGB with the matrix of IEC 61966-2-1. Emission spectra are reduced to unit luminance
// (Y = 1), as pbrt-v4 normalises every non-RGB light spectrum by its photometric power.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "renderer/vecmath.h"

namespace sph::render::spectra {

// CIE 1931 x-bar, y-bar, z-bar at wavelength nm (the fit above).
V3 cieXyz(double nm);
// Linear sRGB of CIE XYZ.
V3 xyzToLinearSrgb(V3 xyz);

// Spectral radiance of a blackbody at temperature kelvin (Planck's law; any unit: normalised).
double planck(double nm, double kelvin);
// Linear sRGB of a blackbody of the temperature, scaled to luminance Y = 1.
V3 blackbodyRgb(double kelvin);

// A spectrum sampled at increasing wavelengths, linear in between and 0 outside.
struct Sampled {
  std::vector<std::pair<double, double>> points;  // (nm, value)
  double at(double nm) const;
};
// Linear sRGB of an emission spectrum scaled to luminance Y = 1 (throws if its luminance is 0).
V3 emissionRgb(const Sampled& s);

// Refractive index at wavelength nm of a named glass of pbrt-v4's set (glass-BK7), from its
// Sellmeier coefficients; false if the name is not one of them.
bool glassIor(const std::string& name, double nm, double& ior);

// The complex refractive index eta + i k of a named metal ("Ag", "Al", "Au", "Cu"), per linear
// sRGB channel; false for other names.
bool metalEtaK(const std::string& metal, V3& eta, V3& k);

}  // namespace sph::render::spectra
