// `render`: command-line front end of sph_renderer.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>

#include "metrics.h"  // tools/convergence: RMSE and relative MSE, shared with the convergence study
#include "render.h"
#include "samplers/discrepancy.h"
#include "samplers/pointset.h"
#include "samplers/registry.h"

namespace {

std::atomic<bool> gCancel{false};

extern "C" void onSigint(int) {
  gCancel.store(true);
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process at once
}

std::string human(double v) {
  char buf[32];
  if (v >= 1e9) std::snprintf(buf, sizeof buf, "%.2f G", v / 1e9);
  else if (v >= 1e6) std::snprintf(buf, sizeof buf, "%.2f M", v / 1e6);
  else if (v >= 1e3) std::snprintf(buf, sizeof buf, "%.2f k", v / 1e3);
  else std::snprintf(buf, sizeof buf, "%.2f ", v);
  return buf;
}

void checkWritable(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
  if (!fs::is_directory(dir)) throw std::runtime_error(path + ": output folder '" + dir.string() + "' does not exist");
  if (::access(dir.c_str(), W_OK) != 0) throw std::runtime_error(path + ": output folder is not writable");
}

void checkExt(const std::string& path, const char* ext, const char* what) {
  if (std::filesystem::path(path).extension() != ext)
    throw std::runtime_error(path + ": " + what + " must end in " + ext);
}

// D(N) of the direction set the sampler deals to one (pixel, depth) at N = spp, on the domain the
// scene's diffuse lobes sample (the sphere only if some material has a BTDF). The paper's
// experiment needs a full set; if spp is not one, the smallest full set above it is scored and
// named (the convergence study does the same).
void printDiscrepancy(const sph::render::RenderSettings& st, bool sphere) {
  const sph::Method& m = sph::findMethod(st.sampler);
  const sph::Domain d = sphere ? sph::Domain::Sphere : sph::Domain::Hemisphere;
  const int n = m.smallestFullSet(d, st.spp);
  if (n == 0) throw std::runtime_error("no full point set of " + st.sampler + " near spp = " + std::to_string(st.spp));
  const double dn = sph::discrepancy(sph::generatePoints(m.name(), st.rng, n, st.seed, d));
  char context[128];
  if (sphere)
    std::snprintf(context, sizeof context, "iid uniform points: %.6f", sph::discrepancyIid(n));
  else  // facts.md: the limits of hemisphere-only sets under the sphere kernel
    std::snprintf(context, sizeof context, "hemisphere sets plateau: uniform 0.100322, cosine 0.136089");
  std::printf("D(N): %s/%s, N = %d%s, %s: %.6f (%s)\n", st.sampler.c_str(), st.rng.c_str(), n,
              n == st.spp ? "" : " (smallest full set >= spp)", std::string(sph::toString(d)).c_str(), dn, context);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace sph::render;
  CLI::App app{"spheresample path tracer: renders a JSON scene or an OBJ model to a float32 EXR"};
  RenderSettings st;
  std::string scenePath, out, preview, variancePath, debugPixel, referencePath;
  int debugSample = -1;
  bool list = false;
  app.add_option("scene", scenePath, "scene file (.json) or model (.obj)");
  app.add_option("--sampler", st.sampler, "direction sampling method for diffuse lobes (see --list)");
  app.add_option("--rng", st.rng, "generator feeding the method (see --list)");
  app.add_option("--spp", st.spp, "samples per pixel")->check(CLI::Range(1, 1 << 24));
  app.add_option("--seed", st.seed, "seed of every random stream");
  app.add_option("--threads", st.threads, "worker threads (0 = all)")->check(CLI::Range(0, 4096));
  app.add_option("--width", st.width, "image width (0 = scene's)")->check(CLI::Range(0, 1 << 15));
  app.add_option("--height", st.height, "image height (0 = scene's)")->check(CLI::Range(0, 1 << 15));
  app.add_option("--max-depth", st.maxDepth, "maximum scattering events (1 = direct light)")->check(CLI::Range(0, 1024));
  std::map<std::string, Integrator> integrators;
  for (Integrator i : {Integrator::Bsdf, Integrator::Mis}) integrators[std::string(toString(i))] = i;
  std::map<std::string, EffectsMode> effectsModes;
  for (EffectsMode e : {EffectsMode::Auto, EffectsMode::All}) effectsModes[std::string(toString(e))] = e;
  app.add_option("--integrator", st.integrator, "bsdf (directions only from the sampler) or mis (NEE + MIS)")
      ->transform(CLI::CheckedTransformer(integrators));
  app.add_option("--effects", st.effects, "auto (integrator specialised on the scene's effects) or all")
      ->transform(CLI::CheckedTransformer(effectsModes));
  std::map<std::string, sph::PathSamplerKind> pathSamplers;
  for (const std::string& n : sph::pathSamplerNames()) pathSamplers[n] = sph::parsePathSamplerKind(n);
  std::map<std::string, LightSampling> lightModes;
  for (LightSampling l : {LightSampling::Area, LightSampling::SolidAngle}) lightModes[std::string(toString(l))] = l;
  std::map<std::string, DiffusePoints> diffuseModes;
  for (DiffusePoints d : {DiffusePoints::Generator, DiffusePoints::PathSampler})
    diffuseModes[std::string(toString(d))] = d;
  app.add_option("--path-sampler", st.pathSampler,
                 "numbers of pixel jitter, light choice/point, lobe choice, Russian roulette: independent "
                 "(hashes, default), sobol-owen (padded Owen-scrambled Sobol'), zsobol (Morton-ordered pixels)")
      ->transform(CLI::CheckedTransformer(pathSamplers));
  app.add_option("--light-sampling", st.lightSampling,
                 "points on triangle lights: area (default) or solid-angle (spherical triangles; area where degenerate)")
      ->transform(CLI::CheckedTransformer(lightModes));
  app.add_option("--diffuse-points", st.diffusePoints,
                 "(u, v) points of the sampler method: generator (--rng, default) or path-sampler")
      ->transform(CLI::CheckedTransformer(diffuseModes));
  app.add_option("-o,--output", out, "output EXR (float32, metadata)");
  app.add_option("--preview", preview, "sRGB PNG preview");
  app.add_option("--variance", variancePath, "EXR of the per-pixel variance of the pixel mean");
  app.add_option("--reference", referencePath, "EXR to compare with: prints RMSE and relative MSE against it");
  app.add_option("--debug-pixel", debugPixel, "X,Y: render only this pixel and print a per-vertex trace");
  app.add_option("--debug-sample", debugSample, "with --debug-pixel: only this sample index");
  app.add_flag("--list", list, "list sampler methods, generators and (with SCENE) the scene's effect set");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    if (list) {
      std::cout << "methods (--sampler):\n";
      for (const sph::Method* m : sph::allMethods()) std::cout << "  " << m->name() << "  " << m->summary() << "\n";
      std::cout << "generators (--rng):\n";
      for (const sph::GeneratorInfo* g : sph::allGenerators()) std::cout << "  " << g->name << "  " << g->summary << "\n";
      if (!scenePath.empty()) {
        auto scene = loadScene(scenePath);
        std::cout << "scene " << scenePath << ": " << sceneWidth(*scene) << "x" << sceneHeight(*scene)
                  << ", hash " << sceneHashOf(*scene) << "\n  effects: " << effectsSummary(*scene) << "\n";
        for (const auto& w : sceneWarnings(*scene)) std::cout << "  warning: " << w << "\n";
      }
      return 0;
    }
    if (scenePath.empty()) throw std::runtime_error("no scene given (render SCENE -o out.exr)");
    // Fail on bad names / paths before loading or rendering anything.
    sph::findMethod(st.sampler);
    sph::findGenerator(st.rng);
    if (!debugPixel.empty()) {
      if (std::sscanf(debugPixel.c_str(), "%d,%d", &st.debugX, &st.debugY) != 2 || st.debugX < 0 || st.debugY < 0)
        throw std::runtime_error("--debug-pixel expects X,Y (non-negative integers)");
      st.debugSample = debugSample;
    } else if (debugSample >= 0) {
      throw std::runtime_error("--debug-sample needs --debug-pixel");
    } else {
      if (out.empty()) throw std::runtime_error("no output given (-o out.exr)");
      checkExt(out, ".exr", "output");
      checkWritable(out);
      if (!preview.empty()) checkExt(preview, ".png", "--preview"), checkWritable(preview);
      if (!variancePath.empty()) checkExt(variancePath, ".exr", "--variance"), checkWritable(variancePath);
    }

    auto scene = loadScene(scenePath);
    for (const auto& w : sceneWarnings(*scene)) std::cerr << "warning: " << w << "\n";
    // A reference that cannot be compared is an error before any rendering time is spent.
    Image reference;
    if (!referencePath.empty()) {
      reference = readExr(referencePath);
      const int w = st.width > 0 ? st.width : sceneWidth(*scene), h = st.height > 0 ? st.height : sceneHeight(*scene);
      if (reference.width != w || reference.height != h)
        throw std::runtime_error("--reference " + referencePath + ": image is " + std::to_string(reference.width) + "x" +
                                 std::to_string(reference.height) + ", the render is " + std::to_string(w) + "x" +
                                 std::to_string(h));
      sph::conv::checkFinite({reference.width, reference.height, reference.rgb, referencePath});
    }
    if (st.integrator == Integrator::Bsdf && effectsSummary(*scene).find("point") != std::string::npos)
      std::cerr << "warning: point lights contribute only through next-event estimation (--integrator=mis)\n";

    std::signal(SIGINT, onSigint);
    const bool tty = ::isatty(2) && st.debugX < 0;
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
    RenderOutput r = render(*scene, st, &gCancel, progress);
    if (tty) std::fprintf(stderr, "\r%*s\r", 90, "");

    if (st.debugX >= 0) {
      std::cout << r.debugTrace;
      return r.stats.nonFinite ? 3 : 0;
    }
    if (r.stats.nonFinite) {
      std::cerr << "warning: " << r.stats.nonFinite << " non-finite sample(s) excluded; first:";
      for (size_t i = 0; i < r.nonFiniteSamples.size() && i < 8; ++i)
        std::cerr << " (" << r.nonFiniteSamples[i].x << "," << r.nonFiniteSamples[i].y << ") sample "
                  << r.nonFiniteSamples[i].sample << ";";
      std::cerr << " reproduce with --debug-pixel X,Y --debug-sample S\n";
    }
    writeExr(out, r.image, r.metadata);
    if (!variancePath.empty()) {
      auto md = r.metadata;
      md["content"] = "variance of the pixel mean";
      writeExr(variancePath, r.variance, md);
    }
    if (!preview.empty()) writePng(preview, r.image);
    const double s = std::max(r.stats.seconds, 1e-9);
    std::printf("render: %dx%d, %d spp, %s/%s, %s, %.3f s, %spaths/s, %srays/s, effects: %s%s\n", r.image.width,
                r.image.height, st.spp, st.sampler.c_str(), st.rng.c_str(), std::string(toString(st.integrator)).c_str(), r.stats.seconds,
                human(double(r.stats.paths) / s).c_str(), human(double(r.stats.rays) / s).c_str(),
                r.effectsSummary.c_str(), r.stats.partial ? " [PARTIAL: interrupted]" : "");
    if (!referencePath.empty() && !r.stats.partial) {
      const sph::conv::ImageView a{r.image.width, r.image.height, r.image.rgb, out};
      const sph::conv::ImageView b{reference.width, reference.height, reference.rgb, referencePath};
      std::printf("RMSE vs %s: %.6g (relative MSE %.6g)\n", referencePath.c_str(), sph::conv::rmse(a, b),
                  sph::conv::relMse(a, b));
    }
    printDiscrepancy(st, r.effectsSummary.find("T.diffuse") != std::string::npos);  // sphere sampling only at diffuse BTDFs
    if (r.stats.partial) {
      std::cerr << "interrupted: partial image written to " << out << " (metadata partial=true)\n";
      return 130;
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "render: error: " << e.what() << "\n";
    return 1;
  }
}
