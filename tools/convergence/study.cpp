#include "tools/convergence/study.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "tools/study/analysis.h"
#include "common/clock.h"
#include "common/files.h"
#include "common/hash.h"
#include "common/signals.h"
#include "common/strings.h"
#include "tools/datadir/datadir.h"
#include "image_code_id.h"
#include "tools/study/metrics.h"
#include "image/image.h"
#include "mpi/render_dist.h"  // distributed runs (one process without mpirun)
#include "tools/convergence/study_dist.h"
#include "renderer/render.h"
#include "discrepancy/discrepancy.h"
#include "tools/report/report.h"
#include "renderer/render_limits.h"
#include "samplers/pointset.h"
#include "samplers/registry.h"
#include "tools/study/store.h"

namespace sph::conv {
namespace fs = std::filesystem;

namespace {

// Set by the first Ctrl-C (common/signals.h); every render polls it.
std::atomic<bool>& g_cancel = interruptRequested();

struct Interrupted {};

std::string fmtDuration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%.1fs", s);
  return buf;
}

// fork/exec without a shell, so paths need no quoting. Returns the exit status (or -1).
int runProcess(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    ::execvp(args[0], args.data());
    std::fprintf(stderr, "convergence: cannot run %s: %s\n", args[0], std::strerror(errno));
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct SceneCtx {
  std::string path, label;
  std::shared_ptr<const render::Scene> scene;
  std::string hash, effects;
  int width = 0, height = 0;
  Domain domain = Domain::Hemisphere;
  render::Image reference;
  std::optional<render::Image> referenceVariance;
  std::string referenceId, referenceDescription;
  double noiseFloor = -1;
};

// The settings every render of the scene shares: the study's, at the scene's size (sampler, rng,
// spp and seed are set per run or for the reference).
render::RenderSettings baseSettings(const StudyOptions& o, const SceneCtx& s) {
  render::RenderSettings st = o.settings;
  st.width = s.width;
  st.height = s.height;
  return st;
}

// The settings of one run.
render::RenderSettings runSettings(const StudyOptions& o, const SceneCtx& s, const std::string& sampler,
                                   const std::string& rng, int spp, uint64_t seed) {
  render::RenderSettings st = baseSettings(o, s);
  st.sampler = sampler, st.rng = rng, st.spp = spp, st.seed = seed;
  return st;
}

// The settings of the scene's rendered reference: independent samples (so that its variance image
// estimates its pixels' variance), area light points, power light selection, and the reference's
// sampler, generator, spp, seed and integrator.
render::RenderSettings referenceSettings(const StudyOptions& o, const SceneCtx& s) {
  render::RenderSettings st = baseSettings(o, s);
  st.pathSampler = PathSamplerKind::Independent;
  st.lightSampling = render::LightSampling::Area;
  st.diffusePoints = render::DiffusePoints::Generator;
  st.lightSelection = render::LightSelection::Power;
  st.sampler = o.referenceSampler, st.rng = o.referenceRng, st.spp = o.referenceSpp, st.seed = o.referenceSeed;
  st.integrator = o.referenceIntegrator.value_or(o.settings.integrator);
  return st;
}

// A run's key from its settings' identity (render::renderIdentity): the identifying settings the
// CSV has columns for in them, and every other one, as "+name=value", after the renderer + sampler
// code id in the code field (so a setting added to the identity is part of every key at once).
// The reference's identity is filled in once the references exist.
RunKey runKeyOf(const render::RenderSettings& st, const SceneCtx& s) {
  RunKey key{.sceneHash = s.hash, .sampler = st.sampler, .rng = st.rng, .spp = st.spp, .seed = st.seed,
             .width = s.width, .height = s.height, .maxDepth = st.maxDepth,
             .integrator = std::string(render::toString(st.integrator)),
             .effects = std::string(render::toString(st.effects)), .reference = "", .code = SPH_IMAGE_CODE_ID};
  const std::string rest = render::identityText(render::renderIdentity(st, s.width, s.height), "+",
                                                {"sampler", "rng", "spp", "seed", "size", "maxDepth", "integrator", "effectsMode"});
  if (!rest.empty()) key.code += "+" + rest;
  return key;
}

double noiseFloorOf(const render::Image& var) {
  double s = 0;
  for (float v : var.rgb) s += v;
  return std::sqrt(s / double(var.rgb.size()));
}

// Progress on stderr: a live line on a terminal, a line per ~5% otherwise.
class Progress {
 public:
  Progress(double totalWork, size_t totalRuns)
      : total_(totalWork), runs_(totalRuns), tty_(::isatty(2)), t0_(std::chrono::steady_clock::now()) {}
  void start(size_t i, const std::string& what) {
    if (!tty_) return;
    std::fprintf(stderr, "\r\033[K[%zu/%zu] %s  elapsed %s  ETA %s", i + 1, runs_, what.c_str(),
                 fmtDuration(elapsed()).c_str(), fmtDuration(eta()).c_str());
    std::fflush(stderr);
  }
  void finish(size_t i, double work) {
    done_ += work;
    if (tty_) return;
    const int pct = int(100.0 * done_ / std::max(total_, 1e-9));
    if (pct >= nextPct_ || i + 1 == runs_) {
      std::fprintf(stderr, "convergence: %zu/%zu runs (%d%% of the work), elapsed %s, ETA %s\n", i + 1, runs_, pct,
                   fmtDuration(elapsed()).c_str(), fmtDuration(eta()).c_str());
      nextPct_ = pct + 5;
    }
  }
  void end() {
    if (tty_) std::fprintf(stderr, "\r\033[K");
  }
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

 private:
  double eta() const { return done_ > 0 ? elapsed() / done_ * (total_ - done_) : std::nan(""); }
  double total_, done_ = 0;
  size_t runs_;
  bool tty_;
  int nextPct_ = 0;
  std::chrono::steady_clock::time_point t0_;
};

// Cost model for the ETA: proportional to spp plus one spp-equivalent of fixed cost per run.
double workOf(int spp, const SceneCtx& s) { return double(spp + 1) * s.width * s.height; }

// The study writes runs.csv, summary.csv, report.md and invocations.log in --out and images below
// --out/runs and the reference cache: no input (every file of every scene as its loader lists it,
// supplied reference or variance) may be one of them, or the study would overwrite what it reads.
void checkInputsSurvive(const StudyOptions& o, const std::vector<std::string>& sceneFiles) {
  std::vector<PathParam> inputs;
  inputs.reserve(sceneFiles.size() + o.references.size() + o.referenceVariances.size());
  for (const std::string& p : sceneFiles) inputs.push_back({"scene file", p});
  for (const std::string& p : o.references) inputs.push_back({"--reference", p});
  for (const std::string& p : o.referenceVariances) inputs.push_back({"--reference-variance", p});
  std::vector<PathParam> outputs;
  for (const char* f : {"runs.csv", "summary.csv", "report.md", "invocations.log"})
    outputs.push_back({"--out", (fs::path(o.outDir) / f).string()});
  checkNoAliasing(inputs, outputs);
  const std::string cache = o.cacheDir.empty() ? (fs::path(o.outDir) / "reference").string() : o.cacheDir;
  for (const PathParam& in : inputs)
    for (const std::string& folder : {(fs::path(o.outDir) / "runs").string(), (fs::path(o.outDir) / "plots").string(), cache})
      if (!in.path.empty() && insideFolder(in.path, folder))
        throw std::invalid_argument(in.param + " " + in.path + " lies in " + folder +
                                    ", where the study writes its own files; copy it elsewhere first");
}

// A supplied reference of the study's size: the header is checked before any pixel is decoded.
render::Image readReferenceFile(const std::string& path, const SceneCtx& s) {
  const image::ExrHeader h = image::readExrHeader(path);
  if (h.width != s.width || h.height != s.height)
    throw std::invalid_argument("reference '" + path + "' is " + std::to_string(h.width) + "x" +
                                std::to_string(h.height) + " but the study renders '" + s.path + "' at " +
                                std::to_string(s.width) + "x" + std::to_string(s.height) +
                                " (set --width/--height or supply a matching reference)");
  return image::readExr(path);
}

// The reference given with --reference (and its variance image, if given).
void loadSuppliedReference(const StudyOptions& o, SceneCtx& s, size_t index) {
  const std::string& path = o.references[index];
  render::Image ref;
  try {
    ref = readReferenceFile(path, s);
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("cannot read reference: ") + e.what());
  }
  try {
    checkFinite(ref);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("bad reference: ") + e.what());
  }
  if (index < o.referenceVariances.size() && !o.referenceVariances[index].empty()) {
    const std::string& vp = o.referenceVariances[index];
    render::Image var = readReferenceFile(vp, s);
    checkSameSize(var, ref);
    checkFinite(var);
    s.noiseFloor = noiseFloorOf(var);
    s.referenceVariance = std::move(var);
  }
  s.referenceId = "file:" + hex64(fnv1a64Bytes(ref.rgb.data(), ref.rgb.size() * sizeof(float)));
  s.referenceDescription = "supplied file `" + path + "`" +
                           (s.referenceVariance ? " with variance image" : " (treated as exact: no variance image)");
  s.reference = std::move(ref);
}

// Renders the reference with an unbiased independent sampler and writes it (with its variance) to
// the cache, where `loadReference` finds it again by its cache key.
void renderReference(const StudyOptions& o, SceneCtx& s, const std::string& refKey, const std::string& imgPath,
                     const std::string& varPath) {
  const render::RenderSettings st = referenceSettings(o, s);
  const bool tty = ::isatty(2);
  std::fprintf(stderr, "convergence: %s: rendering the reference (%s x %s, %d spp, %dx%d)%s", s.label.c_str(),
               st.sampler.c_str(), st.rng.c_str(), st.spp, s.width, s.height, tty ? "" : "\n");
  const auto t0 = std::chrono::steady_clock::now();
  render::RenderOutput out = mpi::renderDistributed(*s.scene, st, &g_cancel, [&](double f) {
    if (!tty) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr, "\r\033[Kconvergence: %s: reference %5.1f%%  ETA %s", s.label.c_str(), 100 * f,
                 fmtDuration(f > 0 ? el / f * (1 - f) : std::nan("")).c_str());
  }, "", /*everywhere=*/true);
  if (tty) std::fprintf(stderr, "\r\033[K");
  if (out.stats.partial || g_cancel.load()) throw Interrupted{};
  out.image.name = "rendered reference of " + s.path;
  checkFinite(out.image);
  std::fprintf(stderr, "convergence: %s: reference done in %.1f s (%llu non-finite samples excluded)\n",
               s.label.c_str(), out.stats.seconds, static_cast<unsigned long long>(out.stats.nonFinite));
  auto md = out.metadata;
  md["refKey"] = refKey;
  md["role"] = "convergence reference: unbiased independent sampler " + o.referenceSampler + " x " + o.referenceRng;
  md["referenceSampler"] = o.referenceSampler;
  md["referenceRng"] = o.referenceRng;
  md["referenceSpp"] = std::to_string(o.referenceSpp);
  md["referenceSeed"] = std::to_string(o.referenceSeed);
  md["referenceIntegrator"] = render::toString(st.integrator);
  md["width"] = std::to_string(s.width);
  md["height"] = std::to_string(s.height);
  auto vmd = md;
  vmd["role"] = "variance of the pixel mean of the convergence reference";
  if (mpi::isRoot()) {  // every rank holds the reference; one writes the cache
    // Both or neither; the variance is renamed first, as the image's presence marks completion.
    OutputSet files;
    files.stage(varPath, [&](const std::string& tmp) { image::writeExrFile(tmp, out.variance, vmd); });
    files.stage(imgPath, [&](const std::string& tmp) { image::writeExrFile(tmp, out.image, md); });
    files.commit();
  }
  s.noiseFloor = noiseFloorOf(out.variance);
  s.reference = std::move(out.image);
  s.referenceVariance = std::move(out.variance);
}

// The scene's reference: the supplied file, else the rendered one, cached by everything that
// determines it (rendered again when the cache does not match).
void loadReference(const StudyOptions& o, SceneCtx& s, size_t index) {
  if (!o.references.empty()) {
    loadSuppliedReference(o, s, index);
    return;
  }
  const render::Integrator refIntegrator = o.referenceIntegrator.value_or(o.settings.integrator);
  std::ostringstream id;
  id << o.referenceSampler << "/" << o.referenceRng << "/" << o.referenceSpp << "spp/seed" << o.referenceSeed;
  if (refIntegrator != o.settings.integrator) id << "/" << render::toString(refIntegrator);
  s.referenceId = "render:" + id.str();
  const std::string refKey =
      referenceCacheKey(s.hash, s.width, s.height, o.settings.maxDepth, std::string(render::toString(o.settings.integrator)),
                        std::string(render::toString(o.settings.effects)), id.str());
  const fs::path dir = o.cacheDir.empty() ? fs::path(o.outDir) / "reference" : fs::path(o.cacheDir);
  fs::create_directories(dir);
  const std::string stem = referenceCacheStem(s.label, refKey);
  const std::string imgPath = (dir / (stem + ".exr")).string(), varPath = (dir / (stem + "-variance.exr")).string();
  s.referenceDescription = "`" + o.referenceSampler + "` × `" + o.referenceRng + "`, " +
                           std::to_string(o.referenceSpp) + " spp, seed " + std::to_string(o.referenceSeed) +
                           ", integrator `" + std::string(render::toString(refIntegrator)) + "`" +
                           " (an unbiased independent sampler; cached as `" +
                           fs::path(imgPath).lexically_relative(o.outDir).string() + "`)";
  if (fs::exists(imgPath) && fs::exists(varPath)) {
    std::map<std::string, std::string> md;
    render::Image ref = image::readExr(imgPath, &md);
    render::Image var = image::readExr(varPath);
    if (md["refKey"] == refKey && ref.width == s.width && ref.height == s.height && var.width == s.width &&
        var.height == s.height && md["partial"] != "true") {
      checkFinite(ref);
      s.noiseFloor = noiseFloorOf(var);
      s.reference = std::move(ref);
      s.referenceVariance = std::move(var);
      std::fprintf(stderr, "convergence: %s: cached reference %s\n", s.label.c_str(), imgPath.c_str());
      return;
    }
    std::fprintf(stderr, "convergence: %s: cached reference %s does not match the settings; rendering again\n",
                 s.label.c_str(), imgPath.c_str());
  }
  renderReference(o, s, refKey, imgPath, varPath);
}

// D(N') of the method's N'-point set, N' the smallest full set >= n. Cached. NaN (with N' named)
// above the diagnostic's size limit, as in `render`.
struct DnCache {
  std::map<std::string, std::pair<double, int>> memo;
  std::pair<double, int> get(const std::string& method, const std::string& rng, int n, uint64_t seed, Domain d) {
    const std::string k = method + "|" + rng + "|" + std::to_string(n) + "|" + std::to_string(seed) + "|" +
                          std::string(toString(d));
    auto it = memo.find(k);
    if (it != memo.end()) return it->second;
    const Method& m = findMethod(method);
    const int full = m.smallestFullSet(d, n);
    std::pair<double, int> r{std::numeric_limits<double>::quiet_NaN(), 0};
    if (full > render::kMaxDiagnosticDiscrepancyN) {
      r = {std::numeric_limits<double>::quiet_NaN(), full};
    } else if (full > 0) {
      const std::vector<Vec3> pts = generatePoints(method, rng, full, seed, d);
      r = {discrepancy(pts), full};
    }
    memo.emplace(k, r);
    return r;
  }
};

std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  if (!(in >> a >> b >> c)) return "unknown";
  return a + " / " + b + " / " + c;
}

std::string pythonExe(const StudyOptions& o) { return o.python.empty() ? pythonInterpreter() : o.python; }

}  // namespace

std::vector<int> parseSppList(const std::string& s) {
  std::set<int> out;
  for (const std::string& item : splitTrimmed(s, ',', EmptyFields::Drop)) {
    const size_t dots = item.find("..");
    auto toInt = [&](const std::string& t) {
      size_t pos = 0;
      long v = 0;
      try {
        v = std::stol(t, &pos);
      } catch (const std::exception&) {
        pos = std::string::npos;
      }
      if (pos != t.size() || v < 1 || v > (1 << 24))
        throw std::invalid_argument(
            std::string("--spp: '").append(t).append("' in '").append(s).append("' is not an integer in [1, 16777216]"));
      return int(v);
    };
    if (dots == std::string::npos) {
      out.insert(toInt(item));
      continue;
    }
    const std::string a = item.substr(0, dots), rest = item.substr(dots + 2);
    const size_t x = rest.find('x');
    const int lo = toInt(a), hi = toInt(rest.substr(0, x));
    const int f = x == std::string::npos ? 2 : toInt(rest.substr(x + 1));
    if (f < 2 || hi < lo) throw std::invalid_argument("--spp: bad range '" + item + "' (use A..B or A..BxF, F >= 2)");
    for (long v = lo; v <= hi; v *= f) out.insert(int(v));
  }
  if (out.empty()) throw std::invalid_argument("--spp: empty list");
  return {out.begin(), out.end()};
}

std::vector<std::string> parseSamplerList(const std::string& s) {
  if (s == "all") return methodNames();
  if (s == "paper") return paperMethodNames();
  std::vector<std::string> out;
  for (const std::string& n : splitTrimmed(s, ',', EmptyFields::Drop)) {
    findMethod(n);  // throws listing the valid names
    if (std::find(out.begin(), out.end(), n) == out.end()) out.push_back(n);
  }
  if (out.empty()) throw std::invalid_argument("--samplers: empty list");
  return out;
}

std::vector<std::string> parseRngList(const std::string& s) {
  if (s == "all") return generatorNames();
  if (s == "paper") return paperGeneratorNames();
  std::vector<std::string> out;
  for (const std::string& n : splitTrimmed(s, ',', EmptyFields::Drop)) {
    findGenerator(n);
    if (std::find(out.begin(), out.end(), n) == out.end()) out.push_back(n);
  }
  if (out.empty()) throw std::invalid_argument("--rngs: empty list");
  return out;
}

// Estimated peak memory of the study, refused above --max-memory before anything large exists:
// every scene's reference and variance (kept for the whole study), plus, for the largest scene,
// the largest single render (reference or run) and the run images one bias test reads.
void checkStudyMemory(const StudyOptions& o, const std::vector<SceneCtx>& scenes) {
  render::MemoryEstimate mem;
  double worst = -1;
  render::MemoryEstimate worstScene;
  for (const SceneCtx& s : scenes) {
    const double px = double(s.width) * s.height;
    mem.add(s.label + ": reference + variance images, " + std::to_string(s.width) + "x" + std::to_string(s.height) +
                " x 24 B",
            px * 24.0);
    render::MemoryEstimate peak;
    if (o.references.empty())
      render::addRenderMemory(peak, *s.scene, referenceSettings(o, s), s.label + " reference render");
    else
      peak.add(s.label + ": supplied reference while decoded (6 floats per pixel)", px * 24.0);
    for (const std::string& m : o.samplers)
      for (const std::string& r : o.rngs) {
        render::MemoryEstimate run;
        render::addRenderMemory(run, *s.scene, runSettings(o, s, m, r, o.spps.back(), o.seedBase),
                                std::string(s.label).append(" run ").append(m).append(" x ").append(r));
        if (run.total() > peak.total()) peak = run;
      }
    peak.add(s.label + ": run images of one bias test, " + std::to_string(o.seeds) + " seeds x 12 B per pixel",
             px * 12.0 * o.seeds);
    if (peak.total() > worst) worst = peak.total(), worstScene = peak;
  }
  for (const auto& i : worstScene.items) mem.add(i.what, i.bytes);
  mem.check(o.maxMemory ? o.maxMemory : render::defaultMemoryLimit(), "this study");
}

namespace {

void checkStudyOptions(const StudyOptions& o) {
  if (o.scenes.empty()) throw std::invalid_argument("no scene given");
  if (o.seeds < 1) throw std::invalid_argument("--seeds must be >= 1");
  if (!o.references.empty() && o.references.size() != o.scenes.size())
    throw std::invalid_argument("--reference given " + std::to_string(o.references.size()) + " time(s) for " +
                                std::to_string(o.scenes.size()) + " scene(s): give one per scene, in order");
  if (!o.references.empty()) return;
  findMethod(o.referenceSampler);
  findGenerator(o.referenceRng);
  if (o.referenceSpp < 1) throw std::invalid_argument("--reference-spp must be >= 1");
  if (o.referenceSeed >= o.seedBase && o.referenceSeed < o.seedBase + uint64_t(o.seeds))
    throw std::invalid_argument("--reference-seed " + std::to_string(o.referenceSeed) +
                                " is one of the study's seeds; the reference must be independent of the runs");
  if (o.referenceSpp < 4 * o.spps.back())
    std::fprintf(stderr,
                 "convergence: warning: --reference-spp %d is less than 4x the largest study spp (%d); the "
                 "reference noise will dominate the high-spp errors\n",
                 o.referenceSpp, o.spps.back());
}

// Loads every scene, labels them by file stem (made unique), then checks that no file a scene
// reads is an output and that the study fits in memory.
std::vector<SceneCtx> loadScenes(const StudyOptions& o) {
  std::vector<SceneCtx> scenes;
  std::set<std::string> labels;
  for (const std::string& p : o.scenes) {
    SceneCtx s;
    s.path = p;
    s.scene = render::loadScene(p);
    s.hash = render::sceneHashOf(*s.scene);
    s.effects = render::effectsSummary(*s.scene);
    s.width = o.settings.width > 0 ? o.settings.width : render::sceneWidth(*s.scene);
    s.height = o.settings.height > 0 ? o.settings.height : render::sceneHeight(*s.scene);
    // The sampler works on the sphere only for diffuse-transmission lobes (the renderer's rule).
    s.domain = s.effects.find("T.diffuse") != std::string::npos ? Domain::Sphere : Domain::Hemisphere;
    std::string label = fs::path(p).stem().string();
    for (int i = 2; labels.count(label); ++i) label = fs::path(p).stem().string() + "-" + std::to_string(i);
    labels.insert(label);
    s.label = label;
    for (const std::string& w : render::sceneWarnings(*s.scene))
      std::fprintf(stderr, "convergence: %s: warning: %s\n", p.c_str(), w.c_str());
    scenes.push_back(std::move(s));
  }
  std::vector<std::string> sceneFiles;
  for (const SceneCtx& s : scenes)
    for (const std::string& f : render::sceneInputs(*s.scene)) sceneFiles.push_back(f);
  checkInputsSurvive(o, sceneFiles);
  checkStudyMemory(o, scenes);
  return scenes;
}

struct Planned {
  RunKey key;
  size_t scene;
};

// Every run of the study, without the reference's identity (known once the references exist).
// Seeds outermost: the 4 runs of a configuration are spread over the whole study, so slow phases
// of a shared machine average out across samplers, and an interrupted study already has every
// configuration at its first seeds.
std::vector<Planned> planRuns(const StudyOptions& o, const std::vector<SceneCtx>& scenes) {
  std::vector<Planned> planned;
  for (size_t si = 0; si < scenes.size(); ++si)
    for (int k = 0; k < o.seeds; ++k)
      for (int spp : o.spps)
        for (const std::string& m : o.samplers)
          for (const std::string& r : o.rngs)
            planned.push_back({runKeyOf(runSettings(o, scenes[si], m, r, spp, o.seedBase + uint64_t(k)), scenes[si]), si});
  return planned;
}

// The runs that render: the plan in order, each key's scene, the progress line and the D(N) cache.
class RunRenderer {
 public:
  RunRenderer(const StudyOptions& o, const std::vector<SceneCtx>& scenes, const std::vector<Planned>& planned)
      : o_(o), scenes_(scenes) {
    for (const Planned& p : planned) {
      plan_.push_back(p.key);
      sceneOfKey_[p.key.str()] = p.scene;
    }
  }
  const std::vector<RunKey>& plan() const { return plan_; }
  const SceneCtx& sceneOf(const RunKey& k) { return scenes_[sceneOfKey_[k.str()]]; }
  double workOfKey(const RunKey& k) { return workOf(k.spp, sceneOf(k)); }
  // Renders every pending run, appending each row to the store; Interrupted on Ctrl-C.
  size_t runAll(CsvStore& store) {
    const std::vector<RunKey> pending = pendingRuns(store, plan_);
    std::fprintf(stderr, "convergence: %zu runs planned, %zu already in %s, %zu to render\n", plan_.size(),
                 plan_.size() - pending.size(), store.path().c_str(), pending.size());
    double totalWork = 0;
    for (const RunKey& k : pending) totalWork += workOfKey(k);
    progress_.emplace(totalWork, pending.size());
    return mpi::runPending(
        store, plan_, [&](const RunKey& k, size_t i, size_t) { return renderRun(k, i); },
        [&](const RunKey& k) { return workOfKey(k); },
        [&](const RunKey& k, size_t i) { progress_->finish(i, workOfKey(k)); });
  }
  void endProgress() {
    if (progress_) progress_->end();
  }

 private:
  RunRow renderRun(const RunKey& k, size_t i);
  RunRow measuredRow(const RunKey& k, const SceneCtx& s, const render::RenderOutput& out, double cpu);

  const StudyOptions& o_;
  const std::vector<SceneCtx>& scenes_;
  std::vector<RunKey> plan_;
  std::map<std::string, size_t> sceneOfKey_;
  std::optional<Progress> progress_;
  DnCache dn_;
};

RunRow RunRenderer::renderRun(const RunKey& k, size_t i) {
  const SceneCtx& s = sceneOf(k);
  std::ostringstream what;
  what << s.label << " " << k.sampler << " x " << k.rng << " spp " << k.spp << " seed " << k.seed;
  progress_->start(i, what.str());
  const render::RenderSettings st = runSettings(o_, s, k.sampler, k.rng, k.spp, k.seed);
  const double cpu0 = processCpuSeconds();
  render::RenderOutput out = render::render(*s.scene, st, &g_cancel);
  const double cpu = processCpuSeconds() - cpu0;
  if (out.stats.partial || g_cancel.load()) throw Interrupted{};
  if (out.sceneHash != s.hash) throw std::runtime_error("renderer reported another scene hash for " + s.path);
  out.image.name = what.str();
  RunRow row = measuredRow(k, s, out, cpu);
  const fs::path rel = fs::path("runs") / s.label /
                       (k.sampler + "_" + k.rng + "_spp" + std::to_string(k.spp) + "_seed" + std::to_string(k.seed) +
                        "_" + hex64(fnv1a64(k.str()), 8) + ".exr");
  fs::create_directories((fs::path(o_.outDir) / rel).parent_path());
  image::writeExr((fs::path(o_.outDir) / rel).string(), out.image, out.metadata);
  row.image = rel.string();
  progress_->finish(i, workOf(k.spp, s));
  return row;
}

// The run's errors against the scene's reference, its cost and the D(N') of its direction set.
RunRow RunRenderer::measuredRow(const RunKey& k, const SceneCtx& s, const render::RenderOutput& out, double cpu) {
  RunRow row;
  row.key = k;
  row.scene = s.label;
  row.threads = o_.settings.threads;
  const Image& img = out.image;
  const Image& ref = s.reference;
  row.mse = mse(img, ref);
  row.rmse = std::sqrt(row.mse);
  row.relMse = relMse(img, ref);
  row.mean = meanValue(img);
  row.seconds = out.stats.seconds;
  row.cpuSeconds = cpu;
  row.paths = out.stats.paths;
  row.rays = out.stats.rays;
  row.nonFinite = out.stats.nonFinite;
  row.pathsPerSec = out.stats.seconds > 0 ? double(out.stats.paths) / out.stats.seconds : 0.0;
  const auto [d, n] = dn_.get(k.sampler, k.rng, k.spp, k.seed, s.domain);
  row.dn = d;
  row.dnN = n;
  row.dnDomain = std::string(toString(s.domain));
  return row;
}

// The bias test of every configuration, from the stored run images of its seeds.
void biasTests(const StudyOptions& o, const std::vector<SceneCtx>& scenes, const std::vector<RunRow>& rows,
               std::vector<Series>& series) {
  std::map<std::string, size_t> sceneByHash;
  for (size_t si = 0; si < scenes.size(); ++si) sceneByHash[scenes[si].hash] = si;
  size_t missingImages = 0;
  for (Series& s : series) {
    const SceneCtx& sc = scenes[sceneByHash[s.sceneHash]];
    for (ConfigPoint& p : s.points) {
      std::vector<render::Image> imgs;
      for (const RunRow& r : rows) {
        if (r.key.sceneHash != s.sceneHash || r.key.sampler != s.sampler || r.key.rng != s.rng || r.key.spp != p.spp)
          continue;
        const fs::path ip = fs::path(o.outDir) / r.image;
        if (r.image.empty() || !fs::exists(ip)) {
          ++missingImages;
          continue;
        }
        imgs.push_back(image::readExr(ip.string()));
        imgs.back().name = s.label();
      }
      if (imgs.size() < 2) continue;
      p.bias = biasTest(imgs, sc.reference, sc.referenceVariance ? &*sc.referenceVariance : nullptr, 4.0);
    }
  }
  if (missingImages)
    std::fprintf(stderr, "convergence: warning: %zu run images missing; their configurations' bias tests use fewer seeds\n",
                 missingImages);
}

// What this invocation did, for the report; also appends its line to invocations.log (so a
// resumed study still shows what each part cost) and lists all of them when there are several.
struct Invocation {
  size_t rows = 0, executed = 0, scenes = 0;
  double wall = 0, studyRenderSeconds = 0;
  std::string load0;
};

void invocationNotes(const StudyOptions& o, const Invocation& inv, ReportContext& ctx) {
  std::ostringstream n;
  n << inv.rows << " runs (" << o.samplers.size() << " samplers × " << o.rngs.size() << " rngs × " << o.spps.size()
    << " spp levels × " << o.seeds << " seeds × " << inv.scenes << " scenes); " << inv.executed
    << " rendered by this invocation, " << inv.rows - inv.executed << " taken from an earlier one (resume)";
  ctx.notes.push_back(n.str());
  std::ostringstream t;
  t << "wall time of this invocation: " << fmtDuration(inv.wall) << " (" << std::lround(inv.wall)
    << " s, references included); sum of the study's run render times: " << fmtDuration(inv.studyRenderSeconds);
  ctx.notes.push_back(t.str());
  const std::string logPath = (fs::path(o.outDir) / "invocations.log").string();
  {
    const std::time_t now = std::time(nullptr);
    char when[32];
    std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
    std::ostringstream line;
    line << when << " wall " << std::lround(inv.wall) << " s, rendered " << inv.executed << " of " << inv.rows
         << " runs, load " << inv.load0 << " -> " << loadAverage() << ": " << o.commandLine << "\n";
    std::ofstream(logPath, std::ios::app) << line.str();
  }
  std::ifstream log(logPath);
  std::string l;
  std::vector<std::string> entries;
  while (std::getline(log, l))
    if (!l.empty()) entries.push_back(l);
  if (entries.size() > 1) {
    std::string all = "invocations of this study (from invocations.log):";
    for (const std::string& e : entries) all += "<br>" + e;
    ctx.notes.push_back(all);
  }
}

ReportContext reportContext(const StudyOptions& o, const std::vector<SceneCtx>& scenes, const Invocation& inv) {
  ReportContext ctx;
  ctx.title = o.title;
  ctx.command = o.commandLine;
  ctx.baselineSampler = o.baselineSampler;
  ctx.baselineRng = o.baselineRng;
  ctx.cost = o.cost;
  ctx.targets = o.targets;
  invocationNotes(o, inv, ctx);
  ctx.notes.push_back("machine: " + std::to_string(std::thread::hardware_concurrency()) +
                      " hardware threads; load average (1/5/15 min) at start " + inv.load0 + ", at end " +
                      loadAverage() + " (other processes share the CPU, so the seconds include their interference)");
  ctx.notes.push_back(std::string("renderer + sampler code id (hash of renderer/ and samplers/ sources, part of "
                                  "every run key): `") + SPH_IMAGE_CODE_ID + "`");
  const render::RenderSettings& st = o.settings;
  ctx.notes.push_back("path sampler `" + std::string(toString(st.pathSampler)) + "`, light sampling `" +
                      std::string(render::toString(st.lightSampling)) + "`, diffuse points `" +
                      std::string(render::toString(st.diffusePoints)) + "`, light selection `" +
                      std::string(render::toString(st.lightSelection)) +
                      "` (render's --path-sampler, --light-sampling, --diffuse-points, --light-selection; the "
                      "reference: independent, area, power)");
  for (const std::string& n : o.notes) ctx.notes.push_back(n);
  for (const SceneCtx& sc : scenes) {
    ctx.scenes.push_back({sc.label, sc.hash, sc.effects, sc.referenceDescription, sc.noiseFloor});
    ctx.plots.push_back("");
  }
  return ctx;
}

// The convergence plots of summary.csv (tools/plot_convergence.py); "" or the failure's note.
std::string plotStudy(const StudyOptions& o, const std::vector<SceneCtx>& scenes, const std::string& summaryPath,
                      ReportContext& ctx) {
  if (!o.plots) return "";
  const std::string script = (dataDir() / "tools/plot_convergence.py").string();
  const std::string plotDir = (fs::path(o.outDir) / "plots").string();
  const int rc = runProcess({pythonExe(o), script, "--summary", summaryPath, "--out", plotDir});
  if (rc == 0) {
    for (size_t i = 0; i < scenes.size(); ++i)
      if (fs::exists(fs::path(plotDir) / (scenes[i].label + ".png"))) ctx.plots[i] = "plots/" + scenes[i].label + ".png";
    return "";
  }
  std::string plotNote = "plots failed (exit " + std::to_string(rc) + " of " + script + ")";
  std::fprintf(stderr, "convergence: warning: %s\n", plotNote.c_str());
  ctx.notes.push_back(plotNote);
  return plotNote;
}

// summary.csv, the plots, report.md and (with --html) the study page; returns the exit code.
int writeStudyOutputs(const StudyOptions& o, const std::vector<SceneCtx>& scenes, const std::vector<Series>& series,
                      const Invocation& inv) {
  const std::string summaryPath = (fs::path(o.outDir) / "summary.csv").string();
  writeFileAtomically(summaryPath, summaryCsv(series, o.cost));
  ReportContext ctx = reportContext(o, scenes, inv);
  const std::string plotNote = plotStudy(o, scenes, summaryPath, ctx);
  const std::string reportPath = (fs::path(o.outDir) / "report.md").string();
  writeFileAtomically(reportPath, markdownReport(series, ctx));
  if (o.html) {
    report::PageOptions po;
    po.studyDir = o.outDir;
    if (!o.cacheDir.empty()) po.referenceDirs = {o.cacheDir};
    for (size_t i = 0; i < o.references.size(); ++i) po.references[scenes[i].label] = o.references[i];
    const report::PageResult page = report::writeStudyPage(po);
    std::fprintf(stderr, "convergence: page %s (%zu gap(s))\n", page.indexPath.c_str(), page.gaps.size());
  }
  size_t flagged = 0;
  for (const Series& s : series)
    for (const ConfigPoint& p : s.points)
      if (p.bias && p.bias->flagged) ++flagged;
  std::fprintf(stderr, "convergence: %zu runs, wall %s; report %s; %zu configuration(s) flagged as biased (>4 sigma)\n",
               inv.rows, fmtDuration(inv.wall).c_str(), reportPath.c_str(), flagged);
  return plotNote.empty() ? 0 : 3;
}

}  // namespace

int runStudy(const StudyOptions& o) {
  checkStudyOptions(o);
  checkInputsSurvive(o, o.scenes);  // before the scenes are loaded: the common mistake fails at once
  const auto wall0 = std::chrono::steady_clock::now();
  Invocation inv;
  inv.load0 = loadAverage();
  std::vector<SceneCtx> scenes = loadScenes(o);
  std::vector<Planned> planned = planRuns(o, scenes);
  if (o.dryRun) {
    double paths = 0;
    for (const Planned& p : planned) paths += double(p.key.spp) * p.key.width * p.key.height;
    if (mpi::isRoot()) std::printf("%zu runs, %.4g camera paths (plus references)\n", planned.size(), paths);
    return 0;  // a dry run writes nothing, not even the output folder
  }
  fs::create_directories(o.outDir);

  installInterruptHandlers();
  mpi::cancelOnSigterm(&g_cancel);
  try {
    for (size_t si = 0; si < scenes.size(); ++si) loadReference(o, scenes[si], si);
  } catch (const Interrupted&) {
    std::fprintf(stderr, "\nconvergence: interrupted while rendering a reference; nothing was written for it\n");
    return 130;
  }
  for (Planned& p : planned) p.key.reference = scenes[p.scene].referenceId;

  CsvStore store = mpi::openStore((fs::path(o.outDir) / "runs.csv").string());
  if (store.droppedTorn())
    std::fprintf(stderr, "convergence: dropped a torn last line of %s (an interrupted write); that run is redone\n",
                 store.path().c_str());
  RunRenderer runs(o, scenes, planned);
  try {
    inv.executed = runs.runAll(store);
  } catch (const Interrupted&) {
    runs.endProgress();
    std::fprintf(stderr,
                 "convergence: interrupted; %zu finished runs are in %s; run the same command again to resume\n",
                 store.rows().size(), store.path().c_str());
    return 130;
  }
  runs.endProgress();
  if (!mpi::isRoot()) return 0;  // rank 0 writes the summary and the report
  stopCatchingInterrupts();

  // Rows of this plan only (the CSV may also hold runs of other settings).
  std::set<std::string> planKeys;
  for (const RunKey& k : runs.plan()) planKeys.insert(k.str());
  std::vector<RunRow> rows;
  for (const RunRow& r : store.rows())
    if (planKeys.count(r.key.str())) rows.push_back(r), inv.studyRenderSeconds += r.seconds;
  std::vector<Series> series = aggregate(rows, 1, o.cost);
  biasTests(o, scenes, rows, series);
  inv.rows = rows.size();
  inv.scenes = scenes.size();
  inv.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return writeStudyOutputs(o, scenes, series, inv);
}

}  // namespace sph::conv
