// Driver of the BSDF lobe tests: samples and evaluates the renderer's lobe types (renderer/bsdf.h)
// directly, as the path tracer does at a surface point, plus independent reference formulas in
// double precision.
//
// Local frame = the shading frame: z along the normal on the viewer's side, so the incident
// direction is wo = (sin t, 0, cos t). `front`: the viewer is on the side the geometric normal
// points to (outside); it matters for the dielectric (which side is inside).
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "renderer/bsdf.h"
#include "samplers/vec3.h"

namespace sph::test::verification {
using Vec3 = sph::Vec3;
using Rgb = std::array<double, 3>;

// Incident direction in the local frame: (sqrt(1 - c^2), 0, c).
Vec3 incident(double cosTheta);

// One sample of a Bsdf, as the path tracer takes it.
struct LobeDraw {
  enum Kind { None, Diffuse, Glossy, Mirror, Reflect, Refract } kind = None;  // None: absorbed / no sample
  Vec3 wiLocal{};   // the sampled direction (float, widened)
  double pdf = 0;   // non-delta: the pdf the estimator divides by
  Rgb weight{};     // f |cos| / pdf, or the delta lobe's weight
  bool haveH = false;
  Vec3 hLocal{};    // glossy: the half vector wi was made from
  double fresnel = -1;  // dielectric: F
};

struct DrawSettings {
  std::string method = "cosine";  // direction sampler of the diffuse lobes
  std::string rng = "pcg32";
  bool front = true;
};

// `total` samples of the material's Bsdf for the incident direction wo (rounded to float), in
// point sets of `chunk` samples (chunk k: the direction source of one pixel with seed seedBase + k,
// with its own random slot offset and permutation, as pixels are in a render); the other random
// numbers are hashed from (seed, chunk, sample).
std::vector<LobeDraw> drawMany(const render::Material& material, const Vec3& wo, const DrawSettings& ds, int64_t total,
                               int chunk, uint64_t seedBase);

// f (non-delta lobes) and the Bsdf's pdf of sampling wi, as the path tracer evaluates them for
// next-event estimation.
struct Evaluation {
  Rgb f{};
  double pdf = 0;
};
Evaluation evaluate(const render::Material& material, const Vec3& wo, const Vec3& wi, const DrawSettings& ds);

// The direction rounded to float as the renderer holds it, widened to double.
Vec3 asFloat(const Vec3& v);

// --- Independent reference formulas (double precision) -------------------------------------
// GGX / Trowbridge-Reitz normal distribution and the separable Smith shadowing term, Walter,
// Marschner, Li, Torrance 2007, "Microfacet Models for Refraction through Rough Surfaces",
// eqs. 33 and 34 (alpha as given, no roughness^2 remapping, as docs/renderer.md states).
double ggxD(double cosH, double alpha);
double ggxG1(double cosV, double alpha);
// f of the glossy lobe without colour (the renderer has no Fresnel term on it): D G1 G1 / (4 |cos o| |cos i|).
double ggxF(const Vec3& wo, const Vec3& wi, double alpha);
// Density of sampling D(h) cos(theta_h) and reflecting wo about h: D cos_h / (4 |wo.h|) for wi
// above the surface (Walter et al. eq. 38 with the reflection Jacobian, eq. 14).
double ggxPdf(const Vec3& wo, const Vec3& wi, double alpha);
// The same pdf from the half vector the direction was sampled from. At grazing incidence, when wi is
// close to -wo, h = normalize(wo + wi) cancels: a float wi (error ~6e-8) no longer determines h, so
// the reference must come from the sampled h itself.
double ggxPdfFromHalf(const Vec3& wo, const Vec3& h, double alpha);
// Unpolarised Fresnel reflectance of a smooth dielectric from the Fresnel equations
// (Born & Wolf, Principles of Optics, sec. 1.5.2), eta = n_incident / n_transmitted; 1 on TIR.
double fresnelDielectric(double cosI, double eta);

// Rotation that maps `axis` to +z (for chi-square histograms centred on a lobe's peak).
struct Rotation {
  Vec3 x, y, z;
  explicit Rotation(const Vec3& axis);
  Vec3 apply(const Vec3& v) const { return {dot(v, x), dot(v, y), dot(v, z)}; }
  Vec3 inverse(const Vec3& v) const { return v.x * x + v.y * y + v.z * z; }
};

// Two-sided standard-normal quantile z with P(|Z| > z) = p.
double normalQuantileTwoSided(double p);

}  // namespace sph::test::verification
