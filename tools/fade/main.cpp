// `fade`: the fade study (fade.h) from one command: CSVs, a markdown summary and, with
// --plot-dir, the plots (tools/plot_fade.py).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>

#include "common/files.h"
#include "tools/datadir/datadir.h"
#include "tools/fade/fade.h"

namespace {

namespace fs = std::filesystem;

}  // namespace

int main(int argc, char** argv) try {
  using namespace sph;
  fade::Options o;
  std::string out, plotDir, plotScript, python;
  std::vector<std::string> integrators{"bsdf", "mis"}, pixelSamples{"center", "jitter"};
  CLI::App app{"fade study: does a discrepancy of the per-pixel direction sets still rank samplers by image error "
               "as renders go from one hemisphere quadrature per pixel to full path tracing, and how much of the "
               "error do the direction sets control?"};
  app.add_option("--out", out, "output folder: fade.csv (one row per step and sampler), fade-steps.csv, fade-summary.md")
      ->required();
  app.add_option("--scenes", o.scenes, "bundled scenes: hemisphere-ao, hemisphere-sun, cornell-box")
      ->delimiter(',')->capture_default_str();
  app.add_option("--depths", o.depths, "max depths")->delimiter(',')->capture_default_str();
  app.add_option("--integrators", integrators, "bsdf, mis")->delimiter(',')->capture_default_str();
  app.add_option("--pixel-samples", pixelSamples, "center, jitter")->delimiter(',')->capture_default_str();
  app.add_option("--methods", o.methods, "sampler methods (default: all of render --list)")->delimiter(',');
  app.add_option("--rngs", o.rngs, "generators")->delimiter(',')->capture_default_str();
  app.add_option("--n", o.ns, "samples per pixel = direction-set sizes N")->delimiter(',')->capture_default_str();
  app.add_option("--width", o.width, "image width")->capture_default_str();
  app.add_option("--height", o.height, "image height")->capture_default_str();
  app.add_option("--dir-seeds", o.dirSeeds, "direction seeds per sampler (A)")->capture_default_str();
  app.add_option("--path-seeds", o.pathSeeds, "path seeds per direction seed (B)")->capture_default_str();
  app.add_option("--ref-spp", o.refSpp, "samples per pixel of each of the two reference halves")->capture_default_str();
  app.add_option("--dump-pixels", o.dumpPixels, "pixels whose direction sets give a sampler's discrepancies")
      ->capture_default_str();
  app.add_option("--threads", o.threads, "worker threads (0 = all)")->capture_default_str();
  app.add_option("--cache", o.cacheDir, "folder that keeps the reference images between runs");
  app.add_option("--plot-dir", plotDir, "also draw the plots into this folder with tools/plot_fade.py");
  app.add_option("--plot-script", plotScript, "plot script; default: tools/plot_fade.py in the data folder");
  app.add_option("--python", python,
                 "Python interpreter with matplotlib; default: $SPH_PYTHON, else the one found at configure time, "
                 "else python3 on PATH");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 1;
  }
  try {
    o.integrators.clear();
    for (const auto& s : integrators) {
      try {
        o.integrators.push_back(render::parseIntegrator(s));
      } catch (const std::exception& e) {
        throw std::invalid_argument(std::string("--integrators: ") + e.what());
      }
    }
    o.pixelSamples.clear();
    for (const auto& s : pixelSamples) {
      try {
        o.pixelSamples.push_back(render::parsePixelSample(s));
      } catch (const std::exception& e) {
        throw std::invalid_argument(std::string("--pixel-samples: ") + e.what());
      }
    }
    fade::validate(o);
    std::error_code ec;
    if (fs::exists(out) && !fs::is_directory(out)) throw std::invalid_argument("--out: '" + out + "' is not a folder");
    if (!fs::exists(out) && !fs::create_directories(out, ec))
      throw std::invalid_argument("--out: cannot create '" + out + "': " + ec.message());
    if (!plotDir.empty()) {
      if (plotScript.empty()) {
        try {
          plotScript = dataFile("tools/plot_fade.py").string();
        } catch (const std::runtime_error& e) {
          throw std::invalid_argument(std::string("--plot-script: ") + e.what() + "; or pass the file explicitly");
        }
      }
      if (python.empty()) python = pythonInterpreter();
      if (fs::exists(plotDir) && !fs::is_directory(plotDir))
        throw std::invalid_argument("--plot-dir: '" + plotDir + "' is not a folder");
      if (!fs::exists(plotDir) && !fs::create_directories(plotDir, ec))
        throw std::invalid_argument("--plot-dir: cannot create '" + plotDir + "': " + ec.message());
    }
    const fade::Results res = fade::run(o, [](const std::string& line) {
      std::fprintf(stderr, "fade: %s\n", line.c_str());
    });
    const fs::path dir(out);
    writeFileAtomically((dir / "fade.csv").string(), fade::rowsCsv(res));
    writeFileAtomically((dir / "fade-steps.csv").string(), fade::stepsCsv(res));
    writeFileAtomically((dir / "fade-summary.md").string(), fade::markdown(res, o));
    std::printf("fade: %zu rows, %zu step summaries, %.1f s CPU, %.1f s wall; wrote %s/fade.csv, fade-steps.csv, fade-summary.md\n",
                res.rows.size(), res.steps.size(), res.cpuSeconds, res.wallSeconds, out.c_str());
    if (!plotDir.empty()) {
      runPlotScript("--plot-dir", python, plotScript,
                    {"--csv", (dir / "fade.csv").string(), "--steps", (dir / "fade-steps.csv").string(), "--out", plotDir});
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "fade: error: " << e.what() << '\n';
    return 1;
  }
} catch (const std::exception& e) {  // from declaring the options, before the run's own handlers
  std::fprintf(stderr, "fade: error: %s\n", e.what());
  return 1;
}
