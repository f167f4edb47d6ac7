#include "lobe_harness.h"

#include <boost/math/special_functions/erf.hpp>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <stdexcept>

namespace sph::lobe {

namespace {
constexpr double kPi = 3.14159265358979323846;
render::V3 toV3(const Vec3& v) { return {float(v.x), float(v.y), float(v.z)}; }
}  // namespace

Vec3 incident(double c) { return {std::sqrt(std::max(0.0, 1 - c * c)), 0, c}; }
Vec3 toLocal(const Vec3& w, bool back) { return back ? Vec3{w.x, -w.y, -w.z} : w; }
Vec3 toWorld(const Vec3& l, bool back) { return back ? Vec3{l.x, -l.y, -l.z} : l; }

std::shared_ptr<render::Scene> makeScene(const LobeSetup& s) {
  auto scene = std::make_shared<render::Scene>();
  scene->path = "lobe-test";
  scene->width = scene->height = 1;
  render::Material m = s.material;
  m.name = "tested";
  m.finalize();
  scene->materials.push_back(m);
  render::Material black;
  black.name = "black";
  black.finalize();
  scene->materials.push_back(black);

  // Quad of half-size 1 in z = 0, counter-clockwise seen from +z: geometric normal +z.
  render::Mesh quad;
  quad.name = "surface";
  quad.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  quad.indices = {0, 1, 2, 0, 2, 3};
  quad.materials = {0, 0};
  scene->meshes.push_back(quad);
  if (s.enclosure) scene->spheres.push_back({render::V3(0.f), kEnclosureRadius, 1});
  scene->pointLights = s.pointLights;

  const bool custom = s.view.x != 0 || s.view.y != 0 || s.view.z != 0;
  const Vec3 camWorld = toWorld(custom ? normalize(s.view) : incident(s.cosTheta), s.back);
  scene->camera.position = toV3(camWorld);
  scene->camera.lookAt = render::V3(0.f);
  // Any up vector not parallel to the view direction (in-plane views: perpendicular to them).
  scene->camera.up = camWorld.y == 0 || std::fabs(camWorld.z) >= 0.9 ? render::V3{0, 1, 0} : render::V3{0, 0, 1};
  scene->camera.fovDeg = 1e-8f;  // every pixel sample sees the same direction to float precision
  scene->build();
  return scene;
}

Vec3 viewLocal(const render::Scene& scene, bool back) {
  const auto p = scene.camera.position;
  return toLocal(normalize(Vec3{p.x, p.y, p.z}), back);
}

Vec3 outgoingLocal(const render::Scene&, const TracedSample& t, bool back) {
  return toLocal(normalize(t.p1 - t.p0), back);
}

double outgoingTolerance(const render::Scene& scene) {
  // Ray origins are moved along the normal by at most scale * 2^-16 (renderer/vecmath.h,
  // offsetRayOrigin, near-zero branch; scale <= the scene's largest coordinate), which tilts the
  // measured direction by at most that over the enclosure radius; plus the 6-digit printing.
  return double(scene.sceneScale) * 0x1.0p-16 / double(kEnclosureRadius) + 2e-6;
}

std::vector<TracedSample> parseTrace(const std::string& text) {
  std::vector<TracedSample> out;
  std::istringstream in(text);
  std::string line;
  TracedSample* cur = nullptr;
  while (std::getline(in, line)) {
    const size_t b = line.find_first_not_of(' ');
    if (b == std::string::npos) continue;
    const char* s = line.c_str() + b;
    int depth = 0, idx = 0, xx = 0, yy = 0;
    if (std::sscanf(s, "pixel (%d, %d) sample %d:", &xx, &yy, &idx) == 3) {
      out.emplace_back();
      cur = &out.back();
      continue;
    }
    if (!cur) throw std::runtime_error("trace line before the first sample: " + line);
    if (std::sscanf(s, "depth %d:", &depth) == 1) {
      const char* h = std::strstr(s, ": hit '");
      if (!h) continue;  // miss
      const char* at = std::strstr(h, "' at (");
      if (!at) throw std::runtime_error("unparsed hit line: " + line);
      Vec3 p;
      double t;
      char face[16] = {0};
      Rgb beta;
      if (std::sscanf(at, "' at (%lf %lf %lf) t=%lf, %15s face, beta=(%lf %lf %lf)", &p.x, &p.y, &p.z, &t, face,
                      &beta[0], &beta[1], &beta[2]) != 8)
        throw std::runtime_error("unparsed hit line: " + line);
      if (depth == 0) {
        cur->hit0 = true, cur->p0 = p, cur->front0 = std::strcmp(face, "front") == 0;
      } else if (depth == 1) {
        cur->hit1 = true, cur->p1 = p, cur->beta1 = beta;
      }
      continue;
    }
    char lobe[16] = {0};
    Vec3 w;
    double pdf;
    Rgb wt;
    if (std::sscanf(s, "%15s lobe: wi_local=(%lf %lf %lf) pdf=%lf weight=(%lf %lf %lf)", lobe, &w.x, &w.y, &w.z, &pdf,
                    &wt[0], &wt[1], &wt[2]) == 8) {
      cur->kind = std::strcmp(lobe, "diffuse") == 0 ? TracedSample::Diffuse : TracedSample::Glossy;
      cur->wiLocal = w, cur->pdf = pdf, cur->weight = wt;
      continue;
    }
    if (std::sscanf(s, "sampled half vector h_local=(%lf %lf %lf)", &w.x, &w.y, &w.z) == 3) {
      cur->haveH = true, cur->hLocal = w;
      continue;
    }
    if (std::strncmp(s, "mirror lobe", 11) == 0) {
      cur->kind = TracedSample::Mirror;
      continue;
    }
    double F;
    char what[16] = {0};
    if (std::sscanf(s, "dielectric: F=%lf, %15s", &F, what) == 2) {
      cur->fresnel = F;
      cur->kind = std::strcmp(what, "reflect") == 0 ? TracedSample::Reflect : TracedSample::Refract;
      continue;
    }
    size_t li;
    double pl, pb, mw;
    Rgb c;
    if (std::sscanf(s, "NEE light %zu: pdfL=%lf pdfB=%lf weight=%lf contribution=(%lf %lf %lf)", &li, &pl, &pb, &mw,
                    &c[0], &c[1], &c[2]) == 7) {
      cur->nee = true, cur->neePdfL = pl, cur->neePdfB = pb, cur->neeMis = mw, cur->neeContribution = c;
      continue;
    }
    Rgb L;
    if (std::sscanf(s, "=> L = (%lf %lf %lf)", &L[0], &L[1], &L[2]) == 3) {
      cur->L = L;
      cur->finiteL = std::isfinite(L[0]) && std::isfinite(L[1]) && std::isfinite(L[2]) &&
                     std::strstr(s, "NON-FINITE") == nullptr;
      continue;
    }
  }
  return out;
}

std::vector<TracedSample> traceOnce(const render::Scene& scene, const TraceSettings& ts, int spp, uint64_t seed) {
  render::RenderSettings st;
  st.sampler = ts.method;
  st.rng = ts.rng;
  st.spp = spp;
  st.seed = seed;
  st.threads = 1;
  st.maxDepth = ts.maxDepth;
  st.integrator = render::parseIntegrator(ts.integrator);
  st.width = st.height = 1;
  st.debugX = st.debugY = 0;
  const render::RenderOutput out = render::render(scene, st);
  auto samples = parseTrace(out.debugTrace);
  if (int(samples.size()) != spp)
    throw std::runtime_error("trace has " + std::to_string(samples.size()) + " samples, expected " + std::to_string(spp));
  return samples;
}

std::vector<TracedSample> traceMany(const render::Scene& scene, const TraceSettings& ts, int64_t total, int chunk,
                                    uint64_t seedBase) {
  std::vector<TracedSample> all;
  all.reserve(size_t(total));
  for (uint64_t k = 0; int64_t(all.size()) < total; ++k) {
    const int n = int(std::min<int64_t>(chunk, total - int64_t(all.size())));
    auto part = traceOnce(scene, ts, n, seedBase + k);
    all.insert(all.end(), part.begin(), part.end());
  }
  return all;
}

double ggxD(double cosH, double alpha) {
  if (cosH <= 0) return 0;
  const double a2 = alpha * alpha, c2 = cosH * cosH, t = c2 * (a2 - 1) + 1;
  return a2 / (kPi * t * t);
}

double ggxG1(double cosV, double alpha) {
  const double c2 = cosV * cosV;
  if (c2 <= 0) return 0;
  const double tan2 = std::max(0.0, 1 - c2) / c2;
  return 2 / (1 + std::sqrt(1 + alpha * alpha * tan2));
}

double ggxF(const Vec3& wo, const Vec3& wi, double alpha) {
  if (wo.z <= 0 || wi.z <= 0) return 0;
  const Vec3 h = normalize(wo + wi);
  return ggxD(h.z, alpha) * ggxG1(wo.z, alpha) * ggxG1(wi.z, alpha) / (4 * wo.z * wi.z);
}

double ggxPdf(const Vec3& wo, const Vec3& wi, double alpha) {
  if (wo.z <= 0 || wi.z <= 0) return 0;
  const Vec3 h = normalize(wo + wi);
  return ggxD(h.z, alpha) * h.z / (4 * std::fabs(dot(wo, h)));
}

double ggxPdfFromHalf(const Vec3& wo, const Vec3& h, double alpha) {
  if (wo.z <= 0 || h.z <= 0) return 0;
  return ggxD(h.z, alpha) * h.z / (4 * std::fabs(dot(wo, h)));
}

double fresnelDielectric(double cosI, double eta) {
  const double sin2T = eta * eta * std::max(0.0, 1 - cosI * cosI);
  if (sin2T >= 1) return 1;
  const double cosT = std::sqrt(1 - sin2T);
  // Amplitude coefficients with n_t normalised to 1 and n_i = eta.
  const double rs = (eta * cosI - cosT) / (eta * cosI + cosT);
  const double rp = (eta * cosT - cosI) / (eta * cosT + cosI);
  return 0.5 * (rs * rs + rp * rp);
}

Rotation::Rotation(const Vec3& axis) {
  z = normalize(axis);
  const Vec3 helper = std::fabs(z.z) < 0.9 ? Vec3{0, 0, 1} : Vec3{1, 0, 0};
  x = normalize(cross(helper, z));
  y = cross(z, x);
}

double normalQuantileTwoSided(double p) {
  // P(|Z| > z) = erfc(z / sqrt 2).
  return std::sqrt(2.0) * boost::math::erfc_inv(p);
}

}  // namespace sph::lobe
