// Harness of the BSDF lobe tests (issue 6, "every BSDF lobe at several incident angles").
//
// The renderer's lobe code (sampling inside PathTracer::sample, evalBsdf, fresnelDielectric,
// ggxD/ggxG1) lives in an anonymous namespace of renderer/integrator.cpp and cannot be called
// from a test. The lobes are therefore observed through the renderer's public debug trace
// (RenderSettings::debugX/Y, RenderOutput::debugTrace), which prints for every sample of one pixel
// the sampled local direction, its pdf and the path weight (diffuse, glossy), the Fresnel value and
// the reflect/refract decision (dielectric), the hit points and throughputs of the next vertex, and
// the BSDF value behind next-event estimation. The scene is built directly (renderer/scene.h):
// one planar quad through the origin with normal +z, a 1x1 image, a camera at distance 1 whose
// field of view is so small (1e-8 degrees) that every sample sees the same incident direction.
//
// Local frame of the tests = the renderer's shading frame: z along the normal on the viewer's
// side, x towards the viewer's azimuth, so the incident direction is wo = (sin t, 0, cos t).
// For the quad's normal +z the renderer's frame (Duff et al. 2017) is exactly world (x, y, z) on
// the front side and (x, -y, -z) on the back side.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "renderer/render.h"
#include "renderer/scene.h"
#include "samplers/vec3.h"

namespace sph::lobe {

using Vec3 = sph::Vec3;
using Rgb = std::array<double, 3>;

constexpr float kEnclosureRadius = 1e4f;

struct LobeSetup {
  render::Material material;  // the material under test (finalize() is called by makeScene)
  double cosTheta = 1;        // cosine of the incident direction with the normal on its side
  // If non-zero: the incident (towards the viewer) direction in the local frame, overriding
  // cosTheta (for directions off the xz-plane).
  Vec3 view{0, 0, 0};
  bool back = false;          // view the quad from the side its geometric normal points away from
  // A black sphere of radius kEnclosureRadius around everything, so that delta-lobe directions end at a hit
  // point (the trace prints the next vertex only when something is hit).
  bool enclosure = false;
  std::vector<render::PointLight> pointLights;  // positions in world space
};

// Incident direction in the local frame: (sqrt(1 - c^2), 0, c).
Vec3 incident(double cosTheta);
// World <-> local frame for the side `back`.
Vec3 toLocal(const Vec3& world, bool back);
Vec3 toWorld(const Vec3& local, bool back);

std::shared_ptr<render::Scene> makeScene(const LobeSetup& s);
// The incident direction exactly as the renderer sees it (the float camera position, in double),
// in the local frame.
Vec3 viewLocal(const render::Scene& scene, bool back);
// Direction from the depth-0 hit point to the depth-1 hit point (on the enclosure), local frame,
// and the accuracy of that measurement.
Vec3 outgoingLocal(const render::Scene& scene, const struct TracedSample& t, bool back);
double outgoingTolerance(const render::Scene& scene);

// One traced sample of the pixel, parsed from the debug trace.
struct TracedSample {
  enum Kind { None, Diffuse, Glossy, Mirror, Reflect, Refract } kind = None;
  Vec3 wiLocal{};  // diffuse/glossy: the sampled direction in the shading frame
  double pdf = 0;  // diffuse/glossy: the pdf the estimator divides by
  Rgb weight{};    // diffuse/glossy: f |cos| / pdf
  bool haveH = false;
  Vec3 hLocal{};   // glossy: the half vector the direction was sampled from
  double fresnel = -1;  // dielectric: F printed by the renderer
  bool hit0 = false, hit1 = false;
  Vec3 p0{}, p1{};   // hit points of depth 0 and 1 (printed with 6 significant digits)
  bool front0 = true;
  Rgb beta1{};       // throughput when the depth-1 vertex is reached (= weight of depth 0)
  // Next-event estimation at depth 0 (delta light: contribution = f Le |cos| / pdfL).
  bool nee = false;
  double neePdfL = 0, neePdfB = 0, neeMis = 0;
  Rgb neeContribution{};
  Rgb L{};
  bool finiteL = true;
};

struct TraceSettings {
  std::string method = "cosine";
  std::string rng = "pcg32";
  std::string integrator = "bsdf";
  int maxDepth = 1;
};

// Every sample of one debug render of the 1x1 image with `spp` samples and `seed`.
std::vector<TracedSample> traceOnce(const render::Scene& scene, const TraceSettings& ts, int spp, uint64_t seed);
// `total` samples in renders of `chunk` samples each (seeds seedBase, seedBase + 1, ...): every
// chunk is an independent point set with its own random slot offset, as pixels are in a render.
std::vector<TracedSample> traceMany(const render::Scene& scene, const TraceSettings& ts, int64_t total, int chunk,
                                    uint64_t seedBase);
// Parser of a debug trace (exposed for the harness self-test).
std::vector<TracedSample> parseTrace(const std::string& text);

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

}  // namespace sph::lobe
