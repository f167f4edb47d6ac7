// Scene finalisation: effect-set derivation, light distribution and the Embree BVH
// (triangle meshes, user geometries for analytic spheres and disks, instances of prototypes' BVHs).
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
  for (const Prototype& p : prototypes)
    if (p.rtc) rtcReleaseScene(p.rtc);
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

namespace {

// Drops the degenerate triangles of m (zero or non-finite area), fills its Face cache (see Mesh)
// and widens [lo, hi] by its triangles; returns the number dropped.
size_t prepareMesh(Mesh& m, const std::vector<bool>& emissive, std::vector<bool>& used, V3& lo, V3& hi) {
  if (!m.uvs.empty() && m.uvs.size() != m.indices.size())
    throw std::logic_error("mesh '" + m.name + "': texture coordinates are not 3 per triangle");
  // Compacted in place (no second copy of a big mesh's indices, materials and uvs).
  const bool hasUv = !m.uvs.empty();
  size_t kept = 0, dropped = 0;
  for (size_t t = 0; t * 3 < m.indices.size(); ++t) {
    const V3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]], c = m.positions[m.indices[3 * t + 2]];
    const float len = length(cross(b - a, c - a));
    if (!(len > 0) || !std::isfinite(len)) {
      ++dropped;
      continue;
    }
    if (kept != t) {
      for (int k = 0; k < 3; ++k) m.indices[3 * kept + k] = m.indices[3 * t + k];
      if (hasUv)
        for (int k = 0; k < 3; ++k) m.uvs[3 * kept + k] = m.uvs[3 * t + k];
      m.materials[kept] = m.materials[t];
    }
    used[m.materials[kept]] = true;
    for (V3 p : {a, b, c}) lo = vmin(lo, p), hi = vmax(hi, p);
    ++kept;
  }
  m.indices.resize(3 * kept);
  m.materials.resize(kept);
  if (hasUv) m.uvs.resize(3 * kept);
  // Embree reads 16 bytes from the last vertex of a shared vertex buffer: one spare element.
  if (m.positions.capacity() == m.positions.size()) m.positions.reserve(m.positions.size() + 1);
  bool emits = false;
  for (uint32_t mat : m.materials) emits = emits || emissive[mat];
  m.faces.clear();
  if (emits || m.materials.size() < kFaceCacheMaxTriangles) {
    m.faces.resize(m.materials.size());
    for (size_t t = 0; t < m.faces.size(); ++t) m.faces[t] = m.faceOf(t);
  }
  return dropped;
}

// The inverse transpose of the instance's linear part (in double) and its rows' absolute sums;
// false if the map is singular or not finite.
bool finishInstance(Instance& in) {
  double a[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j)
      if (!std::isfinite(in.xfm[i][j])) return false;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a[i][j] = in.xfm[i][j];
  // Cofactor matrix C: (A^-1)^T = C / det A.
  double c[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      c[i][j] = a[i1][j1] * a[i2][j2] - a[i1][j2] * a[i2][j1];
    }
  const double det = a[0][0] * c[0][0] + a[0][1] * c[0][1] + a[0][2] * c[0][2];
  if (!(std::fabs(det) > 0) || !std::isfinite(det)) return false;
  for (int i = 0; i < 3; ++i) {
    in.rowAbs[i] = float(std::fabs(a[i][0]) + std::fabs(a[i][1]) + std::fabs(a[i][2]));
    for (int j = 0; j < 3; ++j) in.normalXfm[i][j] = float(c[i][j] / det);
  }
  return true;
}

// The mesh's own arrays are Embree's buffers (no copy: 12 bytes per vertex and per triangle
// saved); prepareMesh left the positions the spare element Embree's 16-byte vertex loads read.
void attachMesh(RTCDevice device, RTCScene scene, const Mesh& m) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  static_assert(sizeof(V3) == 3 * sizeof(float));
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, m.positions.data(), 0, sizeof(V3),
                             m.positions.size());
  rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, m.indices.data(), 0, 3 * sizeof(uint32_t),
                             m.indices.size() / 3);
  rtcCommitGeometry(g);
  rtcAttachGeometry(scene, g);  // geomID = mesh index (attached in order)
  rtcReleaseGeometry(g);
}

}  // namespace

// Degenerate triangles (zero or non-finite area) are dropped with one warning per mesh.
void Scene::prepareGeometry(std::vector<bool>& used) {
  std::vector<bool> emissive(materials.size());
  for (size_t i = 0; i < materials.size(); ++i) emissive[i] = materials[i].emissive();
  bool any = false;
  size_t degenerate = 0;
  boundsMin = V3(INFINITY), boundsMax = V3(-INFINITY);
  for (Mesh& m : meshes) {
    const size_t dropped = prepareMesh(m, emissive, used, boundsMin, boundsMax);
    any = any || !m.indices.empty();
    degenerate += dropped;
    if (dropped)
      warnings.push_back("mesh '" + m.name + "': skipped " + std::to_string(dropped) + " degenerate triangle(s)");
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
  prepareInstances(emissive, used);
  any = any || boundsMin.x <= boundsMax.x;
  if (!any)
    throw std::runtime_error(path + ": scene has no geometry" +
                             (degenerate ? " (its " + std::to_string(degenerate) +
                                               " triangle(s) are all degenerate: zero or non-finite area, skipped)"
                                         : std::string()));
  sceneScale = std::max(maxComp(vmax(-boundsMin, boundsMax)), 1e-30f);
  checkEmitterSizes();
  sceneRadius = 0.5f * length(boundsMax - boundsMin);
}

// Prototypes of at least one instance: their meshes as the scene's own (no emitters: pbrt-v4
// ignores area lights in instances, here they are refused); each instance's normal map, and its
// prototype's bounds mapped to the world.
void Scene::prepareInstances(const std::vector<bool>& emissive, std::vector<bool>& used) {
  std::vector<bool> placed(prototypes.size(), false);
  for (size_t i = 0; i < instances.size(); ++i) {
    Instance& in = instances[i];
    if (in.prototype >= prototypes.size())
      throw std::runtime_error(path + ": instance " + std::to_string(i) + " names prototype " + std::to_string(in.prototype) +
                               " of " + std::to_string(prototypes.size()));
    if (!finishInstance(in))
      throw std::runtime_error(path + ": instance " + std::to_string(i) + " of '" + prototypes[in.prototype].name +
                               "': its transform is singular or not finite");
    placed[in.prototype] = true;
  }
  for (size_t k = 0; k < prototypes.size(); ++k) {
    Prototype& pr = prototypes[k];
    if (!placed[k]) continue;
    for (Mesh& m : pr.meshes) {
      for (uint32_t mat : m.materials)
        if (materials[mat].emissive())
          throw std::runtime_error(path + ": object '" + pr.name + "' (mesh '" + m.name + "') has the emissive material '" +
                                   materials[mat].name +
                                   "': emitters inside instanced objects are not supported (write the emitter out "
                                   "as a shape of its own)");
      if (const size_t dropped = prepareMesh(m, emissive, used, pr.boundsMin, pr.boundsMax))
        warnings.push_back("object '" + pr.name + "', mesh '" + m.name + "': skipped " + std::to_string(dropped) +
                           " degenerate triangle(s)");
    }
  }
  for (const Instance& in : instances) {
    const Prototype& pr = prototypes[in.prototype];
    if (!(pr.boundsMin.x <= pr.boundsMax.x)) continue;  // no triangles
    for (int c = 0; c < 8; ++c) {
      const V3 p = in.point({(c & 1) ? pr.boundsMax.x : pr.boundsMin.x, (c & 2) ? pr.boundsMax.y : pr.boundsMin.y,
                             (c & 4) ? pr.boundsMax.z : pr.boundsMin.z});
      boundsMin = vmin(boundsMin, p), boundsMax = vmax(boundsMax, p);
    }
  }
}

// Effect set: lobes of materials actually assigned to geometry, plus the geometry kinds present
// (the light types are added by collectLights).
void Scene::deriveEffects(const std::vector<bool>& used) {
  effects = 0;
  for (size_t i = 0; i < materials.size(); ++i)
    if (used[i]) effects |= materials[i].lobes | (materials[i].hasTextures() ? kTextures : 0u);
  if (!spheres.empty()) effects |= kSpheres;
  if (!disks.empty()) effects |= kDisks;
  for (const Mesh& m : meshes)
    if (!m.normals.empty() && !m.indices.empty()) effects |= kShadingNormals;
  std::vector<bool> placed(prototypes.size(), false);
  for (const Instance& in : instances) placed[in.prototype] = true;
  for (size_t k = 0; k < prototypes.size(); ++k)
    for (const Mesh& m : prototypes[k].meshes)
      if (placed[k] && !m.normals.empty() && !m.indices.empty()) effects |= kShadingNormals;
}

void Scene::collectLights() {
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
}

// Selection by power; pdf of a triangle = weight/total, so the area pdf of an emitter point is
// pi * avg(Le) / total for every emissive triangle, sphere and disk (see integrator).
void Scene::buildLightDistribution() {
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

// The Embree BVH: the scene's meshes (geomID = mesh index), one user geometry for the spheres,
// then one instance geometry per instance over its prototype's own BVH (built once).
void Scene::buildBvh(const LoadProgress& progress) {
  rtc = rtcNewScene(device);
  size_t triangles = 0;
  for (const Mesh& m : meshes) triangles += m.materials.size();
  if (triangles >= kLargeSceneTriangles) {
    // Large meshes: Embree's compact leaves and no spatial splits (docs/benchmarks.md, "Big
    // meshes": less memory and a faster build for a small cost per ray).
    rtcSetSceneFlags(rtc, RTC_SCENE_FLAG_COMPACT);
    rtcSetSceneBuildQuality(rtc, RTC_BUILD_QUALITY_MEDIUM);
  } else {
    rtcSetSceneBuildQuality(rtc, RTC_BUILD_QUALITY_HIGH);
  }
  if (progress) {
    // Embree reports the top-level build's done fraction (from its build threads).
    rtcSetSceneProgressMonitorFunction(
        rtc,
        [](void* p, double f) {
          (*static_cast<const LoadProgress*>(p))("building the BVH", f);
          return true;
        },
        const_cast<LoadProgress*>(&progress));
    progress("building the BVH", 0);
  }
  for (const Mesh& m : meshes) attachMesh(device, rtc, m);
  if (!spheres.empty()) sphereGeomId = attachUserGeometry(device, rtc, this, spheres.size(), sphereBounds, sphereIntersect, sphereOccluded);
  if (!disks.empty()) diskGeomId = attachUserGeometry(device, rtc, this, disks.size(), diskBounds, diskIntersect, diskOccluded);
  // Instances last, with consecutive geometry ids (RayQuery maps an id to its instance).
  std::vector<bool> placed(prototypes.size(), false);
  for (const Instance& in : instances) placed[in.prototype] = true;
  for (size_t k = 0; k < prototypes.size(); ++k) {
    if (!placed[k]) continue;
    Prototype& pr = prototypes[k];
    pr.rtc = rtcNewScene(device);
    rtcSetSceneBuildQuality(pr.rtc, RTC_BUILD_QUALITY_HIGH);
    for (const Mesh& m : pr.meshes) attachMesh(device, pr.rtc, m);
    rtcCommitScene(pr.rtc);
  }
  for (size_t i = 0; i < instances.size(); ++i) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(g, prototypes[instances[i].prototype].rtc);
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, &instances[i].xfm[0][0]);
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(rtc, g);
    rtcReleaseGeometry(g);
    if (i == 0) firstInstanceGeomId = id;
    if (id != firstInstanceGeomId + i) throw std::runtime_error(path + ": Embree numbered the instances out of order");
  }
  rtcCommitScene(rtc);
  if (progress) rtcSetSceneProgressMonitorFunction(rtc, nullptr, nullptr);  // `progress` ends with this call
  if (rtcGetDeviceError(device) != RTC_ERROR_NONE) throw std::runtime_error(path + ": Embree failed to build the scene");
}

void Scene::build(const LoadProgress& progress) {
  if (progress) progress("preparing the geometry", -1);
  std::vector<bool> used(materials.size(), false);
  prepareGeometry(used);
  deriveEffects(used);
  collectLights();
  buildLightDistribution();
  buildBvh(progress);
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
