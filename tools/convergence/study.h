// The `convergence` study driver: references, the run loop with resume, bias tests, report, plots.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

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
  std::string referenceIntegrator;    // "" = the study's --integrator (same image either way: both unbiased)
  uint64_t referenceSeed = 0x5EEDF00Dull;
  std::string outDir, cacheDir;       // cacheDir "" = outDir/reference
  int threads = 0, maxDepth = 8, width = 0, height = 0;
  std::string integrator = "mis", effects = "auto";
  // The study renders' path sampler, light sampling and source of the sphere method's points
  // (render's --path-sampler, --light-sampling, --diffuse-points). Other than the defaults, they
  // are part of every run key; the reference is always the independent sampler with area lights.
  std::string pathSampler = "independent", lightSampling = "area", diffusePoints = "generator";
  std::string lightSelection = "power";  // render's --light-selection: power | uniform | bvh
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
