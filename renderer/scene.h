// Internal scene representation: materials (bsdf.h), meshes, spheres, lights, camera, the
// derived effect set and the Embree BVH. Not part of the public API (render.h keeps Scene opaque).
#pragma once
#include <embree3/rtcore.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "renderer/bsdf.h"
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
inline constexpr uint32_t kAllEffects = (kAreaLight << 5) - 1;
static_assert((kAreaLight & kLobeBits) == 0);
std::string effectsToString(uint32_t effects);

struct Mesh {
  std::string name;
  std::vector<V3> positions;
  std::vector<V3> normals;          // per vertex, empty if none
  std::vector<uint32_t> indices;    // 3 per triangle
  std::vector<uint32_t> materials;  // per triangle
  // Per triangle, filled by Scene::build (saves a cross product, a square root, the offset scale
  // and the index indirection on every hit and light sample): vertices, unit geometric normal,
  // ray-offset scale (max |vertex coordinate|, see Hit::scale) and area; one cache line.
  struct alignas(64) Face {
    V3 p0, p1, p2, n;
    float scale = 0, area = 0;
  };
  std::vector<Face> faces;
};

struct Sphere {
  V3 center;
  float radius = 1;
  uint32_t material = 0;
  // Ray-offset scale of a point on the sphere (see Hit::scale): the magnitude of its data.
  float offsetScale() const { return maxAbsComp(center) + radius; }
};

struct PointLight {
  V3 position, intensity;
};

// One entry of the light-selection distribution.
struct LightRef {
  enum Kind : uint8_t { Triangle, SphereL, Point, Env } kind;
  uint32_t a = 0, b = 0;  // mesh/prim, sphere index, point-light index
  double weight = 0;  // double: emitters near FLT_MAX must not overflow the distribution
};

struct Camera {
  V3 position{0, 0, 1}, lookAt{0, 0, 0}, up{0, 1, 0};
  float fovDeg = 40;
};

// Settings a scene file gives besides the scene (pbrt-v4: the Sampler's pixel samples and type,
// the Integrator's maximum depth; Mitsuba 3: the sampler's sample_count and kind, the path
// integrator's max_depth), applied by `render` where its command line gives none.
struct FileSettings {
  std::optional<int> spp, maxDepth;
  std::optional<PathSamplerKind> pathSampler;
  std::string summary;  // one line: how the file's renderer settings were mapped
};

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
  std::vector<PointLight> pointLights;
  bool hasEnv = false;
  V3 envRadiance{0.f};
  std::vector<LightRef> lights;
  std::vector<float> lightCdf;  // inclusive prefix sums / total
  std::vector<float> lightSel;  // selection probability of each light, float(weight / total)
  double lightTotal = 0;
  float sceneScale = 1;  // largest absolute coordinate: scales the ray-offset constants
  float sceneRadius = 1;
  V3 boundsMin, boundsMax;
  uint32_t effects = 0;
  std::vector<std::string> warnings;
  FileSettings fileSettings;
  std::string hash;

  RTCDevice device = nullptr;
  RTCScene rtc = nullptr;
  unsigned sphereGeomId = RTC_INVALID_GEOMETRY_ID;

  // After meshes/spheres/lights are filled: validates, drops degenerate triangles, derives the
  // effect set and light distribution, builds the BVH.
  void build();

 private:
  void checkEmitterSizes() const;  // see scene.cpp
};

}  // namespace sph::render
