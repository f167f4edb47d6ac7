// Scene finalisation: effect-set derivation, light distribution and the Embree BVH
// (triangle meshes + user geometries for analytic spheres and disks).
#include "renderer/scene.h"

#include <cstdio>
#include <cmath>
#include <stdexcept>

namespace sph::render {

namespace {

float avg(V3 c) { return (c.x + c.y + c.z) * (1.0f / 3.0f); }

void embreeError(void*, RTCError code, const char* str) {
  // Errors surface as exceptions at the call sites (rtcGetDeviceError); keep the message.
  (void)code, (void)str;
}

// Ray/sphere intersection in double with the discriminant form of Haines et al., "Precision
// Improvements for Ray/Sphere Intersection", Ray Tracing Gems (2019) ch. 7, which stays accurate
// when the sphere is small relative to its distance (scene scales up to 1e5).
bool intersectSphere(const Sphere& s, const float o[3], const float d[3], double tnear, double tfar, double& tHit) {
  const double fx = double(o[0]) - s.center.x, fy = double(o[1]) - s.center.y, fz = double(o[2]) - s.center.z;
  const double dx = d[0], dy = d[1], dz = d[2];
  const double a = dx * dx + dy * dy + dz * dz;
  const double b = -(fx * dx + fy * dy + fz * dz);  // -f.d
  const double r = s.radius;
  const double k = b / a;
  const double lx = fx + k * dx, ly = fy + k * dy, lz = fz + k * dz;  // f - (f.d/a) d
  const double disc = a * (r * r - (lx * lx + ly * ly + lz * lz));
  if (disc < 0) return false;
  const double c = fx * fx + fy * fy + fz * fz - r * r;
  const double q = b + std::copysign(std::sqrt(disc), b);
  double t0 = c / q, t1 = q / a;
  if (q == 0) t0 = t1 = 0;
  if (t0 > t1) std::swap(t0, t1);
  // A partial sphere keeps a root only where the surface is there (pbrt-v4: else the far one).
  const auto kept = [&](double t) {
    return !s.partial || s.keeps(fx + t * dx, fy + t * dy, fz + t * dz);
  };
  if (t0 > tnear && t0 < tfar && kept(t0)) { tHit = t0; return true; }
  if (t1 > tnear && t1 < tfar && kept(t1)) { tHit = t1; return true; }
  return false;
}

void sphereBounds(const RTCBoundsFunctionArguments* args) {
  const auto* scene = static_cast<const Scene*>(args->geometryUserPtr);
  const Sphere& s = scene->spheres[args->primID];
  RTCBounds* b = args->bounds_o;
  // Slightly enlarged so float rounding of centre +- radius never cuts the sphere.
  const float r = s.radius * (1.0f + 1e-6f);
  b->lower_x = s.center.x - r, b->lower_y = s.center.y - r, b->lower_z = s.center.z - r;
  b->upper_x = s.center.x + r, b->upper_y = s.center.y + r, b->upper_z = s.center.z + r;
}

void sphereIntersect(const RTCIntersectFunctionNArguments* args) {
  if (!args->valid[0]) return;
  const auto* scene = static_cast<const Scene*>(args->geometryUserPtr);
  const Sphere& s = scene->spheres[args->primID];
  auto* rh = reinterpret_cast<RTCRayHit*>(args->rayhit);  // N == 1: we only trace single rays
  const float o[3] = {rh->ray.org_x, rh->ray.org_y, rh->ray.org_z};
  const float d[3] = {rh->ray.dir_x, rh->ray.dir_y, rh->ray.dir_z};
  double t;
  if (!intersectSphere(s, o, d, rh->ray.tnear, rh->ray.tfar, t)) return;
  rh->ray.tfar = float(t);
  rh->hit.Ng_x = float(o[0] + t * d[0] - s.center.x);
  rh->hit.Ng_y = float(o[1] + t * d[1] - s.center.y);
  rh->hit.Ng_z = float(o[2] + t * d[2] - s.center.z);
  rh->hit.u = rh->hit.v = 0;
  rh->hit.primID = args->primID;
  rh->hit.geomID = args->geomID;
  rh->hit.instID[0] = args->context->instID[0];
}

void sphereOccluded(const RTCOccludedFunctionNArguments* args) {
  if (!args->valid[0]) return;
  const auto* scene = static_cast<const Scene*>(args->geometryUserPtr);
  const Sphere& s = scene->spheres[args->primID];
  auto* ray = reinterpret_cast<RTCRay*>(args->ray);
  const float o[3] = {ray->org_x, ray->org_y, ray->org_z};
  const float d[3] = {ray->dir_x, ray->dir_y, ray->dir_z};
  double t;
  if (intersectSphere(s, o, d, ray->tnear, ray->tfar, t)) ray->tfar = -INFINITY;
}

void diskBounds(const RTCBoundsFunctionArguments* args) {
  const auto* scene = static_cast<const Scene*>(args->geometryUserPtr);
  const Disk& d = scene->disks[args->primID];
  RTCBounds* b = args->bounds_o;
  b->lower_x = d.lo.x, b->lower_y = d.lo.y, b->lower_z = d.lo.z;
  b->upper_x = d.hi.x, b->upper_y = d.hi.y, b->upper_z = d.hi.z;
}

// The hit's object-space (x, y) travel in the hit's u, v (RayQuery turns them into the world
// point on the disk's plane and the surface parameters); Ng is the disk's normal.
void diskIntersect(const RTCIntersectFunctionNArguments* args) {
  if (!args->valid[0]) return;
  const auto* scene = static_cast<const Scene*>(args->geometryUserPtr);
  const Disk& dk = scene->disks[args->primID];
  auto* rh = reinterpret_cast<RTCRayHit*>(args->rayhit);  // N == 1: we only trace single rays
  const float o[3] = {rh->ray.org_x, rh->ray.org_y, rh->ray.org_z};
  const float d[3] = {rh->ray.dir_x, rh->ray.dir_y, rh->ray.dir_z};
  double t, x, y;
  if (!dk.intersect(o, d, rh->ray.tnear, rh->ray.tfar, t, x, y)) return;
  rh->ray.tfar = float(t);
  rh->hit.Ng_x = dk.n.x, rh->hit.Ng_y = dk.n.y, rh->hit.Ng_z = dk.n.z;
  rh->hit.u = float(x), rh->hit.v = float(y);
  rh->hit.primID = args->primID;
  rh->hit.geomID = args->geomID;
  rh->hit.instID[0] = args->context->instID[0];
}

void diskOccluded(const RTCOccludedFunctionNArguments* args) {
  if (!args->valid[0]) return;
  const auto* scene = static_cast<const Scene*>(args->geometryUserPtr);
  const Disk& dk = scene->disks[args->primID];
  auto* ray = reinterpret_cast<RTCRay*>(args->ray);
  const float o[3] = {ray->org_x, ray->org_y, ray->org_z};
  const float d[3] = {ray->dir_x, ray->dir_y, ray->dir_z};
  double t, x, y;
  if (dk.intersect(o, d, ray->tnear, ray->tfar, t, x, y)) ray->tfar = -INFINITY;
}

// One user geometry of `count` primitives with these callbacks; returns its geometry id.
unsigned attachUserGeometry(RTCDevice device, RTCScene rtc, Scene* scene, size_t count, RTCBoundsFunction bounds,
                            RTCIntersectFunctionN intersect, RTCOccludedFunctionN occluded) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(g, unsigned(count));
  rtcSetGeometryUserData(g, scene);
  rtcSetGeometryBoundsFunction(g, bounds, scene);
  rtcSetGeometryIntersectFunction(g, intersect);
  rtcSetGeometryOccludedFunction(g, occluded);
  rtcCommitGeometry(g);
  const unsigned id = rtcAttachGeometry(rtc, g);
  rtcReleaseGeometry(g);
  return id;
}

}  // namespace

std::string effectsToString(uint32_t e) {
  std::string lobes = lobeNames(e), lights;
  auto add = [](std::string& s, bool on, const char* name) {
    if (!on) return;
    if (!s.empty()) s += "+";
    s += name;
  };
  add(lights, e & kAreaLight, "area");
  add(lights, e & kEnvLight, "environment");
  add(lights, e & kPointLight, "point");
  add(lights, e & kSpotLight, "spot");
  add(lights, e & kDistantLight, "distant");
  if (lobes.empty()) lobes = "none";
  if (lights.empty()) lights = "none";
  const bool btdf = e & kTransmissionBits;
  return "lobes=" + lobes + " lights=" + lights + " btdf=" + (btdf ? "yes" : "no") +
         " spheres=" + ((e & kSpheres) ? "yes" : "no") + ((e & kDisks) ? " disks=yes" : "") + " normals=" + ((e & kShadingNormals) ? "yes" : "no") +
         " textures=" + ((e & kTextures) ? "yes" : "no");
}

SpotLight makeSpotLight(V3 from, V3 to, V3 intensity, float coneAngleDeg, float coneDeltaDeg) {
  const double toRad = double(kPi) / 180;
  SpotLight l;
  l.position = from;
  l.axis = normalize(to - from);
  l.intensity = intensity;
  l.cosFalloffEnd = float(std::cos(toRad * coneAngleDeg));
  l.cosFalloffStart = float(std::cos(toRad * (double(coneAngleDeg) - coneDeltaDeg)));
  return l;
}

SpotLight makeMitsubaSpotLight(V3 position, V3 axis, V3 intensity, float cutoffDeg, float beamWidthDeg) {
  const double toRad = double(kPi) / 180;
  SpotLight l;
  l.position = position, l.axis = axis, l.intensity = intensity;
  l.kind = SpotFalloff::LinearAngle;
  l.outerAngle = float(toRad * cutoffDeg), l.innerAngle = float(toRad * beamWidthDeg);
  l.cosFalloffEnd = float(std::cos(toRad * cutoffDeg)), l.cosFalloffStart = float(std::cos(toRad * beamWidthDeg));
  return l;
}

DistantLight makeDistantLight(V3 from, V3 to, V3 radiance) { return {normalize(from - to), radiance}; }

double SpotLight::power() const {
  if (kind == SpotFalloff::LinearAngle) {
    const double a = innerAngle, b = outerAngle;
    const double frac = b > a ? 1.0 - (std::sin(b) - std::sin(a)) / (b - a) : 1.0 - std::cos(b);
    return 2 * double(kPi) * avg(intensity) * frac;
  }
  return 2 * double(kPi) * avg(intensity) * ((1.0 - cosFalloffStart) + (double(cosFalloffStart) - cosFalloffEnd) / 2);
}

Scene::Scene() {
  device = rtcNewDevice(nullptr);
  if (!device) throw std::runtime_error("cannot create Embree device");
  rtcSetDeviceErrorFunction(device, embreeError, nullptr);
}

Scene::~Scene() {
  if (rtc) rtcReleaseScene(rtc);
  if (device) rtcReleaseDevice(device);
}

// An emissive sphere must be large enough for the float arithmetic of its shadow rays: a shadow ray
// to a point on it ends within a few float ulps of the distance (about 2^-17 of the scene's scale)
// and the sphere's near side is 2r closer than its far side, so below 2^-12 of the scene's scale
// next-event estimation cannot tell the sides apart and counts the whole sphere (twice its light;
// a 1e-10 sphere at height 1 also gave NaN samples). Such a light is refused rather than rendered
// wrong.
void Scene::checkEmitterSizes() const {
  const float minRadius = sceneScale * (1.0f / 4096.0f);
  for (size_t i = 0; i < spheres.size(); ++i) {
    const Sphere& sp = spheres[i];
    if (!materials[sp.material].emissive() || sp.radius >= minRadius) continue;
    char msg[320];
    std::snprintf(msg, sizeof msg,
                  ": sphere %zu (centre %g %g %g) emits with radius %g, below 2^-12 of the scene's scale %g (%g): "
                  "shadow rays cannot resolve it in float, so its light would be wrong; make it larger (or "
                  "use a point light)",
                  i, double(sp.center.x), double(sp.center.y), double(sp.center.z), double(sp.radius), double(sceneScale),
                  double(minRadius));
    throw std::runtime_error(path + msg);
  }
}

// The light list (emissive triangles, spheres and disks, the point, spot and distant lights, the
// environment last), its light-type effect bits and the power distribution over it.
void Scene::buildLightDistribution() {
  lights.clear();
  for (uint32_t mi = 0; mi < meshes.size(); ++mi) {
    const Mesh& m = meshes[mi];
    for (uint32_t t = 0; t < m.materials.size(); ++t) {
      const Material& mat = materials[m.materials[t]];
      if (!mat.emissive()) continue;
      const float area = m.faces[t].area;
      lights.push_back({LightRef::Triangle, mi, t, double(kPi) * avg(mat.emission) * area});
    }
  }
  for (uint32_t i = 0; i < spheres.size(); ++i) {
    const Material& mat = materials[spheres[i].material];
    if (mat.emissive())
      lights.push_back({LightRef::SphereL, i, 0,
                        double(kPi) * avg(mat.emission) * 4 * kPi * double(spheres[i].radius) * spheres[i].radius});
  }
  // pbrt-v4's DiffuseAreaLight::Phi for one side: pi L A (as the triangles').
  for (uint32_t i = 0; i < disks.size(); ++i) {
    const Material& mat = materials[disks[i].material];
    if (mat.emissive()) lights.push_back({LightRef::DiskL, i, 0, double(kPi) * avg(mat.emission) * double(disks[i].area)});
  }
  if (!lights.empty()) effects |= kAreaLight;
  for (uint32_t i = 0; i < pointLights.size(); ++i) {
    lights.push_back({LightRef::Point, i, 0, 4 * double(kPi) * avg(pointLights[i].intensity)});
    effects |= kPointLight;
  }
  for (uint32_t i = 0; i < spotLights.size(); ++i) {
    lights.push_back({LightRef::Spot, i, 0, spotLights[i].power()});
    effects |= kSpotLight;
  }
  // pbrt-v4's DistantLight::Phi: the radiance through the disc of the scene's bounding sphere.
  for (uint32_t i = 0; i < distantLights.size(); ++i) {
    lights.push_back({LightRef::Distant, i, 0, double(kPi) * avg(distantLights[i].radiance) * double(sceneRadius) * sceneRadius});
    effects |= kDistantLight;
  }
  const V3 envMean = envMap ? envRadiance * envMap->average() : envRadiance;  // over the sphere
  if (hasEnv && !isBlack(envMean)) {
    lights.push_back({LightRef::Env, 0, 0, double(kPi) * avg(envMean) * 4 * kPi * double(sceneRadius) * sceneRadius});
    effects |= kEnvLight;
  } else {
    hasEnv = false;
    envMap.reset();
  }
  // Selection by power; pdf of a triangle = weight/total, so the area pdf of an emitter point is
  // pi * avg(Le) / total for every emissive triangle, sphere and disk (see integrator).
  double total = 0;
  lightCdf.clear();
  for (const LightRef& l : lights) total += l.weight;
  double run = 0;
  for (const LightRef& l : lights) {
    run += l.weight;
    lightCdf.push_back(float(run / total));
  }
  if (!lightCdf.empty()) lightCdf.back() = 1.0f;
  lightTotal = total;
  lightSel.clear();
  for (const LightRef& l : lights) lightSel.push_back(float(l.weight / total));
  for (Material& m : materials)
    m.emitAreaPdf = m.emissive() && total > 0 ? float(kPi * double(avg(m.emission)) / total) : 0.0f;
}

void Scene::build() {
  // Degenerate triangles (zero or non-finite area) are dropped with one warning per mesh.
  bool any = false;
  size_t degenerate = 0;
  boundsMin = V3(INFINITY), boundsMax = V3(-INFINITY);
  std::vector<bool> used(materials.size(), false);
  for (Mesh& m : meshes) {
    if (!m.uvs.empty() && m.uvs.size() != m.indices.size())
      throw std::logic_error("mesh '" + m.name + "': texture coordinates are not 3 per triangle");
    std::vector<uint32_t> idx, mats;
    std::vector<tex::TexCoord> uvs;
    size_t dropped = 0;
    for (size_t t = 0; t * 3 < m.indices.size(); ++t) {
      const V3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
               c = m.positions[m.indices[3 * t + 2]];
      const V3 n = cross(b - a, c - a);
      const float len = length(n);
      if (!(len > 0) || !std::isfinite(len)) {
        ++dropped;
        continue;
      }
      for (int k = 0; k < 3; ++k) idx.push_back(m.indices[3 * t + k]);
      if (!m.uvs.empty()) uvs.insert(uvs.end(), m.uvs.begin() + std::ptrdiff_t(3 * t), m.uvs.begin() + std::ptrdiff_t(3 * t + 3));
      mats.push_back(m.materials[t]);
      used[m.materials[t]] = true;
      for (V3 p : {a, b, c}) boundsMin = vmin(boundsMin, p), boundsMax = vmax(boundsMax, p);
      any = true;
    }
    degenerate += dropped;
    if (dropped)
      warnings.push_back("mesh '" + m.name + "': skipped " + std::to_string(dropped) + " degenerate triangle(s)");
    m.indices = std::move(idx);
    m.materials = std::move(mats);
    if (!m.uvs.empty()) m.uvs = std::move(uvs);
    m.faces.resize(m.materials.size());
    for (size_t t = 0; t < m.faces.size(); ++t) {
      const V3 p0 = m.positions[m.indices[3 * t]], p1 = m.positions[m.indices[3 * t + 1]],
               p2 = m.positions[m.indices[3 * t + 2]];
      const V3 c = cross(p1 - p0, p2 - p0);
      m.faces[t] = {p0, p1, p2, normalize(c), std::max(maxAbsComp(p0), std::max(maxAbsComp(p1), maxAbsComp(p2))),
                    0.5f * length(c)};
    }
  }
  for (const Sphere& s : spheres) {
    used[s.material] = true;
    boundsMin = vmin(boundsMin, s.center - V3(s.radius));
    boundsMax = vmax(boundsMax, s.center + V3(s.radius));
    any = true;
  }
  for (const Disk& d : disks) {
    used[d.material] = true;
    boundsMin = vmin(boundsMin, d.lo), boundsMax = vmax(boundsMax, d.hi);
    any = true;
  }
  if (!any)
    throw std::runtime_error(path + ": scene has no geometry" +
                             (degenerate ? " (its " + std::to_string(degenerate) +
                                               " triangle(s) are all degenerate: zero or non-finite area, skipped)"
                                         : std::string()));
  sceneScale = std::max(maxComp(vmax(-boundsMin, boundsMax)), 1e-30f);
  checkEmitterSizes();
  sceneRadius = 0.5f * length(boundsMax - boundsMin);

  // Effect set: lobes of materials actually assigned to geometry, plus the light types present.
  effects = 0;
  for (size_t i = 0; i < materials.size(); ++i)
    if (used[i]) effects |= materials[i].lobes | (materials[i].hasTextures() ? kTextures : 0u);
  if (!spheres.empty()) effects |= kSpheres;
  if (!disks.empty()) effects |= kDisks;
  for (const Mesh& m : meshes)
    if (!m.normals.empty() && !m.indices.empty()) effects |= kShadingNormals;

  buildLightDistribution();

  // Embree BVH.
  rtc = rtcNewScene(device);
  rtcSetSceneBuildQuality(rtc, RTC_BUILD_QUALITY_HIGH);
  for (Mesh& m : meshes) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), m.positions.size()));
    for (size_t i = 0; i < m.positions.size(); ++i)
      vb[3 * i] = m.positions[i].x, vb[3 * i + 1] = m.positions[i].y, vb[3 * i + 2] = m.positions[i].z;
    auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(uint32_t), m.indices.size() / 3));
    std::copy(m.indices.begin(), m.indices.end(), ib);
    rtcCommitGeometry(g);
    rtcAttachGeometry(rtc, g);  // geomID = mesh index (attached in order)
    rtcReleaseGeometry(g);
  }
  if (!spheres.empty()) sphereGeomId = attachUserGeometry(device, rtc, this, spheres.size(), sphereBounds, sphereIntersect, sphereOccluded);
  if (!disks.empty()) diskGeomId = attachUserGeometry(device, rtc, this, disks.size(), diskBounds, diskIntersect, diskOccluded);
  rtcCommitScene(rtc);
  if (rtcGetDeviceError(device) != RTC_ERROR_NONE) throw std::runtime_error(path + ": Embree failed to build the scene");
}

std::string effectsSummary(const Scene& s) { return effectsToString(s.effects); }
int sceneWidth(const Scene& s) { return s.width; }
bool sceneHasDiffuseTransmission(const Scene& s) { return (s.effects & kSphereDirectionBits) != 0; }
bool sceneHasPointLight(const Scene& s) { return (s.effects & (kPointLight | kSpotLight | kDistantLight)) != 0; }
bool sceneEnvironmentUsesSampler(const Scene& s) { return (s.effects & kEnvLight) != 0 && !s.envMap; }
int sceneHeight(const Scene& s) { return s.height; }
SceneFileSettings sceneFileSettings(const Scene& s) {
  return {s.fileSettings.spp, s.fileSettings.maxDepth, s.fileSettings.pathSampler, s.fileSettings.lightSelection,
          s.fileSettings.summary};
}
std::string sceneHashOf(const Scene& s) { return s.hash; }
std::vector<std::string> sceneWarnings(const Scene& s) { return s.warnings; }
const std::vector<std::string>& sceneInputs(const Scene& s) { return s.inputs; }

}  // namespace sph::render
