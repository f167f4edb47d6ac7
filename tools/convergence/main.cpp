// convergence: image error against a high-sample reference for every sampler x rng x spp x seed,
// with D(N), timing, bias tests, a resumable CSV, a Markdown report and plots.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <sstream>

#include "common/cli.h"
#include "common/cli_app.h"
#include "renderer/render_limits.h"
#include "mpi/distributed.h"
#include "samplers/path_sampler.h"
#include "samplers/registry.h"
#include "tools/convergence/study.h"
#include "tools/render_options/render_options.h"

namespace {

// The command line's text forms, parsed once the line is read.
struct StudyArgs {
  std::string samplers = "all", rngs = "halton,mt19937", spp = "1..1024", baseline;
  std::string seedBase = "0", referenceSeed, referenceIntegrator, maxMemory = "auto", cost = "cpu";
  bool noPlots = false;
};

void addStudyOptions(CLI::App& app, sph::conv::StudyOptions& o, StudyArgs& a) {
  app.add_option("scenes", o.scenes, "scene files (JSON or OBJ), one table each in the report")->required();
  app.add_option("--samplers", a.samplers, "all | paper | comma list of methods (" +
                                             sph::joinNames(sph::methodNames()) + ")")
      ->capture_default_str();
  app.add_option("--rngs", a.rngs, "all | paper | comma list of generators (" + sph::joinNames(sph::generatorNames()) + ")")
      ->capture_default_str();
  app.add_option("--spp", a.spp, "spp levels: comma list; A..B = powers of 2, A..BxF = factor F")->capture_default_str();
  app.add_option("--seeds", o.seeds, "seeds per configuration (>= 2 for the bias test)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 20));
  app.add_option("--seed-base", a.seedBase, "first seed")->capture_default_str();
  // One value per flag (repeat the flag per scene), so a vector option never swallows the scenes.
  auto* ref = app.add_option("--reference", o.references,
                             "reference EXR instead of rendering one; repeat once per scene, in scene order")
                  ->expected(1)
                  ->allow_extra_args(false)
                  ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--reference-variance", o.referenceVariances,
                 "per-pixel variance of the supplied reference's pixel mean (EXR), one per --reference")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  auto* refSpp = app.add_option("--reference-spp", o.referenceSpp, "spp of the rendered reference")
                     ->capture_default_str()
                     ->check(CLI::Range(1, 1 << 24));
  ref->excludes(refSpp);
  app.add_option("--reference-sampler", o.referenceSampler, "method of the rendered reference")->capture_default_str();
  app.add_option("--reference-rng", o.referenceRng, "generator of the rendered reference")->capture_default_str();
  app.add_option("--reference-integrator", a.referenceIntegrator,
                 "integrator of the rendered reference (default: --integrator); e.g. mis for a bsdf study")
      ->check(CLI::IsMember({"bsdf", "mis"}));
  app.add_option("--reference-seed", a.referenceSeed, "seed of the rendered reference (not a study seed)")
      ->capture_default_str();
  app.add_option("--cache-dir", o.cacheDir, "where rendered references are cached (default OUT/reference)");
  app.add_option("--out", o.outDir, "output directory")->required();
}

// After the render options (declared between the two parts, as `render` declares them).
void addReportOptions(CLI::App& app, sph::conv::StudyOptions& o, StudyArgs& a) {
  app.add_option("--baseline", a.baseline,
                     "sampler:rng whose RMSE sets the time-to-RMSE targets (default: cosine with the first of --rngs, "
                     "if cosine is studied, else the first studied sampler and generator)");
  app.add_option("--max-memory", a.maxMemory,
                 "refuse a study whose estimated memory exceeds this (bytes, or with K/M/G/T; auto = 3/4 of the "
                 "machine's memory)")
      ->capture_default_str();
  app.add_option("--title", o.title, "report title")->capture_default_str();
  app.add_option("--note", o.notes, "extra line for the report (repeatable)")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--python", o.python, "python with matplotlib for the plots (default: $SPH_PYTHON, else the one found at configure time, else python3 on PATH)");
  app.add_option("--target-rmse", o.targets,
                 "RMSE values for the time-to-RMSE columns (comma list; default: the baseline's RMSE at 1/16 of "
                 "and at the largest spp)")
      ->delimiter(',')
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->check(CLI::PositiveNumber);
  app.add_option("--cost", a.cost, "time used as the cost: cpu (process CPU seconds; robust on a shared machine) | wall")
      ->check(CLI::IsMember({"cpu", "wall"}))
      ->capture_default_str();
  app.add_flag("--no-plots", a.noPlots, "skip the matplotlib plots");
  app.add_flag("--html", o.html, "also write OUT/index.html: the study as a static page (see `report`)");
  app.add_flag("--dry-run", o.dryRun, "print the number of runs and camera paths, render nothing");
}

std::string commandLineOf(int argc, char** argv) {
  std::ostringstream cmd;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    cmd << (i ? " " : "") << (a.find_first_of(" \t'\"") == std::string::npos ? a : "'" + a + "'");
  }
  return cmd.str();
}

// The baseline of the time-to-RMSE targets: a studied configuration, so the report always has one.
void resolveBaseline(sph::conv::StudyOptions& o, std::string baseline) {
  if (baseline.empty()) {
    const bool cosine = std::find(o.samplers.begin(), o.samplers.end(), "cosine") != o.samplers.end();
    baseline = (cosine ? std::string("cosine") : o.samplers.front()) + ":" + o.rngs.front();
  }
  const size_t colon = baseline.find(':');
  if (colon == std::string::npos) throw std::invalid_argument("--baseline: expected sampler:rng, got '" + baseline + "'");
  o.baselineSampler = baseline.substr(0, colon);
  o.baselineRng = baseline.substr(colon + 1);
  sph::findMethod(o.baselineSampler);  // throw listing the valid names
  sph::findGenerator(o.baselineRng);
  const bool studied = std::find(o.samplers.begin(), o.samplers.end(), o.baselineSampler) != o.samplers.end() &&
                       std::find(o.rngs.begin(), o.rngs.end(), o.baselineRng) != o.rngs.end();
  if (!studied)
    throw std::invalid_argument("--baseline " + baseline +
                                " is not one of the studied configurations (add it to --samplers and --rngs)");
}

void resolveStudyOptions(sph::conv::StudyOptions& o, const StudyArgs& a) {
  o.samplers = sph::conv::parseSamplerList(a.samplers);
  o.rngs = sph::conv::parseRngList(a.rngs);
  o.spps = sph::conv::parseSppList(a.spp);
  resolveBaseline(o, a.baseline);
  // The option's check admitted only the integrators' names.
  if (!a.referenceIntegrator.empty()) o.referenceIntegrator = sph::render::parseIntegrator(a.referenceIntegrator);
  o.seedBase = sph::parseU64(a.seedBase, "--seed-base");
  o.referenceSeed = sph::parseU64(a.referenceSeed, "--reference-seed");
  if (o.seedBase > UINT64_MAX - uint64_t(o.seeds - 1)) throw std::invalid_argument("--seed-base + --seeds overflows 64 bits");
  o.maxMemory = sph::render::parseMemoryLimit(a.maxMemory, "--max-memory");
  for (const std::string& r : o.references) sph::render::checkRegularFile(r, "--reference");
  for (const std::string& r : o.referenceVariances)
    if (!r.empty()) sph::render::checkRegularFile(r, "--reference-variance");
}

}  // namespace

int main(int argc, char** argv) try {
  sph::mpi::Session mpiSession(argc, argv, /*cancellable=*/true);  // runs shared over MPI ranks (docs/mpi.md)
  sph::conv::StudyOptions o;
  CLI::App app{
      "Convergence study: RMSE / relative MSE of renders against a high-sample reference for each sampler, "
      "rng, spp and seed, next to the sampler's D(N) and the render time. Outputs in --out: runs.csv (one "
      "row per run; an interrupted study resumes from it), summary.csv, report.md, plots/*.png|svg, runs/*.exr."};
  StudyArgs args;
  args.referenceSeed = std::to_string(o.referenceSeed);
  addStudyOptions(app, o, args);
  // --threads, --width, --height, --max-depth, --integrator, --effects, --path-sampler,
  // --light-sampling, --light-selection, --diffuse-points: declared once with `render`, with its defaults, so a
  // study renders as `render` does (tools/render_options).
  sph::cli::RenderOptions renderOptions(app, sph::cli::RenderOptions::Scope::Study);
  addReportOptions(app, o, args);
  if (const auto status = sph::parseCommandLine(app, argc, argv, 2)) return *status;
  o.settings = renderOptions.settings();
  o.plots = !args.noPlots;
  o.cost = args.cost == "wall" ? sph::conv::CostKind::Wall : sph::conv::CostKind::Cpu;
  o.commandLine = commandLineOf(argc, argv);
  try {
    resolveStudyOptions(o, args);
    const sph::mpi::QuietOtherRanks quiet;
    return sph::conv::runStudy(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "convergence: error: %s%s\n", sph::mpi::who().c_str(), e.what());
    return mpiSession.fail(2);
  }
} catch (const std::exception& e) {  // from declaring the options, before the run's own handlers
  std::fprintf(stderr, "convergence: error: %s\n", e.what());
  return 2;
}
