// The quadrature study: every method x generator x N x domain, scored by each discrepancy and by
// the errors of the test integrands, under each (measure, weights) rule that applies.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "tools/quadrature/functions.h"

namespace sph::quad {

struct StudyOptions {
  std::vector<std::string> methods, rngs, domains;  // empty: all methods / generators; sphere,hemisphere
  int nMin = 96, nMax = 12288;
  int rotations = 16;    // random axes per test integrand
  int gpFunctions = 32;  // GP functions per rule
  int gpDegree = 24;
  int caps = 256;        // random caps per rule
  uint64_t seed = 1;     // generator seed of the point sets and of the random integrands
  std::vector<std::string> functions;  // empty: defaultFunctions()
  bool separatePairPasses = false;     // one pair pass per kernel and weight vector (benchmark baseline)
};

std::vector<std::string> defaultFunctions();

struct StudyRow {
  std::string method, rng, domain, measure, weights;
  int n = 0;
  double dSphere = 0;  // the paper's D(N) of the set (D_sphere, equal)
  double d = 0;        // D_mu of this rule = wce / sqrt(4 pi)
  double wce = 0;
  double dCap = 0;     // sqrt(D_cap^2)
  double gpWce = 0;    // wce_L (truncated kernel)
  double gpRms = 0;    // RMS error over the GP functions
  double capRms = 0;   // RMS error over the random caps (identity: D_cap / sqrt 2)
  std::vector<double> errors;  // RMS error over the rotations, per function
};

struct StudyResult {
  std::vector<std::string> functions;  // column names of `errors`
  std::vector<StudyRow> rows;
  std::vector<std::string> skipped;    // "method/domain/N: reason"
  double seconds = 0;
};

// Throws std::invalid_argument (message names the option) for unknown names or bad ranges.
StudyResult runStudy(const StudyOptions& opt);
std::string studyCsv(const StudyResult& r);

}  // namespace sph::quad
