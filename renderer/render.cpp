// Rendering: the integrator variant for the scene's effect set, the image in tiles over the
// worker threads, per-pixel accumulation (mean and variance of the pixel estimate), the debug
// pixel, and the output metadata.
// Work per pixel is fixed and no state is shared between pixels, so the image is bit-identical
// for any thread count and tile schedule.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <new>
#include <stdexcept>
#include <time.h>
#include <tuple>

#include "common/clock.h"
#include "common/strings.h"
#include "renderer/path_tracer.h"
#include "renderer/render_limits.h"
#include "samplers/hash.h"
#include "samplers/pixel_sampler.h"
#include "samplers/registry.h"
#include "renderer/scene.h"
#include "renderer/trace.h"

namespace sph::render {

std::string_view toString(Integrator i) { return i == Integrator::Bsdf ? "bsdf" : "mis"; }
std::string_view toString(EffectsMode e) { return e == EffectsMode::All ? "all" : "auto"; }
Integrator parseIntegrator(std::string_view s) {
  if (s == "bsdf") return Integrator::Bsdf;
  if (s == "mis") return Integrator::Mis;
  throw std::invalid_argument("unknown integrator '" + std::string(s) + "' (valid: bsdf, mis)");
}
std::string_view toString(PixelSample p) { return p == PixelSample::Center ? "center" : "jitter"; }
PixelSample parsePixelSample(std::string_view s) {
  if (s == "jitter") return PixelSample::Jitter;
  if (s == "center") return PixelSample::Center;
  throw std::invalid_argument("unknown pixel sample '" + std::string(s) + "' (valid: jitter, center)");
}
EffectsMode parseEffectsMode(std::string_view s) {
  if (s == "auto") return EffectsMode::Auto;
  if (s == "all") return EffectsMode::All;
  throw std::invalid_argument("unknown effects mode '" + std::string(s) + "' (valid: auto, all)");
}
std::string_view toString(LightSampling l) { return l == LightSampling::SolidAngle ? "solid-angle" : "area"; }
std::string_view toString(LightSelection l) {
  return l == LightSelection::Power ? "power" : l == LightSelection::Uniform ? "uniform" : "bvh";
}
LightSelection parseLightSelection(std::string_view s) {
  if (s == "power") return LightSelection::Power;
  if (s == "uniform") return LightSelection::Uniform;
  if (s == "bvh") return LightSelection::Bvh;
  throw std::invalid_argument("unknown light selection '" + std::string(s) + "' (valid: power, uniform, bvh)");
}
std::string_view toString(DiffusePoints d) { return d == DiffusePoints::PathSampler ? "path-sampler" : "generator"; }
LightSampling parseLightSampling(std::string_view s) {
  if (s == "area") return LightSampling::Area;
  if (s == "solid-angle") return LightSampling::SolidAngle;
  throw std::invalid_argument("unknown light sampling '" + std::string(s) + "' (valid: area, solid-angle)");
}
DiffusePoints parseDiffusePoints(std::string_view s) {
  if (s == "generator") return DiffusePoints::Generator;
  if (s == "path-sampler") return DiffusePoints::PathSampler;
  throw std::invalid_argument("unknown diffuse points '" + std::string(s) + "' (valid: generator, path-sampler)");
}

std::vector<IdentityField> renderIdentity(const RenderSettings& st, int width, int height) {
  std::vector<IdentityField> f = {
      {"sampler", st.sampler}, {"rng", st.rng}, {"spp", std::to_string(st.spp)}, {"seed", std::to_string(st.seed)}};
  if (st.pathSeed) f.push_back({"pathSeed", std::to_string(*st.pathSeed)});
  f.push_back({"maxDepth", std::to_string(st.maxDepth)});
  f.push_back({"integrator", std::string(toString(st.integrator))});
  f.push_back({"effectsMode", std::string(toString(st.effects))});
  if (st.pixelSample != PixelSample::Jitter) f.push_back({"pixelSample", std::string(toString(st.pixelSample))});
  f.push_back({"pathSampler", std::string(toString(st.pathSampler))});
  f.push_back({"lightSampling", std::string(toString(st.lightSampling))});
  f.push_back({"diffusePoints", std::string(toString(st.diffusePoints))});
  if (st.lightSelection != LightSelection::Power) f.push_back({"lightSelection", std::string(toString(st.lightSelection))});
  f.push_back({"size", std::to_string(width) + "x" + std::to_string(height), /*inMetadata=*/false});
  return f;
}

std::string identityText(const std::vector<IdentityField>& fields, std::string_view sep,
                         std::initializer_list<std::string_view> skip) {
  std::string text;
  for (const IdentityField& f : fields) {
    if (std::find(skip.begin(), skip.end(), f.name) != skip.end()) continue;
    if (!text.empty()) text += sep;
    text.append(f.name).append("=").append(f.value);
  }
  return text;
}

namespace {

// Compiled variants, cheapest first; a scene uses the first whose bits cover its effect set.
constexpr uint32_t kLights = kAreaLight | kEnvLight | kPointLight;
constexpr uint32_t kVariants[] = {
    kDiffuseR | kAreaLight,
    kDiffuseR | kPointLight,
    kDiffuseR | kEnvLight,
    kDiffuseR | kLights,
    kDiffuseR | kLights | kSpheres | kShadingNormals,
    kDiffuseR | kGlossyR | kSpecularR | kLights | kSpheres | kShadingNormals,
    kDiffuseR | kDiffuseT | kLights | kSpheres | kShadingNormals,
    kDiffuseR | kSpecularT | kLights | kSpheres | kShadingNormals,
    // Spot and distant lights only in their own variant, so the scenes without them pay nothing.
    kDiffuseR | kLights | kSpotLight | kDistantLight | kSpheres | kShadingNormals,
    // Textures only in their own variants: the others never evaluate one (Bsdf::resolve).
    kDiffuseR | kLights | kSpheres | kShadingNormals | kTextures,
    kAllEffects,
};

struct Job {
  const Scene& scene;
  const RenderSettings& st;
  const Method& method;
  const GeneratorInfo& gen;
  int w, h;
  RenderOutput& out;
  std::vector<double>* sum;  // 6 doubles per pixel: sum rgb, sum of squares rgb
  std::vector<uint32_t>* count;
  const std::atomic<bool>* cancel;
  std::function<void(double)> progress;
  int row0 = 0, rows = 0;  // rendered rows [row0, row0 + rows) (RenderSettings::rowBegin/rowEnd); sum/count hold only these

  // sphereUsed is taken from the scene, not from the compiled variant, so --effects=auto and all
  // deal the same directions.
  PixelSampler makeSampler() const {
    // Environment sets only where next-event estimation samples a constant environment.
    const bool envSets = st.integrator == Integrator::Mis && sceneEnvironmentUsesSampler(scene);
    PixelSampler s(method, gen, st.seed, st.spp, st.maxDepth, (scene.effects & kSphereDirectionBits) != 0, envSets);
    // The direction sets' points stay on `seed` when they come from the path sampler.
    if (st.diffusePoints == DiffusePoints::PathSampler) s.usePathSampler(PathSampler(st.pathSampler, st.seed, w, h, st.spp));
    return s;
  }
  PathSampler makePathSampler() const { return PathSampler(st.pathSampler, st.pathSeed.value_or(st.seed), w, h, st.spp); }
};

struct TileStats {
  uint64_t rays = 0, paths = 0, nonFinite = 0;
  std::vector<NonFiniteSample> bad;
};

// Adds one sample's radiance to its pixel; a non-finite one is counted and reported instead.
inline bool accumulate(double* acc, V3 L) {
  if (!isFinite(L)) return false;
  for (int c = 0; c < 3; ++c) acc[c] += L[c], acc[3 + c] += double(L[c]) * L[c];
  return true;
}

// One pixel (and optionally one sample), traced.
template <uint32_t F, bool MIS>
void renderDebugPixel(Job& job, const PathTracer<F, MIS>& pt) {
  EventTrace tr;
  NoTrace quiet;
  PixelSampler dirs = job.makeSampler();
  PathSampler ps = job.makePathSampler();
  const int x = job.st.debugX, y = job.st.debugY, only = job.st.debugSample;
  const uint64_t pix = uint64_t(y) * uint64_t(job.w) + uint64_t(x);
  dirs.startPixel(pix);
  double* acc = job.sum->data() + 6 * pix;
  RenderStats& stats = job.out.stats;
  for (int i = 0; i < job.st.spp; ++i) {
    if (only >= 0 && i != only) {
      // In stream mode the samples before `only` advance the pixel's stream: run them untraced.
      uint64_t ignored = 0;
      if (dirs.streaming() && i < only)
        (void)pt.sample(dirs, ps, x, y, job.w, job.h, i, ignored, quiet);
      continue;
    }
    tr.emit([&] {
      TraceEvent e(TraceEvent::SampleBegin);
      e.x = x, e.y = y, e.sample = i;
      return e;
    });
    const V3 L = pt.sample(dirs, ps, x, y, job.w, job.h, i, stats.rays, tr);
    tr.emit([&] {
      TraceEvent e(TraceEvent::SampleEnd);
      e.L = L, e.finite = isFinite(L);
      return e;
    });
    ++stats.paths;
    if (accumulate(acc, L)) {
      ++(*job.count)[pix];
    } else {
      ++stats.nonFinite;
      job.out.nonFiniteSamples.push_back({x, y, i});
    }
  }
  job.out.debugTrace = formatTrace(tr.events);
  int depth = -1;
  RenderOutput::FirstBounce first;
  V3 p(0.f);
  auto arr = [](V3 v) { return std::array<float, 3>{v.x, v.y, v.z}; };
  for (const TraceEvent& e : tr.events) {
    if (e.kind == TraceEvent::SampleBegin) {
      depth = -1, first = {};
    } else if (e.kind == TraceEvent::Hit) {
      depth = e.depth;
      if (depth == 0) p = e.p;
    } else if (e.kind == TraceEvent::Direction && depth == 0 && !first.found) {
      first.found = true, first.w = {e.w[0], e.w[1], e.w[2]}, first.p = arr(p);
      first.t = arr(e.frame[0]), first.b = arr(e.frame[1]), first.n = arr(e.frame[2]);
    } else if (e.kind == TraceEvent::SampleEnd) {
      job.out.debugFirstBounces.push_back(first);
    }
  }
}

// The pixels of tile t (kTile x kTile, row-major tiles). False: cancelled.
constexpr int kTile = 8;  // 8x8: a short tail when the last tiles run (2 cores, 128x128 = 256 tiles)
template <uint32_t F, bool MIS>
bool renderTile(Job& job, const PathTracer<F, MIS>& pt, PixelSampler& dirs, PathSampler& ps, int t,
                std::atomic<bool>& stop, TileStats& ts) {
  const int tx = (job.w + kTile - 1) / kTile;
  const int x0 = (t % tx) * kTile, y0 = job.row0 + (t / tx) * kTile;
  for (int y = y0; y < std::min(y0 + kTile, job.row0 + job.rows); ++y)
    for (int x = x0; x < std::min(x0 + kTile, job.w); ++x) {
      if (stop.load(std::memory_order_relaxed) || (job.cancel && job.cancel->load(std::memory_order_relaxed))) {
        stop = true;
        return false;
      }
      const uint64_t pix = uint64_t(y) * uint64_t(job.w) + uint64_t(x);
      dirs.startPixel(pix);
      const uint64_t local = pix - uint64_t(job.row0) * uint64_t(job.w);  // index in the rendered rows
      double* acc = job.sum->data() + 6 * local;
      uint32_t n = 0;
      constexpr int kPacket = PathTracer<F, MIS>::kPacket;
      for (int i0 = 0; i0 < job.st.spp; i0 += kPacket) {
        V3 L[kPacket];
        const int m = std::min(kPacket, job.st.spp - i0);
        if (pt.packets() && m > 1) {  // a packet of one ray would cost more than the single-ray query
          pt.samplePacket(dirs, ps, x, y, job.w, job.h, i0, m, L, ts.rays);
        } else {
          NoTrace quiet;
          for (int j = 0; j < m; ++j) L[j] = pt.sample(dirs, ps, x, y, job.w, job.h, i0 + j, ts.rays, quiet);
        }
        for (int j = 0; j < m; ++j) {  // in sample order: the sums are the same doubles for any packet size
          if (accumulate(acc, L[j])) {
            ++n;
          } else {
            ++ts.nonFinite;
            if (ts.bad.size() < 32) ts.bad.push_back({x, y, i0 + j});
          }
        }
      }
      ts.paths += uint64_t(job.st.spp);
      (*job.count)[local] = n;
    }
  return true;
}

template <uint32_t F, bool MIS>
void runVariant(Job& job) {
  const PathTracer<F, MIS> pt(job.scene, job.method, job.st.maxDepth, job.st.lightSampling, job.st.lightSelection,
                             job.st.pixelSample == PixelSample::Center);
  if (job.st.debugX >= 0) return renderDebugPixel(job, pt);
  const int nTiles = ((job.w + kTile - 1) / kTile) * ((job.rows + kTile - 1) / kTile);
  std::atomic<bool> stop{false};
  std::atomic<int> done{0};
  std::mutex mu;
  RenderStats& stats = job.out.stats;
  const int threads = job.st.threads > 0 ? job.st.threads : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, nTiles, 1), [&](const tbb::blocked_range<int>& r) {
      PixelSampler dirs = job.makeSampler();
      PathSampler ps = job.makePathSampler();
      for (int t = r.begin(); t < r.end(); ++t) {
        TileStats ts;
        renderTile(job, pt, dirs, ps, t, stop, ts);
        std::lock_guard<std::mutex> lock(mu);
        stats.rays += ts.rays, stats.paths += ts.paths, stats.nonFinite += ts.nonFinite;
        for (const auto& b : ts.bad)
          if (job.out.nonFiniteSamples.size() < 32) job.out.nonFiniteSamples.push_back(b);
        const int d = ++done;
        if (job.progress) job.progress(double(d) / nTiles);
      }
    }, tbb::simple_partitioner());
  });
  stats.partial = stop.load();
  // Deterministic order of the reported non-finite samples.
  std::sort(job.out.nonFiniteSamples.begin(), job.out.nonFiniteSamples.end(), [](const auto& a, const auto& b) {
    return std::tie(a.y, a.x, a.sample) < std::tie(b.y, b.x, b.sample);
  });
}

template <size_t I = 0>
void dispatch(uint32_t variant, Integrator integrator, Job& job) {
  if constexpr (I < std::size(kVariants)) {
    if (variant == kVariants[I]) {
      if (integrator == Integrator::Mis) runVariant<kVariants[I], true>(job);
      else runVariant<kVariants[I], false>(job);
      return;
    }
    dispatch<I + 1>(variant, integrator, job);
  } else {
    throw std::logic_error("no integrator variant for effect set");
  }
}

void validate(const RenderSettings& st, int w, int h) {
  if (st.spp < 1) throw std::invalid_argument("--spp must be >= 1");
  if (st.maxDepth < 0 || st.maxDepth > 1024) throw std::invalid_argument("--max-depth must be in [0, 1024]");
  if (st.threads < 0 || st.threads > kMaxThreads)
    throw std::invalid_argument("--threads must be in [0, " + std::to_string(kMaxThreads) + "]");
  if (w > 1 << 15 || h > 1 << 15) throw std::invalid_argument("image size too large");
  if (st.debugX >= 0 && (st.debugX >= w || st.debugY < 0 || st.debugY >= h))
    throw std::invalid_argument("--debug-pixel outside the " + std::to_string(w) + "x" + std::to_string(h) + " image");
  if (st.debugSample >= st.spp) throw std::invalid_argument("--debug-sample must be < spp");
}

// The first compiled variant whose bits cover the scene's effects (all: the general one).
uint32_t chooseVariant(const Scene& scene, EffectsMode mode) {
  if (mode == EffectsMode::Auto)
    for (uint32_t v : kVariants)
      if ((v & scene.effects) == scene.effects) return v;
  return kAllEffects;
}

// Pixel means and the variance of each mean from the per-pixel sums.
// (The images were allocated, zeroed, with the accumulators: see allocateFilm.)
void finishImages(const std::vector<double>& sum, const std::vector<uint32_t>& count, int w, int h, RenderOutput& out) {
  for (size_t p = 0; p < size_t(w) * h; ++p) {
    const double n = count[p];
    if (n == 0) continue;
    for (int c = 0; c < 3; ++c) {
      const double mean = sum[6 * p + c] / n;
      out.image.rgb[3 * p + c] = float(mean);
      if (n > 1) {
        const double var = std::max(0.0, (sum[6 * p + 3 + c] - n * mean * mean) / (n - 1));
        out.variance.rgb[3 * p + c] = float(var / n);
      }
    }
  }
}

void fillMetadata(const Scene& scene, const RenderSettings& st, int w, int h, RenderOutput& out) {
  auto& md = out.metadata;
  for (const IdentityField& f : renderIdentity(st, w, h))
    if (f.inMetadata) md[std::string(f.name)] = f.value;
  md["effects"] = out.effectsSummary;
  md["variant"] = out.variant;
  md["renderSeconds"] = sph::fmtDouble(out.stats.seconds, 6);
  md["renderCpuSeconds"] = sph::fmtDouble(out.stats.cpuSeconds, 6);
  md["sceneHash"] = scene.hash;
  md["scene"] = scene.path;
  md["partial"] = out.stats.partial ? "true" : "false";
  md["paths"] = std::to_string(out.stats.paths);
  md["rays"] = std::to_string(out.stats.rays);
  md["nonFinite"] = std::to_string(out.stats.nonFinite);
}

// The accumulators and the image and variance outputs, all allocated before any sample is traced, so
// a film the system cannot give fails at once, naming itself, rather than after the render.
void allocateFilm(int w, int rows, std::vector<double>& sum, std::vector<uint32_t>& count, RenderOutput& out) {
  const size_t px = size_t(w) * size_t(rows);
  try {
    sum.assign(px * 6, 0.0);
    count.assign(px, 0);
    out.image = {w, rows, std::vector<float>(px * 3, 0.0f), {}};
    out.variance = {w, rows, std::vector<float>(px * 3, 0.0f), {}};
  } catch (const std::bad_alloc&) {
    char what[160];
    std::snprintf(what, sizeof what, "%dx%d x 76 B = %.2f GiB", w, rows, double(px) * 76 / (1u << 30));
    throw std::runtime_error(std::string("cannot allocate the film (per-pixel accumulators and image + variance "
                                         "outputs, ") + what +
                             "): the system refused the memory (physical memory, swap or a ulimit); --max-memory "
                             "admitted it, so it is set above what this process may use");
  }
}

}  // namespace

RenderOutput render(const Scene& scene, const RenderSettings& st, const std::atomic<bool>* cancel,
                    std::function<void(double)> progress) {
  const Method& method = findMethod(st.sampler);  // throw listing valid names
  const GeneratorInfo& gen = findGenerator(st.rng);
  const int w = st.width > 0 ? st.width : scene.width, h = st.height > 0 ? st.height : scene.height;
  validate(st, w, h);
  const int row0 = st.rowEnd > 0 ? st.rowBegin : 0, rows = st.rowEnd > 0 ? st.rowEnd - st.rowBegin : h;
  if (st.rowEnd > 0 && (st.rowBegin < 0 || st.rowEnd > h || rows < 1))
    throw std::invalid_argument("row range [" + std::to_string(st.rowBegin) + ", " + std::to_string(st.rowEnd) +
                                ") is not inside the " + std::to_string(h) + " rows of the image");
  if (st.rowEnd > 0 && st.debugX >= 0) throw std::invalid_argument("a row range and --debug-pixel do not combine");
  const uint32_t variant = chooseVariant(scene, st.effects);

  RenderOutput out;
  std::vector<double> sum;
  std::vector<uint32_t> count;
  allocateFilm(w, rows, sum, count, out);
  Job job{scene, st, method, gen, w, h, out, &sum, &count, cancel, std::move(progress), row0, rows};
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = sph::processCpuSeconds();
  dispatch(variant, st.integrator, job);
  out.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.stats.cpuSeconds = sph::processCpuSeconds() - c0;

  finishImages(sum, count, w, rows, out);
  out.sceneHash = scene.hash;
  out.effectsSummary = effectsToString(scene.effects);
  out.variant = effectsToString(variant);
  fillMetadata(scene, st, w, h, out);
  return out;
}

}  // namespace sph::render
