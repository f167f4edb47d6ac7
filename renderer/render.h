// Public API of the renderer library `sph_renderer` (the contract other components build on).
#pragma once
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "image/image.h"
#include "samplers/path_sampler.h"

namespace sph::render {

// bsdf: directions only from the BSDF (the sampler under study); mis: next-event estimation
// combined with BSDF sampling by multiple importance sampling.
enum class Integrator { Bsdf, Mis };
// auto: the integrator variant specialised on the scene's effect set; all: the general one.
enum class EffectsMode { Auto, All };
// jitter: each sample's camera ray through a hashed point of the pixel; center: every sample
// through the pixel centre, so a pixel at max depth 1 is one quadrature of its direction set.
enum class PixelSample { Jitter, Center };
// The command-line spellings ("bsdf", "mis"; "auto", "all"). parse*() throws
// std::invalid_argument naming the valid spellings.
std::string_view toString(Integrator);
std::string_view toString(EffectsMode);
std::string_view toString(PixelSample);
Integrator parseIntegrator(std::string_view);
EffectsMode parseEffectsMode(std::string_view);
// How next-event estimation samples a point on a triangle light: area (uniform in area) or
// solid-angle (uniform in the solid angle the triangle subtends, Arvo 1995, falling back to area
// sampling where samplers/spherical_light.h says solid-angle sampling is degenerate).
enum class LightSampling { Area, SolidAngle };
// How next-event estimation chooses the light: power (in proportion to each light's power, one
// distribution for every shading point), uniform (every light alike), or bvh (a light BVH
// traversed by the importance of its nodes from the shading point, after Conty Estevez & Kulla
// 2018 as pbrt-v4's BVHLightSampler; renderer/light_bvh.h).
enum class LightSelection { Power, Uniform, Bvh };
std::string_view toString(LightSelection);
LightSelection parseLightSelection(std::string_view);  // "power" | "uniform" | "bvh"
// Where the sphere method takes its (u, v) points for diffuse directions: its own generator
// (--rng), or the path sampler's 2-D point of the bounce.
enum class DiffusePoints { Generator, PathSampler };
std::string_view toString(LightSampling);
std::string_view toString(DiffusePoints);
LightSampling parseLightSampling(std::string_view);  // "area" | "solid-angle"
DiffusePoints parseDiffusePoints(std::string_view);  // "generator" | "path-sampler"
PixelSample parsePixelSample(std::string_view);

struct RenderSettings {
  std::string sampler = "cosine";  // registry method used for diffuse lobes
  std::string rng = "mt19937";     // registry generator feeding the method
  int spp = 16;
  uint64_t seed = 0;
  // The seed of the path sampler's numbers alone (every dimension but the diffuse direction
  // sets, which keep `seed`), so the two kinds of randomness can be varied apart; unset = `seed`
  // for both.
  std::optional<uint64_t> pathSeed;
  int threads = 0;  // 0 = all
  int maxDepth = 8;  // maximum number of scattering events (1 = direct lighting only)
  Integrator integrator = Integrator::Mis;
  EffectsMode effects = EffectsMode::Auto;
  PixelSample pixelSample = PixelSample::Jitter;
  int width = 0, height = 0;       // 0 = scene's
  // The numbers of the other path dimensions (pixel jitter, light choice and point, lobe choice,
  // glossy directions, Fresnel choice, Russian roulette); independent = one splitmix64 hash per
  // number (samplers/path_sampler.h).
  PathSamplerKind pathSampler = PathSamplerKind::Independent;
  LightSampling lightSampling = LightSampling::Area;
  LightSelection lightSelection = LightSelection::Power;
  DiffusePoints diffusePoints = DiffusePoints::Generator;
  // Debugging: restrict rendering to one pixel / one sample and record a per-vertex trace of it
  // (see debugPixel()).
  int debugX = -1, debugY = -1, debugSample = -1;
  // For distributed rendering (mpi/): render only the image rows [rowBegin, rowEnd) of the
  // full width x height image; rowEnd = 0 means all rows. Every pixel keeps its full-image index
  // (its random streams), so a row's pixels are bit-identical to the same rows of a full render;
  // RenderOutput.image/variance then hold only those rows (width x (rowEnd - rowBegin)) and the
  // stats count only their samples. Not combinable with debugX/debugY.
  int rowBegin = 0, rowEnd = 0;
};

// What identifies the image of a render: every RenderSettings field that changes a pixel, each
// once, with its name and its value as printed, for the settings resolved against the scene
// (width x height: the image's size). The EXR metadata (render), the checkpoint key (mpi/) and the
// convergence study's run key are all made from it, so a new setting that changes the image is
// added to renderIdentity() alone (test RenderIdentity.EverySettingIsIdentifyingOrSaidNotToBe
// fails until it is). Not in it: threads (any count gives the same image), the debug pixel and the
// row range (they choose which pixels are rendered, not their values).
struct IdentityField {
  std::string_view name;  // the EXR metadata key, e.g. "spp"
  std::string value;      // as printed, e.g. "16"
  bool inMetadata = true;  // false for the size, which an image carries as its own dimensions
};
// In a fixed order. pathSeed, pixelSample and lightSelection are there only when not at their
// defaults, so the files and keys made before those settings existed stay as they were.
std::vector<IdentityField> renderIdentity(const RenderSettings& st, int width, int height);
// The fields as "name=value" joined by `sep`, leaving out those named in `skip`.
std::string identityText(const std::vector<IdentityField>& fields, std::string_view sep,
                         std::initializer_list<std::string_view> skip = {});

// Linear RGB float, row-major, 3 floats per pixel (the image layer's type).
using Image = image::Image;

struct RenderStats {
  double seconds = 0;
  // CPU seconds of the whole process (all threads) spent in the render, robust to other
  // load on a shared machine (benchmarks use it next to the wall-clock seconds).
  double cpuSeconds = 0;
  uint64_t paths = 0, rays = 0, nonFinite = 0;
  // Of paths and rays, those of bands restored from a checkpoint (mpi/): not traced in `seconds`,
  // so a rate is (paths - resumedPaths) / seconds.
  uint64_t resumedPaths = 0, resumedRays = 0;
  bool partial = false;
};

// One excluded non-finite sample (the first few are kept for reporting).
struct NonFiniteSample {
  int x = 0, y = 0, sample = 0;
};

struct RenderOutput {
  Image image;
  Image variance;  // per-pixel variance of the pixel mean estimate
  RenderStats stats;
  std::string sceneHash;
  std::string effectsSummary;
  std::map<std::string, std::string> metadata;
  // Extensions: where non-finite samples occurred (first 32), the integrator variant used, and
  // the trace of a debug pixel/sample if one was requested (one line per trace event).
  std::vector<NonFiniteSample> nonFiniteSamples;
  std::string variant;
  std::string debugTrace;
  // With a debug pixel: per traced sample, the direction its first bounce drew from the pixel's
  // direction source, in the shading frame (z = normal), as the method made it (double), with the
  // hit point and that frame (world); found = false if the sample drew none there (camera ray
  // missed, or a lobe that does not use the source).
  struct FirstBounce {
    bool found = false;
    std::array<double, 3> w{};
    std::array<float, 3> p{}, t{}, b{}, n{};
  };
  std::vector<FirstBounce> debugFirstBounces;
};

class Scene;  // opaque

// Parameters of a scene file, `name=value` as the command line's -D gives them (Mitsuba 3 scenes'
// `$name`; other formats take none).
using SceneParameters = std::vector<std::pair<std::string, std::string>>;

// Loads a JSON scene (.json), a pbrt-v4 scene (.pbrt), a Mitsuba 3 scene (.xml; docs/scene-formats.md)
// or a bare OBJ or PLY model (.obj, .ply, .ply.gz: default camera and environment).
// Throws std::runtime_error with a "file:line: message" text on bad input.
std::shared_ptr<const Scene> loadScene(const std::string& path);
// The same with scene parameters (throws std::runtime_error for a format that takes none).
std::shared_ptr<const Scene> loadScene(const std::string& path, const SceneParameters& params);
// What loading is doing, for a progress display: the phase ("reading", "preparing the geometry",
// "building the BVH") and its done fraction in [0, 1], or -1 where the phase cannot tell. The BVH
// phase calls it from Embree's build threads, concurrently: it must be thread-safe.
using LoadProgress = std::function<void(const char* phase, double fraction)>;
std::shared_ptr<const Scene> loadScene(const std::string& path, const SceneParameters& params, const LoadProgress& progress);

// Throws std::invalid_argument on bad settings (unknown sampler/rng listing valid names, ...).
RenderOutput render(const Scene&, const RenderSettings&, const std::atomic<bool>* cancel = nullptr,
                    std::function<void(double fraction)> progress = {});

// Scene facts for `--list` and tests.
std::string effectsSummary(const Scene&);  // e.g. "lobes=R.diffuse lights=area btdf=no"
int sceneWidth(const Scene&);
// Whether the scene has a diffuse BTDF (its sphere sets are on the whole sphere) / a delta light
// (point, spot or distant: seen only by next-event estimation).
bool sceneHasDiffuseTransmission(const Scene&);
bool sceneHasPointLight(const Scene&);
// Whether next-event estimation draws the environment's directions from the sphere method's sets
// (a constant environment; an image-based one is sampled by its map).
bool sceneEnvironmentUsesSampler(const Scene&);
int sceneHeight(const Scene&);
// Settings the scene file gives for the render (pbrt-v4 files: samples per pixel, maximum depth,
// path sampler; Mitsuba 3 files: the sampler's sample_count and kind, the integrator's max_depth),
// for the options the command line leaves unset, and a one-line summary of how the file's
// settings were mapped onto the renderer (empty for JSON and OBJ scenes).
struct SceneFileSettings {
  std::optional<int> spp, maxDepth;
  std::optional<PathSamplerKind> pathSampler;
  std::optional<LightSelection> lightSelection;
  std::string summary;
};
SceneFileSettings sceneFileSettings(const Scene&);
std::string sceneHashOf(const Scene&);
std::vector<std::string> sceneWarnings(const Scene&);
// Every file the scene was read from (scene file, meshes, material libraries, ...), as opened.
const std::vector<std::string>& sceneInputs(const Scene&);

// Float32 RGB EXR with string metadata (stored as "sph:<key>" header attributes) and the sRGB
// 8-bit PNG preview, both written atomically: see image/image.h.
using image::readExr;
using image::writeExr;
using image::writePng;

}  // namespace sph::render
