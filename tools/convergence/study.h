// The `convergence` study driver: references, the run loop with resume, bias tests, report, plots.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "renderer/render.h"
#include "tools/study/analysis.h"

namespace sph::conv {

struct StudyOptions {
  std::vector<std::string> scenes;
  std::vector<std::string> samplers;  // method names (already expanded from all/paper)
  std::vector<std::string> rngs;
  std::vector<int> spps;              // ascending, unique
  int seeds = 4;
  uint64_t seedBase = 0;              // seeds are seedBase .. seedBase + seeds - 1
  std::vector<std::string> references;          // supplied reference EXRs, one per scene (or empty)
  std::vector<std::string> referenceVariances;  // optional, parallel to references
  int referenceSpp = 16384;
  std::string referenceSampler = "cosine", referenceRng = "pcg32";
  // Unset = the study's --integrator (the same image either way: both are unbiased).
  std::optional<render::Integrator> referenceIntegrator;
  uint64_t referenceSeed = 0x5EEDF00Dull;
  std::string outDir, cacheDir;       // cacheDir "" = outDir/reference
  // The settings every run of the study shares, resolved once from the command line
  // (tools/render_options): threads, max depth, size (0 = the scene's), integrator, effects, and
  // the path sampler, light sampling, diffuse points and light selection. Every render of the study
  // starts from them: a run sets its sampler, rng, spp and seed (and the scene's size), and its key
  // is made from the identity of those settings (render::renderIdentity); the reference is always
  // rendered with the independent sampler, area lights and power selection.
  render::RenderSettings settings;
  std::string baselineSampler = "cosine", baselineRng = "mt19937";
  bool plots = true;
  bool html = false;                  // also write the study page index.html (tools/report)
  std::string python;                 // "" = sph::pythonInterpreter() (tools/datadir)
  std::string title = "Convergence study";
  std::string commandLine;
  std::vector<std::string> notes;     // extra bullet lines for the report
  bool dryRun = false;
  CostKind cost = CostKind::Cpu;      // cost in efficiency / time-to-RMSE
  std::vector<double> targets;        // explicit RMSE targets; empty = from the baseline
  uint64_t maxMemory = 0;             // refuse a study whose estimated memory exceeds this; 0 = default
};

// Runs (or resumes) the study; returns the process exit code. Throws std::invalid_argument /
// std::runtime_error with a clear message on bad input (the caller prints it and exits 2).
int runStudy(const StudyOptions& opt);

// "1,2,4" or "1..1024" (powers of 2) or "1..256x4" (factor 4), comma-combinable; sorted, unique.
std::vector<int> parseSppList(const std::string& s);
// "all" = every registered method, "paper" = the paper's six, else a comma list (validated).
std::vector<std::string> parseSamplerList(const std::string& s);
std::vector<std::string> parseRngList(const std::string& s);

}  // namespace sph::conv
