// `render`: command-line front end of sph_renderer.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <new>
#include <thread>
#include <tuple>

#include "common/cli.h"
#include "common/cli_app.h"
#include "common/files.h"
#include "common/signals.h"
#include "image/metrics.h"
#include "renderer/render_limits.h"
#include "mpi/render_dist.h"  // distributed runs (one process without mpirun)
#include "renderer/render.h"
#include "discrepancy/discrepancy.h"
#include "samplers/pointset.h"
#include "samplers/registry.h"
#include "tools/render_options/render_options.h"

namespace {

std::string human(double v) {
  char buf[32];
  if (v >= 1e9) std::snprintf(buf, sizeof buf, "%.2f G", v / 1e9);
  else if (v >= 1e6) std::snprintf(buf, sizeof buf, "%.2f M", v / 1e6);
  else if (v >= 1e3) std::snprintf(buf, sizeof buf, "%.2f k", v / 1e3);
  else std::snprintf(buf, sizeof buf, "%.2f ", v);
  return buf;
}

// The --reference as an image to compare with a WxH render: its header is checked (an EXR, R, G,
// B, the size) before any pixel is decoded, so a wrong or huge file costs no memory.
sph::render::Image loadReference(const std::string& path, int w, int h) {
  try {
    const sph::image::ExrHeader hd = sph::image::readExrHeader(path);
    for (const char* c : {"R", "G", "B"})
      if (std::find(hd.channels.begin(), hd.channels.end(), c) == hd.channels.end())
        throw std::runtime_error(path + ": EXR has no channel " + std::string(c) + " (expected R, G, B)");
    if (hd.width != w || hd.height != h)
      throw std::runtime_error(path + ": image is " + std::to_string(hd.width) + "x" + std::to_string(hd.height) +
                               ", the render is " + std::to_string(w) + "x" + std::to_string(h));
    sph::render::Image ref = sph::image::readExr(path);
    sph::image::checkFinite(ref);
    return ref;
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("--reference ") + e.what());
  }
}

void checkExt(const std::string& path, const char* ext, const char* what) {
  if (std::filesystem::path(path).extension() != ext)
    throw std::runtime_error(path + ": " + what + " must end in " + ext);
}

// D(N) of the direction set the sampler deals to one (pixel, depth) at N = spp, on the domain the
// scene's diffuse lobes sample (the sphere only if some material has a BTDF). The paper's
// experiment needs a full set; if spp is not one, the smallest full set above it is scored and
// named (the convergence study does the same). Above kMaxDiagnosticDiscrepancyN (render_limits.h)
// it is not computed, and the line says so. `use` names what the sets serve beside the domain
// (the environment's sphere sets of next-event estimation).
int discrepancyN(const sph::render::RenderSettings& st, bool sphere) {
  return sph::findMethod(st.sampler).smallestFullSet(sphere ? sph::Domain::Sphere : sph::Domain::Hemisphere, st.spp);
}
void printDiscrepancy(const sph::render::RenderSettings& st, bool sphere, const char* use = nullptr) {
  const sph::Domain d = sphere ? sph::Domain::Sphere : sph::Domain::Hemisphere;
  const std::string domain = std::string(sph::toString(d)) + (use ? std::string(" (") + use + ")" : "");
  const int n = discrepancyN(st, sphere);
  if (n == 0) throw std::runtime_error("no full point set of " + st.sampler + " near spp = " + std::to_string(st.spp));
  if (n > sph::render::kMaxDiagnosticDiscrepancyN) {
    std::printf("D(N): %s/%s, N = %d, %s: not computed (the diagnostic's cost grows as N^2; its limit is N = %d; "
                "tools/discrepancy computes larger sets)\n",
                st.sampler.c_str(), st.rng.c_str(), n, domain.c_str(), sph::render::kMaxDiagnosticDiscrepancyN);
    return;
  }
  const double dn = sph::discrepancy(sph::generatePoints(st.sampler, st.rng, n, st.seed, d));
  char context[128];
  if (sphere)
    std::snprintf(context, sizeof context, "iid uniform points: %.6f", sph::discrepancyIid(n));
  else  // data/paper/facts.md: the limits of hemisphere-only sets under the sphere kernel
    std::snprintf(context, sizeof context, "hemisphere sets plateau: uniform 0.100322, cosine 0.136089");
  std::printf("D(N): %s/%s, N = %d%s, %s: %.6f (%s)\n", st.sampler.c_str(), st.rng.c_str(), n,
              n == st.spp ? "" : " (smallest full set >= spp)", domain.c_str(), dn, context);
}

// The debug pixel's first-bounce directions as the x,y,z lines `quadrature` reads (%.17g, each
// the method's direction normalised in double), after comments with the pixel's value and, when
// all samples share it (--pixel-sample center), the hit point and shading frame (world, float
// bits exactly). A sample without a direction (its camera ray missed, or its lobe does not draw
// from the direction source) makes the set no quadrature of the pixel: an error, not a shorter file.
void writeDirections(const std::string& path, const sph::render::RenderSettings& st, const sph::render::RenderOutput& r) {
  const auto& fb = r.debugFirstBounces;
  const size_t px = 3 * (size_t(st.debugY) * size_t(r.image.width) + size_t(st.debugX));
  char line[512];
  std::snprintf(line, sizeof line, "# pixel %d,%d value %.9g %.9g %.9g (%s/%s, %d samples, %s, max depth %d, %s)\n",
                st.debugX, st.debugY, double(r.image.rgb[px]), double(r.image.rgb[px + 1]), double(r.image.rgb[px + 2]),
                st.sampler.c_str(), st.rng.c_str(), int(fb.size()), std::string(sph::render::toString(st.integrator)).c_str(),
                st.maxDepth, std::string(sph::render::toString(st.pixelSample)).c_str());
  std::string text = line;
  for (size_t i = 0; i < fb.size(); ++i)
    if (!fb[i].found)
      throw std::runtime_error("--dump-directions: sample " + std::to_string(i) + " of pixel " + std::to_string(st.debugX) +
                               "," + std::to_string(st.debugY) +
                               " drew no first-bounce direction (camera ray missed, or a lobe that does not use the "
                               "sampler); no file written");
  bool shared = !fb.empty();
  for (const auto& f : fb) shared = shared && f.p == fb[0].p && f.n == fb[0].n && f.t == fb[0].t && f.b == fb[0].b;
  if (shared) {
    const auto& f = fb[0];
    std::snprintf(line, sizeof line,
                  "# point %.9g %.9g %.9g frame t %.9g %.9g %.9g b %.9g %.9g %.9g n %.9g %.9g %.9g\n", f.p[0], f.p[1],
                  f.p[2], f.t[0], f.t[1], f.t[2], f.b[0], f.b[1], f.b[2], f.n[0], f.n[1], f.n[2]);
    text += line;
  }
  for (const auto& f : fb) {
    // The methods' directions are unit to float rounding; `quadrature` wants unit to 1e-9.
    const double n = std::sqrt(f.w[0] * f.w[0] + f.w[1] * f.w[1] + f.w[2] * f.w[2]);
    std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g\n", f.w[0] / n, f.w[1] / n, f.w[2] / n);
    text += line;
  }
  sph::writeFileAtomically(path, text);
}

// The files this render reads (every file of the scene, as the loader lists them, and the
// reference) against the files it writes: none may be one of the other (common/files.h). Checked
// once with the scene file alone before loading (fast), and again with the loader's full list.
void checkFiles(const std::vector<std::string>& sceneFiles, const std::string& reference,
                const std::vector<sph::PathParam>& outputs) {
  std::vector<sph::PathParam> inputs;
  inputs.reserve(sceneFiles.size() + 1);
  for (const std::string& f : sceneFiles) inputs.push_back({"scene file", f});
  inputs.push_back({"--reference", reference});
  sph::checkNoAliasing(inputs, outputs);
}

// Loads the scene showing on stderr (a terminal only, like the render's bar) what loading is doing
// once it has taken more than a second: the phase, its done fraction where known, the time.
std::shared_ptr<const sph::render::Scene> loadShowingProgress(const std::string& path,
                                                              const sph::render::SceneParameters& params) {
  if (!::isatty(2) || !sph::mpi::isRoot()) return sph::render::loadScene(path, params);
  std::atomic<const char*> phase{"reading"};
  std::atomic<double> fraction{-1};
  std::mutex mu;
  std::condition_variable cv;
  bool done = false, shown = false;
  const auto t0 = std::chrono::steady_clock::now();
  std::thread ticker([&] {
    std::unique_lock<std::mutex> lock(mu);
    // The first line after a second, then four a second.
    for (auto wait = std::chrono::milliseconds(1000); !cv.wait_for(lock, wait, [&] { return done; });
         wait = std::chrono::milliseconds(250)) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double f = fraction.load();
      char pct[16] = "";
      if (f >= 0) std::snprintf(pct, sizeof pct, " %5.1f%%", 100 * f);
      std::fprintf(stderr, "\rloading: %-24s%s  %.1fs elapsed   ", phase.load(), pct, el);
      std::fflush(stderr);
      shown = true;
    }
  });
  auto finish = [&] {
    {
      std::lock_guard<std::mutex> lock(mu);
      done = true;
    }
    cv.notify_all();
    ticker.join();
    if (shown) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::fprintf(stderr, "\rloading: done in %.1fs%*s\n", el, 40, "");
    }
  };
  try {
    auto scene = sph::render::loadScene(path, params, [&](const char* p, double f) {
      phase.store(p);
      fraction.store(f);
    });
    finish();
    return scene;
  } catch (...) {
    finish();
    throw;
  }
}

// The command line besides the render settings (tools/render_options).
struct RenderArgs {
  std::string scenePath, out, preview, variancePath, debugPixel, dumpDirections, referencePath, checkpoint;
  std::string seedText = "0", pathSeedText, maxMemory = "auto";
  std::vector<std::string> defines;
  int debugSample = -1;
  bool list = false;
};

void addRenderArgs(CLI::App& app, RenderArgs& a) {
  app.add_option("scene", a.scenePath, "scene file (.json, .pbrt, Mitsuba 3 .xml) or model (.obj, .ply)");
  app.add_option("-D", a.defines, "NAME=VALUE: a parameter of a Mitsuba 3 scene ($NAME; wins over its <default>)")
      ->allow_extra_args(false)  // one NAME=VALUE per -D: the scene path after it stays positional
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--seed", a.seedText, "seed of every random stream (0 .. 2^64-1)")->capture_default_str();
  app.add_option("--path-seed", a.pathSeedText,
                 "seed of the path sampler's numbers alone (pixel jitter, light choice/point, lobe choice, Russian "
                 "roulette); --seed then seeds only the diffuse direction sets (default: --seed for both)");
  app.add_option("--max-memory", a.maxMemory,
                 "refuse a render whose estimated memory exceeds this (bytes, or with K/M/G/T; auto = 3/4 of the "
                 "machine's memory)")
      ->capture_default_str();
  app.add_option("-o,--output", a.out, "output EXR (float32, metadata)");
  app.add_option("--preview", a.preview, "sRGB PNG preview");
  app.add_option("--variance", a.variancePath, "EXR of the per-pixel variance of the pixel mean");
  app.add_option("--reference", a.referencePath, "EXR to compare with: prints RMSE and relative MSE against it");
  app.add_option("--debug-pixel", a.debugPixel, "X,Y: render only this pixel and print a per-vertex trace");
  app.add_option("--debug-sample", a.debugSample, "with --debug-pixel: only this sample index")
      ->check(CLI::Range(0, (1 << 24) - 1));
  app.add_option("--dump-directions", a.dumpDirections,
                 "with --debug-pixel: write the pixel's first-bounce directions (shading frame, z = normal) as x,y,z "
                 "lines, one per sample, for `quadrature`");
  app.add_option("--checkpoint", a.checkpoint, "file of finished bands: a rerun resumes from it (docs/mpi.md)");
  app.add_flag("--list", a.list, "list sampler methods, generators and (with SCENE) the scene's effect set");
}

sph::render::SceneParameters sceneParameters(const std::vector<std::string>& defines) {
  sph::render::SceneParameters params;
  for (const std::string& d : defines) {
    const size_t eq = d.find('=');
    if (eq == std::string::npos || eq == 0) throw std::runtime_error("-D " + d + ": expected NAME=VALUE");
    params.emplace_back(d.substr(0, eq), d.substr(eq + 1));
  }
  return params;
}

// --list: the methods, the generators and, with a scene, its size, hash, effects and file settings.
void listChoices(const RenderArgs& a, const sph::render::SceneParameters& params) {
  using namespace sph::render;
  std::cout << "methods (--sampler):\n";
  for (const sph::Method* m : sph::allMethods()) std::cout << "  " << m->name() << "  " << m->summary() << "\n";
  std::cout << "generators (--rng):\n";
  for (const sph::GeneratorInfo* g : sph::allGenerators()) std::cout << "  " << g->name << "  " << g->summary << "\n";
  if (a.scenePath.empty()) return;
  auto scene = loadShowingProgress(a.scenePath, params);
  std::cout << "scene " << a.scenePath << ": " << sceneWidth(*scene) << "x" << sceneHeight(*scene) << ", hash "
            << sceneHashOf(*scene) << "\n  effects: " << effectsSummary(*scene) << "\n";
  for (const auto& w : sceneWarnings(*scene)) std::cout << "  warning: " << w << "\n";
  if (const auto f = sceneFileSettings(*scene); !f.summary.empty()) std::cout << "  " << f.summary << "\n";
}

// Bad names and output paths fail before anything is loaded or rendered; returns the outputs
// that checkFiles compares with the inputs.
std::vector<sph::PathParam> checkArgs(const RenderArgs& a, sph::render::RenderSettings& st, uint64_t& memoryLimit) {
  st.seed = sph::parseU64(a.seedText, "--seed");
  if (!a.pathSeedText.empty()) st.pathSeed = sph::parseU64(a.pathSeedText, "--path-seed");
  memoryLimit = sph::parseMemoryLimit(a.maxMemory, "--max-memory");
  sph::findMethod(st.sampler);
  sph::findGenerator(st.rng);
  if (!a.debugPixel.empty()) {
    std::tie(st.debugX, st.debugY) = sph::parsePixel(a.debugPixel, "--debug-pixel");
    st.debugSample = a.debugSample;
    if (!a.dumpDirections.empty()) sph::checkOutputPath("--dump-directions", a.dumpDirections);
  } else if (!a.dumpDirections.empty()) {
    throw std::runtime_error("--dump-directions needs --debug-pixel");
  } else if (a.debugSample >= 0) {
    throw std::runtime_error("--debug-sample needs --debug-pixel");
  } else {
    if (a.out.empty()) throw std::runtime_error("no output given (-o out.exr)");
    checkExt(a.out, ".exr", "output");
    sph::checkOutputPath("-o", a.out);
    if (!a.preview.empty()) checkExt(a.preview, ".png", "--preview"), sph::checkOutputPath("--preview", a.preview);
    if (!a.variancePath.empty())
      checkExt(a.variancePath, ".exr", "--variance"), sph::checkOutputPath("--variance", a.variancePath);
  }
  return {{"-o", a.out},
          {"--variance", a.variancePath},
          {"--preview", a.preview},
          {"--dump-directions", a.dumpDirections},
          {"--checkpoint", a.checkpoint}};  // read and rewritten
}

// The settings a scene file gives (pbrt-v4, Mitsuba 3) apply where the command line gives none.
void applySceneFileSettings(const CLI::App& app, const sph::render::Scene& scene, sph::render::RenderSettings& st) {
  const auto fileSet = sph::render::sceneFileSettings(scene);
  if (app.count("--spp") == 0 && fileSet.spp) st.spp = *fileSet.spp;
  if (app.count("--max-depth") == 0 && fileSet.maxDepth) st.maxDepth = *fileSet.maxDepth;
  if (app.count("--path-sampler") == 0 && fileSet.pathSampler) st.pathSampler = *fileSet.pathSampler;
  if (app.count("--light-selection") == 0 && fileSet.lightSelection) st.lightSelection = *fileSet.lightSelection;
  if (!fileSet.summary.empty()) std::cerr << fileSet.summary << " (the command line overrides)\n";
}

// Everything large is estimated before it is allocated.
void checkRenderMemory(const RenderArgs& a, const sph::render::Scene& scene, const sph::render::RenderSettings& st,
                       uint64_t memoryLimit) {
  using namespace sph::render;
  MemoryEstimate mem;
  addRenderMemory(mem, scene, st);
  const double px = double(st.width > 0 ? st.width : sceneWidth(scene)) * (st.height > 0 ? st.height : sceneHeight(scene));
  if (!a.referencePath.empty()) mem.add("--reference image, decoded (up to 6 floats per pixel while read)", px * 24.0);
  if (st.debugX < 0) mem.add("output encoding (one image copy)", px * 12.0);
  const int n = discrepancyN(st, sceneHasDiffuseTransmission(scene));
  if (n <= kMaxDiagnosticDiscrepancyN) mem.add("D(N) diagnostic point set", double(n) * 48.0);
  mem.check(memoryLimit, "this render");
}

// The render, with a progress bar on a terminal; Ctrl-C and SIGTERM stop it.
sph::render::RenderOutput renderWithProgress(const sph::render::Scene& scene, const sph::render::RenderSettings& st,
                                             const std::string& checkpoint, bool tty) {
  sph::installInterruptHandlers();  // Ctrl-C stops the render; SIGTERM removes temporary files
  sph::mpi::cancelOnSigterm(&sph::interruptRequested());  // ... but stops a render like Ctrl-C (mpirun, Slurm)
  const auto t0 = std::chrono::steady_clock::now();
  std::mutex mu;
  auto progress = [&](double f) {
    if (!tty) return;
    std::lock_guard<std::mutex> lock(mu);
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double eta = f > 0 ? el * (1 - f) / f : 0;
    const int bar = int(f * 40);
    std::fprintf(stderr, "\r[%.*s%*s] %5.1f%%  %.1fs elapsed, ETA %.1fs ", bar,
                 "########################################", 40 - bar, "", 100 * f, el, eta);
    std::fflush(stderr);
  };
  return sph::mpi::renderDistributed(scene, st, &sph::interruptRequested(), progress, checkpoint);
}

void warnNonFinite(const sph::render::RenderOutput& r) {
  if (!r.stats.nonFinite) return;
  std::cerr << "warning: " << r.stats.nonFinite << " non-finite sample(s) excluded; first:";
  for (size_t i = 0; i < r.nonFiniteSamples.size() && i < 8; ++i)
    std::cerr << " (" << r.nonFiniteSamples[i].x << "," << r.nonFiniteSamples[i].y << ") sample "
              << r.nonFiniteSamples[i].sample << ";";
  std::cerr << " reproduce with --debug-pixel X,Y --debug-sample S\n";
}

// All outputs or none: each goes to its temporary file, all are renamed once all are written.
void writeOutputs(const RenderArgs& a, const sph::render::RenderOutput& r) {
  sph::OutputSet files;
  files.stage(a.out, [&](const std::string& tmp) { sph::image::writeExrFile(tmp, r.image, r.metadata); });
  if (!a.variancePath.empty()) {
    auto md = r.metadata;
    md["content"] = "variance of the pixel mean";
    files.stage(a.variancePath, [&](const std::string& tmp) { sph::image::writeExrFile(tmp, r.variance, md); });
  }
  if (!a.preview.empty()) files.stage(a.preview, [&](const std::string& tmp) { sph::image::writePngFile(tmp, r.image); });
  files.commit();
}

// The summary line, the error against the reference and the D(N) diagnostic of the direction sets.
void printResults(const RenderArgs& a, const sph::render::Scene& scene, const sph::render::RenderSettings& st,
                  sph::render::RenderOutput& r, const sph::render::Image& reference) {
  using namespace sph::render;
  // Rates of the paths traced in this run (bands resumed from a checkpoint took no time here).
  const double s = std::max(r.stats.seconds, 1e-9);
  const double paths = double(r.stats.paths - r.stats.resumedPaths), rays = double(r.stats.rays - r.stats.resumedRays);
  const std::string resumed =
      r.stats.resumedPaths ? ", " + std::to_string(r.stats.resumedPaths) + " of the paths from the checkpoint" : "";
  std::printf("render: %dx%d, %d spp, %s/%s, %s, %.3f s, %spaths/s, %srays/s%s, effects: %s%s\n", r.image.width,
              r.image.height, st.spp, st.sampler.c_str(), st.rng.c_str(), std::string(toString(st.integrator)).c_str(),
              r.stats.seconds, human(paths / s).c_str(), human(rays / s).c_str(), resumed.c_str(),
              r.effectsSummary.c_str(), r.stats.partial ? " [PARTIAL: interrupted]" : "");
  if (!a.referencePath.empty() && !r.stats.partial) {
    r.image.name = a.out;
    std::printf("RMSE vs %s: %.6g (relative MSE %.6g)\n", a.referencePath.c_str(), sph::image::rmse(r.image, reference),
                sph::image::relMse(r.image, reference));
  }
  printDiscrepancy(st, sceneHasDiffuseTransmission(scene));  // sphere sampling only at diffuse BTDFs
  if (st.integrator == Integrator::Mis && sceneEnvironmentUsesSampler(scene)) printDiscrepancy(st, true, "environment");
}

int runRender(const CLI::App& app, const RenderArgs& a, sph::render::RenderSettings st) {
  using namespace sph::render;
  const SceneParameters params = sceneParameters(a.defines);
  if (a.list) {
    listChoices(a, params);
    return 0;
  }
  if (a.scenePath.empty()) throw std::runtime_error("no scene given (render SCENE -o out.exr)");
  uint64_t memoryLimit = 0;
  const std::vector<sph::PathParam> outputs = checkArgs(a, st, memoryLimit);
  checkFiles({a.scenePath}, a.referencePath, outputs);
  auto scene = loadShowingProgress(a.scenePath, params);
  checkFiles(sceneInputs(*scene), a.referencePath, outputs);
  for (const auto& w : sceneWarnings(*scene)) std::cerr << "warning: " << w << "\n";
  applySceneFileSettings(app, *scene, st);
  checkRenderMemory(a, *scene, st, memoryLimit);
  // A reference that cannot be compared is an error before any rendering time is spent.
  Image reference;
  if (!a.referencePath.empty()) {
    checkRegularFile(a.referencePath, "--reference");
    reference = loadReference(a.referencePath, st.width > 0 ? st.width : sceneWidth(*scene),
                              st.height > 0 ? st.height : sceneHeight(*scene));
  }
  if (st.integrator == Integrator::Bsdf && sceneHasPointLight(*scene))
    std::cerr << "warning: point lights contribute only through next-event estimation (--integrator=mis)\n";

  const bool tty = ::isatty(2) && st.debugX < 0 && sph::mpi::isRoot();
  RenderOutput r = renderWithProgress(*scene, st, a.checkpoint, tty);
  if (!sph::mpi::isRoot()) return r.stats.partial ? 130 : 0;  // rank 0 reports and writes
  // From here on (writing, the D(N) diagnostic) Ctrl-C ends the process at once, removing the
  // outputs' temporaries: an interrupted write leaves any old file intact.
  sph::stopCatchingInterrupts();
  if (tty) std::fprintf(stderr, "\r%*s\r", 90, "");
  if (st.debugX >= 0) {
    if (!a.dumpDirections.empty()) writeDirections(a.dumpDirections, st, r);
    std::cout << r.debugTrace;
    return r.stats.nonFinite ? 3 : 0;
  }
  warnNonFinite(r);
  writeOutputs(a, r);
  printResults(a, *scene, st, r, reference);
  if (r.stats.partial) {
    std::cerr << "interrupted: partial image written to " << a.out << " (metadata partial=true)\n";
    return 130;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) try {
  sph::mpi::Session mpiSession(argc, argv, /*cancellable=*/true);
  CLI::App app{"spheresample path tracer: renders a JSON scene or an OBJ model to a float32 EXR"};
  // --sampler, --rng, --spp, --threads, --width, --height, --max-depth, --integrator, --effects,
  // --path-sampler, --light-sampling, --diffuse-points, --pixel-sample: declared once with
  // convergence, with the command line's defaults (tools/render_options).
  sph::cli::RenderOptions renderOptions(app, sph::cli::RenderOptions::Scope::Render);
  RenderArgs args;
  addRenderArgs(app, args);
  if (const auto status = sph::parseCommandLine(app, argc, argv, 1)) return *status;
  try {
    const sph::mpi::QuietOtherRanks quiet;
    return runRender(app, args, renderOptions.settings());
  } catch (const std::bad_alloc&) {
    std::cerr << "render: error: " << sph::mpi::who()
              << "out of memory: the system refused an allocation that --max-memory admitted (physical memory, "
                 "swap or a ulimit is lower); lower --max-memory to be told before rendering, or render a smaller "
                 "image\n";
    return mpiSession.fail(1);
  } catch (const std::exception& e) {
    std::cerr << "render: error: " << sph::mpi::who() << e.what() << "\n";
    return mpiSession.fail(1);
  }
} catch (const std::exception& e) {  // from declaring the options, before the run's own handlers
  std::fprintf(stderr, "render: error: %s\n", e.what());
  return 1;
}
