// Test integrands with exact integrals against the sphere, hemisphere and cosine measures.
//
// SPEC = NAME[:key=value]... with an optional axis=X/Y/Z (normalized; default 0/0/1):
//   harmonic:l=L     P_L(a.x), a degree-L spherical harmonic (zonal about the axis a)
//   vmf:kappa=K      exp(K (a.x - 1)), a von Mises-Fisher lobe
//   clamped-cos      max(0, a.x)
//   cap:h=H          1[a.x >= H], a spherical cap (visibility of a region)
//   cos-cap:h=H      max(0, x_z) 1[a.x >= H]: a light cap seen by a surface with normal +z
//   cos-ggx:alpha=A  max(0, x_z) D(a.x), D(t) = A^2 / (pi (t^2 (A^2 - 1) + 1)^2) for t > 0 (GGX-like lobe)
// Exact integrals: harmonic by Funk-Hecke (c_L P_L(a_z)); vmf on the sphere and the cap on the
// sphere in closed form; the rest are one-dimensional integrals of closed-form integrands
// (discrepancy/potentials.h: zonalIntegral), evaluated to ~1e-14.
#pragma once
#include <random>
#include <string>
#include <string_view>

#include "discrepancy/potentials.h"
#include "samplers/vec3.h"

namespace sph::quad {

enum class Family { Harmonic, Vmf, ClampedCos, Cap, CosCap, CosGgx };

struct FunctionSpec {
  Family family = Family::Harmonic;
  int l = 0;
  double kappa = 0, h = 0, alpha = 0;
  Vec3 axis{0, 0, 1};
  std::string text;  // the spec as given (without the axis)
};

// Throws std::invalid_argument naming the bad part of the spec.
FunctionSpec parseFunction(std::string_view spec);
double evaluate(const FunctionSpec& f, Vec3 x);
double exactIntegral(const FunctionSpec& f, disc::Measure mu);
// A short column name: "harmonic_l2", "vmf_kappa8", "cos-cap_h0.8", ...
std::string columnName(const FunctionSpec& f);
// Uniform random unit vector.
Vec3 randomAxis(std::mt19937_64& rng);

}  // namespace sph::quad
