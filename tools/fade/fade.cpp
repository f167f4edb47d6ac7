#include "tools/fade/fade.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <stdexcept>
#include <string_view>
#include <tuple>

#include "common/clock.h"
#include "common/files.h"
#include "common/strings.h"
#include "tools/datadir/datadir.h"
#include "discrepancy/cap.h"
#include "discrepancy/worst_case.h"
#include "image/image.h"
#include "samplers/registry.h"
#include "tools/fade/stats.h"

namespace sph::fade {

namespace {

using render::Integrator;
using render::PixelSample;
using render::RenderSettings;
namespace fs = std::filesystem;

const std::map<std::string, std::string>& sceneFiles() {
  static const std::map<std::string, std::string> files{
      {"hemisphere-ao", "scenes/hemisphere/hemisphere-ao.json"},
      {"hemisphere-sun", "scenes/hemisphere/hemisphere-sun.json"},
      {"cornell-box", "scenes/cornell-box/cornell-box.json"}};
  return files;
}

// The ambient-occlusion scene (scenes/hemisphere/hemisphere-ao.json): plane albedo, environment
// radiance, occluder centre and radius. A plane point p sees rho E (1 - a_z (1 - h^2)) with
// a = (c - p)/|c - p| and h = sqrt(1 - r^2/|c - p|^2) (docs/quadrature/README.md, section 5).
constexpr double kAoRho = 0.8, kAoEnv = 1.0, kAoRadius = 0.5;
constexpr double kAoCentre[3] = {0, 1, 0};

// Seeds: direction seeds 1..A; path seeds nested in them (1001 + s B + t: every render of the
// grid has its own, so the rows are independent; a path seed shared by the rows would put a
// common error in every row, which the decomposition would count as bias); references
// 0xFADE0000 + half. No two kinds of render share a stream.
uint64_t dirSeed(int s) { return 1 + uint64_t(s); }
uint64_t pathSeed(int s, int t, int B) { return 1001 + uint64_t(s) * uint64_t(B) + uint64_t(t); }
constexpr uint64_t kReferenceSeed = 0xFADE0000ull;

RenderSettings baseSettings(const Options& o, const Step& st) {
  RenderSettings s;
  s.width = o.width, s.height = o.height;
  s.maxDepth = st.depth;
  s.integrator = st.integrator;
  s.pixelSample = st.pixelSample;
  s.threads = 1;
  return s;
}

double sq(double x) { return x * x; }

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

// Two reference halves (rendered, or read from the cache when the cache holds this exact render).
image::Image referenceHalf(const render::Scene& scene, const Options& o, const Step& st, int half,
                           const std::function<void(const std::string&)>& log) {
  RenderSettings s = baseSettings(o, st);
  s.sampler = "cosine", s.rng = "sobol-owen", s.pathSampler = PathSamplerKind::SobolOwen;
  s.integrator = Integrator::Mis;
  s.spp = o.refSpp, s.seed = kReferenceSeed + uint64_t(half);
  s.threads = o.threads;
  const std::string key = render::sceneHashOf(scene) + "|" + std::to_string(o.width) + "x" + std::to_string(o.height) +
                          "|d" + std::to_string(st.depth) + "|" + std::string(render::toString(st.pixelSample)) +
                          "|spp" + std::to_string(o.refSpp) + "|seed" + std::to_string(s.seed) + "|cosine/sobol-owen/mis";
  fs::path cached;
  if (!o.cacheDir.empty()) {
    char name[256];
    std::snprintf(name, sizeof name, "ref-%s-%dx%d-d%d-%s-%dspp-%d.exr", st.scene.c_str(), o.width, o.height, st.depth,
                  std::string(render::toString(st.pixelSample)).c_str(), o.refSpp, half);
    cached = fs::path(o.cacheDir) / name;
    if (fs::exists(cached)) {
      image::Metadata md;
      image::Image img = image::readExr(cached.string(), &md);
      if (md["fadeKey"] == key && img.width == o.width && img.height == o.height) return img;
      if (log) log("reference " + cached.string() + " is of another render: rendering it again");
    }
  }
  render::RenderOutput r = render::render(scene, s);
  if (r.stats.nonFinite) throw std::runtime_error("reference of " + st.label() + ": non-finite samples");
  if (!cached.empty()) {
    fs::create_directories(cached.parent_path());
    r.metadata["fadeKey"] = key;
    image::writeExr(cached.string(), r.image, r.metadata);
  }
  return r.image;
}

struct Reference {
  std::vector<double> value, var;  // per scalar (pixel, channel)
  int exactPixels = 0;
  double exactZ2 = 0;
};

// Closed-form pixel values of the ambient-occlusion plane at depth 1 with centred pixels (NaN
// where the centre ray does not hit the plane): the hit point from the renderer's own debug pixel.
std::vector<double> aoClosedForm(const render::Scene& scene, const Options& o) {
  std::vector<double> exact(size_t(o.width) * o.height, std::numeric_limits<double>::quiet_NaN());
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      RenderSettings s = baseSettings(o, {"", 1, Integrator::Bsdf, PixelSample::Center});
      s.spp = 1, s.debugX = x, s.debugY = y;
      const render::RenderOutput r = render::render(scene, s);
      if (r.debugFirstBounces.empty() || !r.debugFirstBounces[0].found) continue;
      const auto& f = r.debugFirstBounces[0];
      if (std::fabs(f.p[1]) > 1e-4 || f.n[0] != 0 || f.n[1] != 1 || f.n[2] != 0) continue;  // not the plane
      const double d[3] = {kAoCentre[0] - f.p[0], kAoCentre[1] - f.p[1], kAoCentre[2] - f.p[2]};
      const double dist2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2], dist = std::sqrt(dist2);
      const double az = d[1] / dist, oneMinusH2 = kAoRadius * kAoRadius / dist2;
      exact[size_t(y) * o.width + x] = kAoRho * kAoEnv * (1 - az * oneMinusH2);
    }
  return exact;
}

Reference makeReference(const render::Scene& scene, const Options& o, const Step& st,
                        const std::function<void(const std::string&)>& log) {
  const image::Image a = referenceHalf(scene, o, st, 0, log), b = referenceHalf(scene, o, st, 1, log);
  Reference ref;
  ref.value.resize(a.rgb.size()), ref.var.resize(a.rgb.size());
  for (size_t i = 0; i < a.rgb.size(); ++i) {
    ref.value[i] = 0.5 * (double(a.rgb[i]) + double(b.rgb[i]));
    ref.var[i] = 0.25 * sq(double(a.rgb[i]) - double(b.rgb[i]));
  }
  if (st.scene == "hemisphere-ao" && st.depth == 1 && st.pixelSample == PixelSample::Center) {
    const std::vector<double> exact = aoClosedForm(scene, o);
    double err2 = 0, var = 0;
    for (size_t p = 0; p < exact.size(); ++p) {
      if (std::isnan(exact[p])) continue;
      ++ref.exactPixels;
      for (int c = 0; c < 3; ++c) {
        const size_t i = 3 * p + size_t(c);
        err2 += sq(ref.value[i] - exact[p]), var += ref.var[i];
        ref.value[i] = exact[p], ref.var[i] = 0;
      }
    }
    // The reference's squared error over its estimated variance, pooled over the closed-form
    // pixels (a per-pixel ratio would divide by one-degree-of-freedom estimates): about 1.
    ref.exactZ2 = var > 0 ? err2 / var : 0;
  }
  return ref;
}

// The sampler's discrepancies: RMS over the dumped depth-0 sets of dumpPixels bottom-row pixels
// (all hit the ambient-occlusion scene's plane) and the A direction seeds. A set depends only on
// (method, generator, N, seed, pixel index, depth), not on the scene.
std::array<double, kDiscrepancies> discrepancies(const render::Scene& aoScene, const Options& o, const std::string& method,
                                                 const std::string& rng, int n) {
  const Method& m = findMethod(method);
  std::vector<std::array<double, kDiscrepancies>> per(size_t(o.dirSeeds) * o.dumpPixels);
  tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::this_task_arena::max_concurrency());
  arena.execute([&] {
    tbb::parallel_for(size_t(0), per.size(), [&](size_t j) {
      const int s = int(j / o.dumpPixels), k = int(j % o.dumpPixels);
      RenderSettings st = baseSettings(o, {"", 1, Integrator::Bsdf, PixelSample::Center});
      st.sampler = method, st.rng = rng, st.spp = n, st.seed = dirSeed(s);
      st.debugX = int((2 * k + 1) * o.width / (2 * o.dumpPixels)), st.debugY = o.height - 1;
      const render::RenderOutput r = render::render(aoScene, st);
      std::vector<Vec3> pts;
      for (const auto& f : r.debugFirstBounces) {
        if (!f.found)
          throw std::runtime_error("direction set of pixel " + std::to_string(st.debugX) + "," + std::to_string(st.debugY) +
                                   ": a sample drew no first-bounce direction");
        const double len = std::sqrt(f.w[0] * f.w[0] + f.w[1] * f.w[1] + f.w[2] * f.w[2]);
        pts.push_back({f.w[0] / len, f.w[1] / len, f.w[2] / len});
      }
      const std::vector<double> eq = disc::equalWeights(pts.size());
      const std::vector<double> wh = disc::pdfWeights(pts, disc::Measure::Hemisphere, m, Domain::Hemisphere);
      const std::vector<double> wc = disc::pdfWeights(pts, disc::Measure::Cosine, m, Domain::Hemisphere);
      per[j] = {disc::worstCase(pts, eq, disc::Measure::Sphere).D, disc::worstCase(pts, wh, disc::Measure::Hemisphere).D,
                disc::worstCase(pts, wc, disc::Measure::Cosine).D,
                std::sqrt(disc::capDiscrepancy2(pts, wc, disc::Measure::Cosine))};
    });
  });
  std::array<double, kDiscrepancies> rms{};
  for (const auto& d : per)
    for (int i = 0; i < kDiscrepancies; ++i) rms[i] += d[i] * d[i];
  for (double& v : rms) v = std::sqrt(v / double(per.size()));
  return rms;
}

// The A x B grid of one sampler at one step, reduced to its row.
SamplerRow measure(const render::Scene& scene, const Options& o, const Step& st, const Reference& ref,
                   const std::string& method, const std::string& rng, int n) {
  const int A = o.dirSeeds, B = o.pathSeeds;
  std::vector<image::Image> imgs(size_t(A) * B);
  std::vector<double> cpu(imgs.size());
  tbb::task_arena arena(o.threads > 0 ? o.threads : tbb::this_task_arena::max_concurrency());
  arena.execute([&] {
    tbb::parallel_for(size_t(0), imgs.size(), [&](size_t j) {
      RenderSettings s = baseSettings(o, st);
      s.sampler = method, s.rng = rng, s.spp = n;
      s.seed = dirSeed(int(j) / B), s.pathSeed = pathSeed(int(j) / B, int(j) % B, B);
      render::RenderOutput r = render::render(scene, s);
      if (r.stats.nonFinite)
        throw std::runtime_error(st.label() + " " + method + "/" + rng + ": " + std::to_string(r.stats.nonFinite) +
                                 " non-finite samples");
      cpu[j] = r.stats.cpuSeconds;
      imgs[j] = std::move(r.image);
    });
  });
  ImageErrors acc(A, B);
  std::vector<double> x(imgs.size());
  std::array<double, 2> half{};
  const size_t split = size_t(A / 2) * B;  // renders of the first half of the direction seeds
  for (size_t i = 0; i < ref.value.size(); ++i) {
    for (size_t j = 0; j < imgs.size(); ++j) x[j] = imgs[j].rgb[i];
    acc.add(x, ref.value[i], ref.var[i]);
    for (size_t j = 0; j < imgs.size(); ++j) half[j < split] += sq(x[j] - ref.value[i]) / double(j < split ? split : imgs.size() - split);
    half[0] -= ref.var[i], half[1] -= ref.var[i];
  }
  SamplerRow row;
  row.step = st, row.method = method, row.rng = rng, row.n = n;
  row.mse = acc.mse(), row.variance = acc.variance(), row.sphere = acc.sphere(), row.other = acc.other();
  row.bias2 = acc.bias2(), row.refVar = acc.referenceVariance();
  row.halfMse = {half[1] / double(ref.value.size()), half[0] / double(ref.value.size())};
  for (double c : cpu) row.cpuSeconds += c;
  return row;
}

StepSummary summarize(const Step& st, int n, const std::vector<const SamplerRow*>& rows, const Reference& ref) {
  StepSummary s;
  s.step = st, s.n = n, s.samplers = int(rows.size());
  std::vector<double> mse, sphere, share, h0, h1;
  for (const SamplerRow* r : rows) {
    mse.push_back(r->mse), sphere.push_back(r->sphere), share.push_back(r->otherShare());
    h0.push_back(r->halfMse[0]), h1.push_back(r->halfMse[1]);
    s.cpuSeconds += r->cpuSeconds;
  }
  s.rhoSplit = spearman(h0, h1);
  for (int i = 0; i < kDiscrepancies; ++i) {
    std::vector<double> d;
    d.reserve(rows.size());
    for (const SamplerRow* r : rows) d.push_back(r->d[i]);
    s.rhoMse[i] = spearman(mse, d);
    s.rhoSphere[i] = spearman(sphere, d);
  }
  std::sort(share.begin(), share.end());
  if (!share.empty()) {
    const size_t k = share.size();
    s.shareMedian = k % 2 ? share[k / 2] : 0.5 * (share[k / 2 - 1] + share[k / 2]);
    s.shareMin = share.front(), s.shareMax = share.back();
  }
  const double minMse = mse.empty() ? 0 : *std::min_element(mse.begin(), mse.end());
  const double maxMse = mse.empty() ? 0 : *std::max_element(mse.begin(), mse.end());
  s.mseSpread = minMse > 0 ? maxMse / minMse : std::numeric_limits<double>::quiet_NaN();
  s.refVarToMinMse = rows.empty() || minMse <= 0 ? std::numeric_limits<double>::quiet_NaN() : rows[0]->refVar / minMse;
  s.exactPixels = ref.exactPixels;
  s.pixels = int(ref.value.size() / 3);
  s.exactCheckZ2 = ref.exactZ2;
  return s;
}

std::string num(double v) { return std::isfinite(v) ? sph::fmtDouble(v, 9) : "nan"; }
std::string fixed(double v, int digits) {
  if (!std::isfinite(v)) return "n/a";
  char b[32];
  std::snprintf(b, sizeof b, "%+.*f", digits, v);
  return b;
}

}  // namespace

std::string Step::label() const {
  return scene + " d" + std::to_string(depth) + " " + std::string(render::toString(integrator)) + " " +
         std::string(render::toString(pixelSample));
}

std::vector<std::string> sceneNames() {
  std::vector<std::string> v;
  for (const auto& [name, file] : sceneFiles()) v.push_back(name);
  return v;
}

std::string scenePath(const std::string& name) {
  const auto it = sceneFiles().find(name);
  if (it == sceneFiles().end())
    throw std::invalid_argument("--scenes: unknown scene '" + name + "' (valid: " + join(sceneNames(), ", ") + ")");
  return dataFile(it->second).string();
}

void validate(const Options& o) {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument(what);
  };
  need(!o.scenes.empty() && !o.depths.empty() && !o.integrators.empty() && !o.pixelSamples.empty(),
       "--scenes, --depths, --integrators, --pixel-samples: each needs at least one value");
  need(!o.rngs.empty() && !o.ns.empty(), "--rngs, --n: each needs at least one value");
  for (const auto& s : o.scenes)
    if (!sceneFiles().count(s))
      throw std::invalid_argument("--scenes: unknown scene '" + s + "' (valid: " + join(sceneNames(), ", ") + ")");
  for (int d : o.depths) need(d >= 1 && d <= 1024, "--depths: each must be in [1, 1024]");
  for (int n : o.ns) need(n >= 2 && n <= 1 << 16, "--n: each must be in [2, 65536]");
  need(o.width >= 1 && o.width <= 4096 && o.height >= 1 && o.height <= 4096, "--width/--height: must be in [1, 4096]");
  need(o.dirSeeds >= 2 && o.dirSeeds <= 1000, "--dir-seeds: must be in [2, 1000]");
  need(o.pathSeeds >= 2 && o.pathSeeds <= 1000, "--path-seeds: must be in [2, 1000]");
  need(o.refSpp >= 1 && o.refSpp <= 1 << 24, "--ref-spp: must be in [1, 2^24]");
  need(o.dumpPixels >= 1 && o.dumpPixels <= o.width, "--dump-pixels: must be in [1, width]");
  need(o.threads >= 0 && o.threads <= 1024, "--threads: must be in [0, 1024]");
  try {
    for (const auto& m : o.methods) findMethod(m);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("--methods: ") + e.what());
  }
  try {
    for (const auto& g : o.rngs) findGenerator(g);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("--rngs: ") + e.what());
  }
}

Results run(const Options& o, const std::function<void(const std::string&)>& log) {
  validate(o);
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = processCpuSeconds();
  std::vector<std::string> methods = o.methods;
  if (methods.empty())
    for (const Method* m : allMethods()) methods.emplace_back(m->name());

  // Discrepancies first: they depend on the sampler only.
  const auto aoScene = render::loadScene(scenePath("hemisphere-ao"));
  std::map<std::tuple<std::string, std::string, int>, std::array<double, kDiscrepancies>> dvals;
  for (int n : o.ns)
    for (const auto& g : o.rngs)
      for (const auto& m : methods) dvals[{m, g, n}] = discrepancies(*aoScene, o, m, g, n);
  if (log) {
    char b[128];
    std::snprintf(b, sizeof b, "discrepancies of %zu samplers: %.1f s CPU", dvals.size(), processCpuSeconds() - c0);
    log(b);
  }

  Results res;
  for (const auto& sceneName : o.scenes) {
    const auto scene = render::loadScene(scenePath(sceneName));
    for (int depth : o.depths)
      for (PixelSample ps : o.pixelSamples) {
        const double cr = processCpuSeconds();
        const Reference ref = makeReference(*scene, o, {sceneName, depth, Integrator::Bsdf, ps}, log);
        for (Integrator integ : o.integrators) {
          const Step st{sceneName, depth, integ, ps};
          const double cs = processCpuSeconds();
          const size_t first = res.rows.size();
          for (int n : o.ns)
            for (const auto& g : o.rngs)
              for (const auto& m : methods) {
                SamplerRow row = measure(*scene, o, st, ref, m, g, n);
                row.d = dvals.at({m, g, n});
                res.rows.push_back(row);
              }
          for (int n : o.ns) {
            std::vector<const SamplerRow*> rows;
            for (size_t i = first; i < res.rows.size(); ++i)
              if (res.rows[i].n == n) rows.push_back(&res.rows[i]);
            res.steps.push_back(summarize(st, n, rows, ref));
          }
          if (log) {
            char b[256];
            std::snprintf(b, sizeof b, "%s: %zu samplers, %.1f s CPU (reference %.1f s)", st.label().c_str(),
                          res.rows.size() - first, processCpuSeconds() - cs,
                          integ == o.integrators.front() ? cs - cr : 0.0);
            log(b);
          }
        }
      }
  }
  res.cpuSeconds = processCpuSeconds() - c0;
  res.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

namespace {

// CSV fields, each appended after a comma (the first of a line without).
struct CsvLine {
  std::string& s;
  bool first = true;
  CsvLine& operator<<(std::string_view field) {
    if (!first) s.push_back(',');
    s.append(field);
    first = false;
    return *this;
  }
  CsvLine& operator<<(double v) { return *this << std::string_view(num(v)); }
  CsvLine& operator<<(int v) { return *this << std::string_view(std::to_string(v)); }
  ~CsvLine() { s.push_back('\n'); }
};

void stepFields(CsvLine& l, const Step& st) {
  l << st.scene << st.depth << render::toString(st.integrator) << render::toString(st.pixelSample);
}

}  // namespace

std::string rowsCsv(const Results& r) {
  std::string s =
      "scene,depth,integrator,pixel_sample,method,rng,n,mse,variance,sphere,other,other_share,bias2,ref_var,"
      "mse_half1,mse_half2,D_sphere,D_hemi,D_cos,D_cap,render_cpu_s\n";
  for (const SamplerRow& x : r.rows) {
    CsvLine l{s};
    stepFields(l, x.step);
    l << x.method << x.rng << x.n;
    for (double v : {x.mse, x.variance, x.sphere, x.other, x.otherShare(), x.bias2, x.refVar, x.halfMse[0], x.halfMse[1]})
      l << v;
    for (double v : x.d) l << v;
    l << x.cpuSeconds;
  }
  return s;
}

std::string stepsCsv(const Results& r) {
  std::string s = "scene,depth,integrator,pixel_sample,n,samplers";
  for (const char* d : kDiscrepancyNames) s.append(",rho_mse_").append(d);
  for (const char* d : kDiscrepancyNames) s.append(",rho_sphere_").append(d);
  s += ",rho_split,mse_spread,other_share_median,other_share_min,other_share_max,ref_var_to_min_mse,exact_pixels,pixels,"
       "exact_check_z2,render_cpu_s\n";
  for (const StepSummary& x : r.steps) {
    CsvLine l{s};
    stepFields(l, x.step);
    l << x.n << x.samplers;
    for (double v : x.rhoMse) l << v;
    for (double v : x.rhoSphere) l << v;
    for (double v : {x.rhoSplit, x.mseSpread, x.shareMedian, x.shareMin, x.shareMax, x.refVarToMinMse}) l << v;
    l << x.exactPixels << x.pixels << x.exactCheckZ2 << x.cpuSeconds;
  }
  return s;
}

std::string markdown(const Results& r, const Options& o) {
  char b[512];
  std::string s = "# Fade study: summary\n\n";
  size_t samplers = 0;
  for (const auto& x : r.steps) samplers = std::max(samplers, size_t(x.samplers));
  std::snprintf(b, sizeof b,
                "%dx%d pixels; %zu samplers per N (%s); N = %s; grid of %d direction seeds x %d path seeds per "
                "sampler; references 2 x %d spp; %zu steps; %.0f s CPU, %.0f s wall.\n\n",
                o.width, o.height, samplers, join(o.rngs, ", ").c_str(),
                [&] {
                  std::vector<std::string> v;
                  for (int n : o.ns) v.push_back(std::to_string(n));
                  return join(v, ", ");
                }().c_str(),
                o.dirSeeds, o.pathSeeds, o.refSpp, r.steps.size() / std::max<size_t>(o.ns.size(), 1), r.cpuSeconds,
                r.wallSeconds);
  s += b;
  s += "Spearman rank correlation over the samplers of the image MSE with each discrepancy (MSE), and of the "
       "part of the MSE the direction sets control (sphere part) with D_cos and D_cap; split halves: Spearman of "
       "the MSEs from the two halves of the direction seeds (how reproducible the ranking is); other share: the fraction of the "
       "variance from the other dimensions, median [min, max] over the samplers.\n\n";
  s += "| step | N | MSE: D_sphere | D_hemi | D_cos | D_cap | sphere part: D_cos | D_cap | split halves | MSE max/min | other share |\n";
  s += "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& x : r.steps) {
    std::snprintf(b, sizeof b, "| %s | %d | %s | %s | %s | %s | %s | %s | %s | %.2f | %.3f [%.3f, %.3f] |\n",
                  x.step.label().c_str(), x.n, fixed(x.rhoMse[0], 2).c_str(), fixed(x.rhoMse[1], 2).c_str(),
                  fixed(x.rhoMse[2], 2).c_str(), fixed(x.rhoMse[3], 2).c_str(), fixed(x.rhoSphere[2], 2).c_str(),
                  fixed(x.rhoSphere[3], 2).c_str(), fixed(x.rhoSplit, 2).c_str(), x.mseSpread, x.shareMedian, x.shareMin,
                  x.shareMax);
    s += b;
  }
  s += "\nReference checks: reference variance / smallest sampler MSE per step (the reference's variance is "
       "subtracted from each MSE), and on closed-form pixels the reference's squared error over its estimated variance (about 1).\n\n";
  s += "| step | N | ref var / min MSE | closed-form pixels | (R - exact)^2 / Var R |\n|---|---|---|---|---|\n";
  for (const auto& x : r.steps) {
    std::snprintf(b, sizeof b, "| %s | %d | %.3g | %d of %d | %s |\n", x.step.label().c_str(), x.n, x.refVarToMinMse,
                  x.exactPixels, x.pixels, x.exactPixels ? sph::fmtDouble(x.exactCheckZ2, 3).c_str() : "-");
    s += b;
  }
  return s;
}

}  // namespace sph::fade
