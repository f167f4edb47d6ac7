// Internal scene representation: materials (bsdf.h), meshes, spheres, lights, camera, the
// derived effect set and the Embree BVH. Not part of the public API (render.h keeps Scene opaque).
#pragma once
#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "renderer/bsdf.h"
#include "renderer/env.h"
#include "renderer/render.h"
#include "renderer/vecmath.h"

namespace sph::render {

// Effect bits: the lobe bits (one per entry of the lobe list, renderer/lobes/lobes.h), then
// lights and geometry. The integrator is compiled for fixed subsets of these bits (see render.cpp).
inline constexpr uint32_t kAreaLight = 1u << BsdfLobes::kCount;  // emissive triangles or spheres
inline constexpr uint32_t kEnvLight = kAreaLight << 1;           // constant environment
inline constexpr uint32_t kPointLight = kAreaLight << 2;
inline constexpr uint32_t kSpheres = kAreaLight << 3;  // analytic spheres present (hit-point reprojection)
inline constexpr uint32_t kShadingNormals = kAreaLight << 4;  // interpolated vertex normals on some used mesh (smooth shading)
inline constexpr uint32_t kSpotLight = kAreaLight << 5;
inline constexpr uint32_t kDistantLight = kAreaLight << 6;
// kTextures (bsdf.h): a used material binds a texture to a lobe parameter.
static_assert(kTextures == kAreaLight << 7);
inline constexpr uint32_t kDisks = kAreaLight << 8;  // analytic disks present (their user geometry)
inline constexpr uint32_t kAllEffects = (kAreaLight << 9) - 1;
static_assert((kAreaLight & kLobeBits) == 0);
std::string effectsToString(uint32_t effects);

struct Mesh {
  std::string name;
  std::vector<V3> positions;
  std::vector<V3> normals;          // per vertex, empty if none
  std::vector<uint32_t> indices;    // 3 per triangle
  std::vector<uint32_t> materials;  // per triangle
  // Texture coordinates, 3 per triangle in the corner order of `indices` (an OBJ's vt have their
  // own index stream, so they are per corner); empty: pbrt-v4's default parameterisation, the
  // corners at (0,0), (1,0), (1,1) (Triangle::InteractionFromIntersection in pbrt-v4's shapes.h).
  std::vector<tex::TexCoord> uvs;
  // Per triangle, filled by Scene::build (saves a cross product, a square root, the offset scale
  // and the index indirection on every hit and light sample): vertices, unit geometric normal,
  // ray-offset scale (max |vertex coordinate|, see Hit::scale) and area; one cache line. Left
  // empty for a mesh of at least kFaceCacheMaxTriangles triangles none of which emits (64 bytes
  // per triangle; docs/benchmarks.md, "Big meshes"): hits then compute faceOf(), the same floats.
  struct alignas(64) Face {
    V3 p0, p1, p2, n;
    float scale = 0, area = 0;
  };
  std::vector<Face> faces;
  Face faceOf(size_t t) const {
    const V3 p0 = positions[indices[3 * t]], p1 = positions[indices[3 * t + 1]], p2 = positions[indices[3 * t + 2]];
    const V3 c = cross(p1 - p0, p2 - p0);
    return {p0, p1, p2, normalize(c), std::max(maxAbsComp(p0), std::max(maxAbsComp(p1), maxAbsComp(p2))), 0.5f * length(c)};
  }
};
inline constexpr size_t kFaceCacheMaxTriangles = size_t(1) << 19;

// A set of meshes built once into an Embree scene of its own and placed in the world by any number
// of instances (object instancing: pbrt-v4's ObjectBegin, Mitsuba 3's shapegroup, the JSON
// scene's prototypes). Its meshes are in the prototype's own space; none may emit (light
// sampling sees only the scene's own emitters).
struct Prototype {
  std::string name;
  std::vector<Mesh> meshes;
  V3 boundsMin{INFINITY}, boundsMax{-INFINITY};  // of its triangles (Scene::build)
  RTCScene rtc = nullptr;                        // owned by the Scene (released with it)
};

// One placement of a prototype: the affine map p -> A p + t from prototype space to the world.
struct Instance {
  uint32_t prototype = 0;
  float xfm[3][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}};  // rows of [A | t]
  // Filled by Scene::build: the inverse transpose of A (normals are covectors) and, per row,
  // sum_j |A_ij| (the ray-offset scale of a transformed point, see Hit::scale).
  float normalXfm[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  float rowAbs[3] = {1, 1, 1};
  V3 point(V3 p) const {
    return {xfm[0][0] * p.x + xfm[0][1] * p.y + xfm[0][2] * p.z + xfm[0][3],
            xfm[1][0] * p.x + xfm[1][1] * p.y + xfm[1][2] * p.z + xfm[1][3],
            xfm[2][0] * p.x + xfm[2][1] * p.y + xfm[2][2] * p.z + xfm[2][3]};
  }
  // A unit prototype-space normal to the world (unnormalised).
  V3 normal(V3 n) const {
    return {normalXfm[0][0] * n.x + normalXfm[0][1] * n.y + normalXfm[0][2] * n.z,
            normalXfm[1][0] * n.x + normalXfm[1][1] * n.y + normalXfm[1][2] * n.z,
            normalXfm[2][0] * n.x + normalXfm[2][1] * n.y + normalXfm[2][2] * n.z};
  }
  // The magnitude of the data of a world point mapped from prototype data of magnitude s: bounds
  // the rounding error of A p + t as Face::scale does for a world-space triangle.
  float offsetScale(float s) const {
    float r = 0;
    for (int i = 0; i < 3; ++i) r = std::max(r, std::fabs(xfm[i][3]) + rowAbs[i] * s);
    return r;
  }
};

struct Sphere {
  V3 center;
  float radius = 1;
  uint32_t material = 0;
  // The object frame the parameterisation is in (unit axes in the world; rotations of the scene
  // file's transform).
  V3 axisX{1, 0, 0}, axisY{0, 1, 0}, axisZ{0, 0, 1};
  // pbrt-v4's partial sphere (zmin, zmax, phimax; shapes.h Sphere): only the points whose height
  // along axisZ lies in [zMin, zMax] (world units from the centre) and whose angle about it,
  // from axisX towards axisY, is at most phiMax. Never emissive (the reader refuses that).
  bool partial = false;
  float zMin = 0, zMax = 0, phiMax = 0;
  // Ray-offset scale of a point on the sphere (see Hit::scale): the magnitude of its data.
  float offsetScale() const { return maxAbsComp(center) + radius; }
  // Whether the point at offset (dx, dy, dz) from the centre is on the partial sphere.
  bool keeps(double dx, double dy, double dz) const {
    const double z = dx * axisZ.x + dy * axisZ.y + dz * axisZ.z;
    if (z < zMin || z > zMax) return false;
    if (phiMax >= 2 * kPi) return true;
    double phi = std::atan2(dx * axisY.x + dy * axisY.y + dz * axisY.z, dx * axisX.x + dy * axisX.y + dz * axisX.z);
    if (phi < 0) phi += 2 * 3.14159265358979323846;
    return phi <= phiMax;
  }
  // Texture coordinates at the unit normal n: pbrt-v4's sphere (shapes.h Sphere),
  // u = phi / phiMax with phi = atan2(y, x) in [0, 2 pi), v = (theta - thetaZMin) / (thetaZMax -
  // thetaZMin) (theta from +z; thetaZMin = acos(zmin / r), pi for a full sphere, thetaZMax =
  // acos(zmax / r)). Mitsuba 3's sphere gives (phi / 2 pi, theta / pi) and reads images with v = 0
  // at the top row, pbrt-v4 with v = 0 at the bottom: the same texel.
  tex::TexCoord uvAt(V3 n) const {
    const float x = dot(n, axisX), y = dot(n, axisY), z = std::clamp(dot(n, axisZ), -1.0f, 1.0f);
    float phi = std::atan2(y, x);
    if (phi < 0) phi += 2 * kPi;
    if (!partial) return {phi * (0.5f * kInvPi), 1.0f - std::acos(z) * kInvPi};
    const float t0 = std::acos(std::clamp(zMin / radius, -1.0f, 1.0f)), t1 = std::acos(std::clamp(zMax / radius, -1.0f, 1.0f));
    return {phi / phiMax, t1 != t0 ? (std::acos(z) - t0) / (t1 - t0) : 0.0f};
  }
};

// pbrt-v4's disk (shapes.h/.cpp Disk): in its object space the annulus sector at z = height with
// innerRadius <= sqrt(x^2 + y^2) <= radius and 0 <= phi <= phiMax, under an affine map to the world
// (any non-singular one: non-uniform scale and shear give an elliptic disk). Mitsuba 3's disk is
// the unit disk at z = 0 under its to_world. Intersected exactly in double in object space.
struct Disk {
  enum class Uv : uint8_t { Pbrt, Mitsuba };  // whose surface parameters Hit::u, v carry
  double toWorld[12] = {};   // row-major 3 x 4: world = A (x, y, z) + t
  double toObject[12] = {};  // its inverse
  float radius = 1, innerRadius = 0, height = 0, phiMax = 2 * kPi;  // object space; phiMax in radians
  V3 n;            // unit world normal: the side a one-sided area light emits to
  float area = 0;  // world area (the object area times the map's in-plane area scale)
  float scale = 0; // ray-offset scale of a point on it (see Hit::scale): the largest |bound|
  V3 lo, hi;       // world bounds (slightly enlarged)
  uint32_t material = 0;
  Uv uv = Uv::Pbrt;

  // The ray o + t d hits the disk at t in (tnear, tfar), at the object point (x, y, height).
  bool intersect(const float o[3], const float d[3], double tnear, double tfar, double& t, double& x, double& y) const;
  V3 pointAt(double x, double y) const;  // the world point of the object point (x, y, height)
  // Texture coordinates at the object point (x, y): pbrt-v4's u = phi / phiMax, v = (radius - r) /
  // (radius - innerRadius), or Mitsuba 3's (r, phi / 2 pi) with v turned over (1 - v: Mitsuba reads
  // images from the top row, the renderer from the bottom row, as pbrt-v4).
  void surfaceUv(float x, float y, float& u, float& v) const;
  // A world point uniform by area (pbrt-v4's concentric map for a whole disk; the polar map
  // r^2 uniform in [innerRadius^2, radius^2], phi uniform in [0, phiMax] otherwise).
  V3 sampleArea(float u1, float u2) const;
};

// The disk of the object-space parameters under the affine map m (row-major 3 x 4), its normal
// the transformed +z (inverse transpose), reversed with flip. Throws std::invalid_argument for a
// singular map, a radius not above innerRadius >= 0, phiMax outside (0, 2 pi] or a non-finite
// result.
Disk makeDisk(const double m[12], float radius, float innerRadius, float height, float phiMax, bool flip, uint32_t material);

struct PointLight {
  V3 position, intensity;
};

// A spot light: intensity I along the axis, scaled by a falloff of the angle theta to the axis
// that is 1 inside the inner cone and 0 outside the outer one. Between them:
//  - Smoothstep, pbrt-v4's "spot" (lights.h SpotLight): smoothstep(cos outer, cos inner, cos theta);
//  - LinearAngle, Mitsuba 3's `spot` (src/emitters/spot.cpp): (cutoff - theta) / (cutoff -
//    beam_width), linear in the angle itself (inner cone beam_width, outer cutoff_angle).
enum class SpotFalloff : uint8_t { Smoothstep, LinearAngle };
struct SpotLight {
  V3 position;
  V3 axis;  // unit direction the light points in (from -> to)
  V3 intensity;
  float cosFalloffStart = 0, cosFalloffEnd = 0;  // cos(inner angle), cos(outer angle)
  SpotFalloff kind = SpotFalloff::Smoothstep;
  float innerAngle = 0, outerAngle = 0;  // radians (LinearAngle)
  // The falloff for the unit direction w leaving the light.
  float falloff(V3 w) const {
    const float c = dot(w, axis);
    if (kind == SpotFalloff::LinearAngle) {
      if (c <= cosFalloffEnd) return 0.0f;  // Mitsuba: strictly inside the cutoff cone
      if (c >= cosFalloffStart) return 1.0f;
      return std::clamp((outerAngle - std::acos(std::min(c, 1.0f))) / (outerAngle - innerAngle), 0.0f, 1.0f);
    }
    if (cosFalloffStart == cosFalloffEnd) return c < cosFalloffEnd ? 0.0f : 1.0f;
    const float t = std::clamp((c - cosFalloffEnd) / (cosFalloffStart - cosFalloffEnd), 0.0f, 1.0f);
    return t * t * (3 - 2 * t);
  }
  // Emitted power: the falloff integrated over the sphere times avg(I). Smoothstep (pbrt-v4's
  // SpotLight::Phi): 2 pi I ((1 - cos inner) + (cos inner - cos outer) / 2); LinearAngle:
  // 2 pi I (1 - (sin outer - sin inner) / (outer - inner)), 2 pi I (1 - cos outer) when equal.
  double power() const;
};

// pbrt-v4's "distant" light: radiance L arriving from the single direction `toLight` (the
// irradiance on a surface facing it is L).
struct DistantLight {
  V3 toLight;  // unit direction towards the light (from - to in pbrt-v4's parameters)
  V3 radiance;
};

// The lights from pbrt-v4's parameters: positions from -> to (distinct), angles in degrees with
// 0 < coneAngle <= 180 and 0 <= coneDelta <= coneAngle (the reader checks them).
SpotLight makeSpotLight(V3 from, V3 to, V3 intensity, float coneAngleDeg, float coneDeltaDeg);
// Mitsuba 3's spot: at `position`, pointing along `axis` (unit), 0 <= beamWidthDeg <=
// cutoffDeg <= 180 (the reader checks them).
SpotLight makeMitsubaSpotLight(V3 position, V3 axis, V3 intensity, float cutoffDeg, float beamWidthDeg);
DistantLight makeDistantLight(V3 from, V3 to, V3 radiance);

// One entry of the light-selection distribution.
struct LightRef {
  enum Kind : uint8_t { Triangle, SphereL, Point, Spot, Distant, Env, DiskL } kind;
  uint32_t a = 0, b = 0;  // mesh/prim, sphere, disk or point/spot/distant-light index
  double weight = 0;  // double: emitters near FLT_MAX must not overflow the distribution
};

// The pixel filter the camera samples its ray's film position from (pbrt-v4's filter importance
// sampling: the offset from the pixel centre drawn from the filter's distribution, every sample of
// weight 1). The default, a box of radius 0.5, is the uniform jitter over the pixel.
struct PixelFilter {
  enum Kind : uint8_t { Box, Triangle, Tabulated } kind = Box;
  float rx = 0.5f, ry = 0.5f;  // radii in pixels
  // Tabulated: per axis, the cumulative distribution of a piecewise-constant density over
  // [-r, r] in equal cells (size cells + 1, first 0, last 1).
  std::vector<float> cdfX, cdfY;
  std::string name = "box";  // in summaries
  bool isDefault() const { return kind == Box && rx == 0.5f && ry == 0.5f; }
  // Offset from the pixel centre along x (y) for a uniform number u.
  float offsetX(float u) const { return offset(u, rx, cdfX); }
  float offsetY(float u) const { return offset(u, ry, cdfY); }

 private:
  float offset(float u, float r, const std::vector<float>& cdf) const {
    switch (kind) {
      case Box: return (2.0f * u - 1.0f) * r;
      case Triangle:  // the tent's inverse cdf, each half chosen with probability 1/2
        return u < 0.5f ? r * (std::sqrt(2.0f * u) - 1.0f) : r * (1.0f - std::sqrt(2.0f - 2.0f * u));
      case Tabulated: {
        const size_t n = cdf.size() - 1;
        const size_t i = std::min<size_t>(size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin()), n) - 1;
        const float w = cdf[i + 1] - cdf[i], du = w > 0 ? (u - cdf[i]) / w : 0.5f;
        return r * (2.0f * (float(i) + std::min(du, 1.0f)) / float(n) - 1.0f);
      }
    }
    return 0;
  }
};

struct Camera {
  V3 position{0, 0, 1}, lookAt{0, 0, 0}, up{0, 1, 0};
  float fovDeg = 40;
  // pbrt-v4 cameras: the world images of camera space's unit axes (x right, y up, z forward in the
  // image), kept as any linear map gives them, so a handedness flip such as Scale -1 1 1 mirrors the
  // image as in pbrt-v4; lookAt and up are then unused.
  bool explicitAxes = false;
  V3 axisX, axisY, axisZ;
  // fovDeg spans the shorter image axis (pbrt-v4) instead of the vertical one.
  bool fovShorterAxis = false;
  PixelFilter filter;
};

// Settings a scene file gives besides the scene (pbrt-v4: the Sampler's pixel samples and type,
// the Integrator's maximum depth; Mitsuba 3: the sampler's sample_count and kind, the path
// integrator's max_depth), applied by `render` where its command line gives none.
struct FileSettings {
  std::optional<int> spp, maxDepth;
  std::optional<PathSamplerKind> pathSampler;
  std::optional<LightSelection> lightSelection;
  std::string summary;  // one line: how the file's renderer settings were mapped
};

// From this many triangles in the scene's own meshes the BVH is built compact and without spatial
// splits (Scene::buildBvh; the measurements in docs/benchmarks.md, "Big meshes").
inline constexpr size_t kLargeSceneTriangles = size_t(1) << 19;

class Scene {
 public:
  Scene();
  ~Scene();
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  std::string path;
  // Every file the loader read to build the scene (the scene file, each mesh, each material
  // library; each reader adds what it opens), so a tool can refuse an output that is one of them.
  std::vector<std::string> inputs;
  int width = 128, height = 128;
  Camera camera;
  std::vector<Material> materials;
  std::vector<Mesh> meshes;
  std::vector<Sphere> spheres;
  std::vector<Disk> disks;
  std::vector<Prototype> prototypes;
  std::vector<Instance> instances;  // each is one Embree instance geometry (geomID firstInstanceGeomId + index)
  std::vector<PointLight> pointLights;
  std::vector<SpotLight> spotLights;
  std::vector<DistantLight> distantLights;
  // The environment: radiance envRadiance from every direction (constant; next-event estimation
  // draws its directions from the sphere method's sets), or, with envMap, envRadiance times the
  // map's texel (image-based; importance-sampled by the map).
  bool hasEnv = false;
  V3 envRadiance{0.f};
  std::shared_ptr<const EnvironmentMap> envMap;
  std::vector<LightRef> lights;  // emissive triangles, spheres, disks, point, spot, distant lights, environment last
  std::vector<float> lightCdf;  // inclusive prefix sums / total
  std::vector<float> lightSel;  // selection probability of each light, float(weight / total)
  double lightTotal = 0;
  float sceneScale = 1;  // largest absolute coordinate: scales the ray-offset constants
  float sceneRadius = 1;
  V3 boundsMin, boundsMax;
  uint32_t effects = 0;
  std::vector<std::string> warnings;
  std::string hash;
  FileSettings fileSettings;

  RTCDevice device = nullptr;
  RTCScene rtc = nullptr;
  unsigned sphereGeomId = RTC_INVALID_GEOMETRY_ID;
  unsigned diskGeomId = RTC_INVALID_GEOMETRY_ID;
  unsigned firstInstanceGeomId = RTC_INVALID_GEOMETRY_ID;

  // After meshes/spheres/disks/instances/lights are filled: validates, drops degenerate triangles,
  // derives the effect set and light distribution, builds the BVH (reporting its phases to
  // `progress`).
  void build(const LoadProgress& progress = {});

 private:
  void checkEmitterSizes() const;  // see scene.cpp
  // The phases of build(), in order.
  void prepareGeometry(std::vector<bool>& used);
  void prepareInstances(const std::vector<bool>& emissive, std::vector<bool>& used);
  void deriveEffects(const std::vector<bool>& used);
  void collectLights();
  void buildLightDistribution();
  void buildBvh(const LoadProgress& progress);
};

}  // namespace sph::render
