// Test support of the renderer-level physics tests: temporary scenes, finiteness checks, the
// statistics used by every comparison (Šidák-corrected thresholds, block z-tests), and
// independent re-implementations of the camera model and of the formulas an analytic
// expectation needs (Fresnel, polygon irradiance, GGX albedo).
#pragma once
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "renderer/render.h"
#include "tests/support/support.h"

namespace sph::test::physics {
using render::RenderOutput;
using render::RenderSettings;

using sph::test::support::scenePath;  // SPH_SOURCE_DIR/scenes/rel

// Writes `json` to a fresh file in a per-test temporary folder and returns its path.
std::string writeTempScene(const std::string& name, const std::string& json);

// "[a, b, c]" with full precision.
std::string jsonVec(const std::array<double, 3>& v);
// A sphere of radius 1 at the origin (material JSON object `material`) in a constant environment,
// seen from (0, 0, -4) towards the origin with a 20 degree field of view: the sphere covers every
// pixel of a square image (the corner ray passes 0.97 from the centre).
std::string sphereInEnv(const std::string& material, const std::array<double, 3>& env, int w = 16, int h = 16);
extern const std::array<double, 3> kSphereCameraPos;
constexpr double kSphereFov = 20;

RenderSettings settings(int w, int h, int spp, uint64_t seed = 1, const std::string& integrator = "mis");

// stats.nonFinite == 0 and every image and variance value finite (adds a failure otherwise).
::testing::AssertionResult allFinite(const RenderOutput& r);

// Two-sided standard-normal quantile: z with P(|Z| > z) = alpha.
double normalTwoSided(double alpha);
// Two-sided Student-t quantile with nu degrees of freedom.
double studentTwoSided(double alpha, double nu);
// Per-test level of m independent tests whose family-wise level is alphaFamily.
double sidak(double alphaFamily, double m);

// Block comparison of two renders (or of a render and a reference with its variance): each
// bs x bs block and channel gives z = (mean_a - mean_b) / sqrt(var_a + var_b), the variances of
// the block means taken from the per-pixel variance images (pixels are independent: each has its
// own random streams). A deviation up to absTol * max(1, |mean_b|) is float rounding and
// allowed; beyond it z counts the rest in standard errors, and a block with zero variance on both
// sides is an "exact failure".
struct BlockResult {
  double maxAbsZ = 0;
  int worstX = -1, worstY = -1, worstC = -1;
  double worstA = 0, worstB = 0;
  int exactFailures = 0;  // zero-variance blocks off by more than absTol
  int tests = 0;
  std::string describe() const;
};
struct RefImage {
  int w = 0, h = 0;
  std::vector<double> mean, var;  // 3 per pixel
  // Of a footprint reference: the variance of the value over the pixel footprint (one sample).
  std::vector<double> sampleVar;
};
RefImage toRef(const RenderOutput& r);
// The render as a RefImage whose per-pixel variance is at least ref.sampleVar / spp: by the law of
// total variance one sample of a pixel varies at least as much as its expectation over the
// pixel footprint, and this floor keeps the z-test valid where the render's own variance
// estimate misses rare events (a pixel whose footprint grazes an edge it hit in no sample).
RefImage toRefWithFloor(const RenderOutput& r, const RefImage& ref, int spp);
// Reference image of a closed-form value f(px, py) averaged over each pixel footprint (k x k
// stratified jittered samples).
RefImage footprintImage(int w, int h, int k, const std::function<std::array<double, 3>(double, double)>& f);
BlockResult compareBlocks(const RefImage& a, const RefImage& b, int bs, double absTol);

// The renderer's pinhole camera (documented in render.h's contract: vertical fov, image x to the
// right of the view direction, y down): the unit direction through image point (x + u, y + v).
struct Camera {
  std::array<double, 3> pos, fwd, right, up;
  double tanHalf, aspect;
  int w, h;
  Camera(std::array<double, 3> position, std::array<double, 3> lookAt, std::array<double, 3> upHint,
         double fovDeg, int w, int h);
  std::array<double, 3> dir(double px, double py) const;
};

// Unpolarised Fresnel reflectance of a smooth dielectric (Hecht, Optics, 4th ed., eq. 4.42-4.43);
// eta = n_incident / n_transmitted; 1 on total internal reflection.
double fresnel(double cosI, double eta);

// Cosine-weighted (projected) solid angle of a planar polygon seen from point p with normal n,
// clipped to nothing: the polygon must lie wholly above p's tangent plane (Lambert's formula,
// e.g. Arvo 1994, "The irradiance Jacobian for partially occluded polyhedral sources").
double projectedSolidAngle(const std::array<double, 3>& p, const std::array<double, 3>& n,
                           const std::vector<std::array<double, 3>>& poly);

// Directional albedo of the renderer's glossy lobe model, GGX D with the separable Smith G1 of
// Walter et al. 2007 and no Fresnel term: A(mu) = integral of f cos over the hemisphere,
// computed by a deterministic quadrature over the half-vector (n x n midpoint grid in the
// variables where D(h) cos(theta_h) is uniform).
double ggxAlbedo(double mu, double alpha, int n = 512);

// Pixel-footprint average of f over a stratified jittered k x k grid (fixed seed): mean and the
// (conservative, i.i.d.) variance of that mean.
struct FootprintMean {
  double mean[3] = {0, 0, 0}, var[3] = {0, 0, 0}, sampleVar[3] = {0, 0, 0};
};
FootprintMean footprint(int x, int y, int k, const std::function<std::array<double, 3>(double, double)>& f);

}  // namespace sph::test::physics
