// Aggregation of the study's rows into per-sampler series, power-law fits, the interpolated time
// needed to reach a given RMSE, and the Markdown report.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "tools/study/metrics.h"
#include "tools/study/store.h"

namespace sph::conv {

// One (scene, sampler, rng, spp) configuration, over its seeds.
struct ConfigPoint {
  int spp = 0;
  int seeds = 0;
  double mse = 0;         // mean over seeds
  double rmse = 0;        // sqrt(mean MSE): the RMS error of one run
  double rmseMin = 0, rmseMax = 0;  // spread over seeds
  double relMse = 0;      // mean over seeds
  double seconds = 0;     // mean cost of one run: CPU or wall seconds (see aggregate())
  double wallSeconds = 0, cpuSeconds = 0;  // both means
  double pathsPerSec = 0; // mean
  double efficiency = 0;  // 1 / (MSE · seconds)
  double dn = 0;          // mean D(N') over seeds
  int dnN = 0;
  std::string dnDomain;
  uint64_t nonFinite = 0; // summed over seeds
  std::optional<BiasResult> bias;
};

// Everything but spp and seed of a key identifies a series.
struct Series {
  std::string scene, sceneHash, sampler, rng, integrator, effects, reference;
  int width = 0, height = 0, maxDepth = 0;
  std::vector<ConfigPoint> points;  // ascending spp
  double slope = 0;                 // fitted d log RMSE / d log spp
  int slopePoints = 0;
  std::string label() const { return sampler + " × " + rng; }
};

// Least-squares fit of log y = a + b log x; returns {b, a}; NaN when fewer than 2 valid points.
struct PowerFit {
  double slope, intercept;
  int n;
};
PowerFit fitLogLog(const std::vector<double>& x, const std::vector<double>& y);

// Group rows into series (ordered by scene as first seen, then sampler, rng) and fit slopes over
// spp >= minSlopeSpp.
// `cost` is CostKind::Cpu or CostKind::Wall: which time is the cost in efficiency and time-to-RMSE.
enum class CostKind { Cpu, Wall };
std::vector<Series> aggregate(const std::vector<RunRow>& rows, int minSlopeSpp = 1, CostKind cost = CostKind::Cpu);

// Time a series needs to reach RMSE `target`: log-log interpolation of seconds against RMSE
// between the last point above the target and the first point at or below it. A target slightly
// below the last measured RMSE (down to lastRmse / maxExtrapolation) is extrapolated along the
// log-log line through the last two points and marked as such; further below it is NotReached.
struct TimeToRmse {
  enum class Kind { Interpolated, Extrapolated, AtFirstPoint, NotReached } kind = Kind::NotReached;
  double seconds = 0;  // Interpolated: the estimate; AtFirstPoint: time of the first (cheapest) point
  double spp = 0;      // spp interpolated the same way (log-log)
  double bestRmse = 0; // NotReached: the lowest RMSE measured
};
TimeToRmse timeToReach(const Series& s, double target, double maxExtrapolation = 1.25);

struct SceneInfo {
  std::string scene, sceneHash, effectsSummary, referenceDescription;
  double referenceNoiseRmse = -1;  // sqrt(mean variance of the reference pixel mean); < 0 unknown
};

struct ReportContext {
  std::string title = "Convergence study";
  std::string command;              // exact command line
  std::vector<std::string> notes;   // bullet lines (machine, load, wall time, ...)
  std::vector<SceneInfo> scenes;
  std::string baselineSampler = "cosine", baselineRng = "mt19937";
  std::vector<std::string> plots;   // per scene (same order as scenes), relative to the report; may be ""
  double flagSigma = 4.0;
  CostKind cost = CostKind::Cpu;
  std::vector<double> targets;      // explicit RMSE targets (all scenes); empty = defaultTargets()
};

// Targets used for "time to RMSE": the baseline's RMSE at its largest spp and at 1/16 of it.
std::vector<double> defaultTargets(const std::vector<Series>& sceneSeries, const ReportContext& ctx);

std::string markdownReport(const std::vector<Series>& series, const ReportContext& ctx);
// One row per configuration, read by tools/plot_convergence.py.
std::string summaryCsv(const std::vector<Series>& series, CostKind cost = CostKind::Cpu);

}  // namespace sph::conv
