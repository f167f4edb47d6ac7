// quadrature: worst-case errors, exact error identities and the quadrature study of sphere and
// hemisphere point sets (wce, eval, gp, caps, study).
#include <CLI/CLI.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include "discrepancy/cap.h"
#include "discrepancy/worst_case.h"
#include "tools/quadrature/experiments.h"
#include "tools/quadrature/functions.h"
#include "common/strings.h"
#include "common/cli_app.h"
#include "common/files.h"
#include "tools/quadrature/io.h"
#include "samplers/registry.h"
#include "tools/quadrature/study.h"
#include "tools/datadir/datadir.h"

namespace fs = std::filesystem;
using namespace sph;
using namespace sph::quad;
using disc::Measure;

namespace {


std::vector<std::string> splitComma(const std::string& s) { return splitTrimmed(s, ',', EmptyFields::Drop); }

// The options every point-file subcommand shares.
struct RuleArgs {
  std::string file, measure = "sphere", weights = "equal", domain;
  void add(CLI::App* c) {
    c->add_option("points", file, "CSV file of x,y,z unit vectors ('-' = standard input), as `discrepancy points` writes")
        ->required();
    c->add_option("--measure", measure, "target measure: sphere | hemisphere | cosine")->capture_default_str();
    c->add_option("--weights", weights,
                  "equal (1/N) | pdf:METHOD (rho_mu(x) / (N p(x)), p the method's exact pdf)")
        ->capture_default_str();
    c->add_option("--domain", domain, "domain of the pdf for pdf:METHOD: sphere | hemisphere (default: sphere for "
                                      "--measure sphere, else hemisphere)");
  }
};

struct Rule {
  PointFile pf;
  Measure mu;
  std::vector<double> w;
  std::string label;  // "equal" or "pdf:METHOD"
};

Rule makeRule(const RuleArgs& a) {
  Rule r;
  r.mu = forOption("--measure", [&] { return disc::parseMeasure(a.measure); });
  if (a.weights != "equal" && a.weights.rfind("pdf:", 0) != 0)
    throw UserError("--weights: expected equal or pdf:METHOD, got '" + a.weights + "'");
  const Method* method = nullptr;
  Domain domain = r.mu == Measure::Sphere ? Domain::Sphere : Domain::Hemisphere;
  if (a.weights != "equal") {
    method = &forOption("--weights", [&] { return std::cref(findMethod(a.weights.substr(4))); }).get();
    if (!a.domain.empty()) domain = forOption("--domain", [&] { return parseDomain(a.domain); });
    if (r.mu == Measure::Sphere && domain == Domain::Hemisphere)
      throw UserError("--measure sphere is not covered by --weights " + a.weights +
                      " on the hemisphere (its pdf is 0 for z < 0)");
  } else if (!a.domain.empty()) {
    throw UserError("--domain: only meaningful with --weights pdf:METHOD");
  }
  r.pf = quad::readPointFile(a.file);
  const auto& p = r.pf.points;
  if (method) {
    for (size_t i = 0; i < p.size(); ++i) {
      const double pd = method->pdf(p[i], domain);
      if (!(pd > 0) || !std::isfinite(pd))
        throw UserError(r.pf.where(i) + ": --weights " + a.weights + ": the pdf on the " + std::string(toString(domain)) +
                        " is 0 at this point (z = " + std::to_string(p[i].z) +
                        "), so it cannot come from the method; the measure is not covered");
    }
    r.w = forOption("--weights", [&] { return disc::pdfWeights(p, r.mu, *method, domain); });
  } else {
    r.w = disc::equalWeights(p.size());
    size_t outside = 0;
    for (const Vec3& x : p) outside += !disc::inSupport(r.mu, x);
    if (outside)
      std::cerr << "quadrature: note: " << outside << " of " << p.size() << " points lie outside the support of --measure "
                << a.measure << " (z < 0); with equal weights they only add error\n";
  }
  r.label = a.weights;
  return r;
}

struct EvalArgs {
  RuleArgs rule;
  std::string fnSpec;
  int rotations = 0;
  uint64_t seed = 1;
};

struct GpArgs {
  RuleArgs rule;
  int functions = 2000, degree = 24;
  uint64_t seed = 1;
  bool kernelCheck = false;
};

struct CapArgs {
  RuleArgs rule;
  int caps = 20000;
  uint64_t seed = 1;
};

struct StudyArgs {
  StudyOptions so;
  std::string methods, rngs, domains = "sphere,hemisphere", functions, csvOut, plotDir;
  std::string plotScript, python, pairPasses = "fused";
};

CLI::App* addEvalCommand(CLI::App& app, EvalArgs& a) {
  auto* ev = app.add_subcommand("eval", "estimate, exact integral and error of one test integrand (error last)");
  a.rule.add(ev);
  ev->add_option("--function", a.fnSpec,
                 "harmonic:l=L | vmf:kappa=K | clamped-cos | cap:h=H | cos-cap:h=H | cos-ggx:alpha=A, optional :axis=X/Y/Z")
      ->required();
  ev->add_option("--rotations", a.rotations, "if > 0: RMS error over this many random axes instead")->capture_default_str();
  addSeedOption(ev, "--seed", a.seed, "seed of the random axes (0 .. 2^64-1)");
  return ev;
}

CLI::App* addGpCommand(CLI::App& app, GpArgs& a) {
  auto* gp = app.add_subcommand("gp", "mean squared error of random functions of the Gaussian process with covariance "
                                      "1 + K truncated at --degree, against wce_L^2; ratio last");
  a.rule.add(gp);
  gp->add_option("--functions", a.functions, "number of random functions M")->capture_default_str();
  gp->add_option("--degree", a.degree, "truncation degree L of the process and of the kernel")->capture_default_str();
  addSeedOption(gp, "--seed", a.seed, "seed (0 .. 2^64-1)");
  gp->add_flag("--kernel-check", a.kernelCheck, "also compute wce_L^2 by the O(N^2 L) kernel form");
  return gp;
}

CLI::App* addCapsCommand(CLI::App& app, CapArgs& a) {
  auto* cp = app.add_subcommand("caps", "mean squared error over random caps against D_cap^2 / 2 (Stolarsky); ratio last");
  a.rule.add(cp);
  cp->add_option("--caps", a.caps, "number of random caps (uniform centre, uniform height)")->capture_default_str();
  addSeedOption(cp, "--seed", a.seed, "seed (0 .. 2^64-1)");
  return cp;
}

void addStudyCommand(CLI::App& app, StudyArgs& a) {
  auto* st = app.add_subcommand("study", "every method x generator x N x domain: discrepancies and errors to a CSV, plots");
  StudyOptions& so = a.so;
  st->add_option("--methods", a.methods, "comma-separated methods (default: all)");
  st->add_option("--rngs", a.rngs, "comma-separated generators (default: all)");
  st->add_option("--domains", a.domains, "comma-separated domains of the point sets")->capture_default_str();
  st->add_option("--n-min", so.nMin, "smallest N")->capture_default_str();
  st->add_option("--n-max", so.nMax, "largest N (N = n-min * 2^k)")->capture_default_str();
  st->add_option("--rotations", so.rotations, "random axes per test integrand")->capture_default_str();
  st->add_option("--gp-functions", so.gpFunctions, "GP functions per rule")->capture_default_str();
  st->add_option("--gp-degree", so.gpDegree, "GP truncation degree")->capture_default_str();
  st->add_option("--caps", so.caps, "random caps per rule")->capture_default_str();
  addSeedOption(st, "--seed", so.seed, "seed of the point sets and random integrands (0 .. 2^64-1)");
  st->add_option("--functions", a.functions, "semicolon-separated test integrands (default: " + [] {
    std::string s;
    for (const auto& f : defaultFunctions()) s += (s.empty() ? "" : ";") + f;
    return s;
  }() + ")");
  st->add_option("--pair-sums", a.pairPasses, "O(N^2) pair sums: fused (one pass over the pairs for both kernels and "
                                              "all weight vectors of a point set) | separate (one pass per kernel and "
                                              "weight vector; a benchmark baseline)")
      ->capture_default_str();
  st->add_option("--csv", a.csvOut, "output CSV")->required();
  st->add_option("--plot-dir", a.plotDir, "also draw the plots into this directory with tools/plot_quadrature.py");
  st->add_option("--plot-script", a.plotScript, "plot script; default: tools/plot_quadrature.py in the data folder");
  st->add_option("--python", a.python,
                 "Python interpreter with matplotlib; default: $SPH_PYTHON, else the one found at configure time, "
                 "else python3 on PATH");
}

int runWce(const RuleArgs& a) {
  const Rule r = makeRule(a);
  const auto w = disc::worstCase(r.pf.points, r.w, r.mu);
  const double c2 = disc::capDiscrepancy2(r.pf.points, r.w, r.mu);
  std::printf("N %zu measure %s weights %s W %.12g D_cap %.10g D %.10g wce %.10g\n", r.pf.points.size(),
              std::string(disc::toString(r.mu)).c_str(), r.label.c_str(), w.terms.weightSum, std::sqrt(c2), w.D, w.wce);
  return 0;
}

int runEval(const EvalArgs& a) {
  const FunctionSpec f = forOption("--function", [&] { return parseFunction(a.fnSpec); });
  if (a.rotations < 0 || a.rotations > 1000000) throw UserError("--rotations: must be in [0, 1000000]");
  const Rule r = makeRule(a.rule);
  auto estimate = [&](const FunctionSpec& s) {
    double e = 0;
    for (size_t i = 0; i < r.pf.points.size(); ++i) e += r.w[i] * evaluate(s, r.pf.points[i]);
    return e;
  };
  if (a.rotations == 0) {
    const double est = estimate(f), ex = exactIntegral(f, r.mu);
    std::printf("function %s measure %s weights %s estimate %.15g exact %.15g error %.6e\n", f.text.c_str(),
                std::string(disc::toString(r.mu)).c_str(), r.label.c_str(), est, ex, est - ex);
    return 0;
  }
  std::mt19937_64 rng(a.seed);
  double s2 = 0;
  for (int k = 0; k < a.rotations; ++k) {
    FunctionSpec s = f;
    s.axis = randomAxis(rng);
    const double e = estimate(s) - exactIntegral(s, r.mu);
    s2 += e * e;
  }
  std::printf("function %s measure %s weights %s rotations %d rms_error %.6e\n", f.text.c_str(),
              std::string(disc::toString(r.mu)).c_str(), r.label.c_str(), a.rotations, std::sqrt(s2 / a.rotations));
  return 0;
}

int runGp(const GpArgs& a) {
  if (a.functions < 2 || a.functions > 10000000) throw UserError("--functions: must be in [2, 1e7]");
  if (a.degree < 0 || a.degree > 200) throw UserError("--degree: must be in [0, 200]");
  const Rule r = makeRule(a.rule);
  const auto e = harmonicErrors(r.pf.points, r.w, r.mu, a.degree);
  const GpResult res = gpExperiment(e, a.degree, a.functions, a.seed);
  const auto full = disc::worstCase(r.pf.points, r.w, r.mu);
  std::printf("N %zu measure %s weights %s L %d M %d mse %.10g wce_L^2 %.10g", r.pf.points.size(),
              std::string(disc::toString(r.mu)).c_str(), r.label.c_str(), a.degree, a.functions, res.mse, res.wce2);
  if (a.kernelCheck) std::printf(" wce_L^2(kernel) %.10g", truncatedWce2Kernel(r.pf.points, r.w, r.mu, a.degree));
  std::printf(" wce^2(untruncated) %.10g se %.4f ratio %.6f\n", full.wce2, res.ratioSe, res.ratio);
  return 0;
}

int runCaps(const CapArgs& a) {
  if (a.caps < 2 || a.caps > 10000000) throw UserError("--caps: must be in [2, 1e7]");
  const Rule r = makeRule(a.rule);
  const CapResult res = capExperiment(r.pf.points, r.w, r.mu, a.caps, a.seed);
  std::printf("N %zu measure %s weights %s caps %d mse %.10g D_cap^2/2 %.10g se %.4f ratio %.6f\n", r.pf.points.size(),
              std::string(disc::toString(r.mu)).c_str(), r.label.c_str(), a.caps, res.mse, res.dcap2 / 2, res.ratioSe,
              res.ratio);
  return 0;
}

// The study's options from the command line's lists; the plot folder made and the plot script
// found before the study runs (it takes minutes).
void prepareStudy(StudyArgs& a) {
  if (a.pairPasses != "fused" && a.pairPasses != "separate")
    throw UserError("--pair-sums: expected fused or separate, got '" + a.pairPasses + "'");
  a.so.separatePairPasses = a.pairPasses == "separate";
  a.so.methods = splitComma(a.methods);
  a.so.rngs = splitComma(a.rngs);
  a.so.domains = splitComma(a.domains);
  if (!a.functions.empty()) {
    std::stringstream ss(a.functions);
    std::string f;
    while (std::getline(ss, f, ';'))
      if (!f.empty()) a.so.functions.push_back(f);
  }
  if (!a.plotDir.empty()) {
    if (a.plotScript.empty()) {
      try {
        a.plotScript = dataFile("tools/plot_quadrature.py").string();
      } catch (const std::runtime_error& e) {
        throw UserError(std::string("--plot-script: ") + e.what() + "; or pass the file explicitly");
      }
    }
    if (a.python.empty()) a.python = pythonInterpreter();
    std::error_code ec;
    if (fs::exists(a.plotDir) && !fs::is_directory(a.plotDir))
      throw UserError("--plot-dir: '" + a.plotDir + "' is not a directory");
    if (!fs::exists(a.plotDir) && !fs::create_directories(a.plotDir, ec))
      throw UserError("--plot-dir: cannot create '" + a.plotDir + "': " + ec.message());
  }
  try {  // the study reads no file but the plot script
    checkNoAliasing({{"--plot-script", a.plotScript}}, {{"--csv", a.csvOut}});
  } catch (const std::runtime_error& e) {
    throw UserError(e.what());
  }
}

int runStudyCommand(StudyArgs& a) {
  prepareStudy(a);
  const StudyResult res = forOption("", [&] { return runStudy(a.so); });
  quad::writeFileAtomically(a.csvOut, studyCsv(res));
  std::printf("study: %zu rules over %zu point-set rows in %.2f s, %zu skipped (not full sets); wrote %s\n",
              res.rows.size(), res.rows.size(), res.seconds, res.skipped.size(), a.csvOut.c_str());
  for (const auto& s : res.skipped) std::printf("  skipped %s\n", s.c_str());
  if (!a.plotDir.empty()) {  // about a minute for the full study: say so before, and the time after
    std::fprintf(stderr, "quadrature: drawing the plots into %s with %s ...\n", a.plotDir.c_str(), a.plotScript.c_str());
    const auto t0 = std::chrono::steady_clock::now();
    runPlotScript("--plot-dir", a.python, a.plotScript, {"--csv", a.csvOut, "--out", a.plotDir});
    std::fprintf(stderr, "quadrature: plots written in %.1f s\n",
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) try {
  CLI::App app{"Worst-case errors and exact error identities of sphere quadrature rules: the Cui-Freeden worst-case\n"
               "error (D_sphere, D_hemi, D_cos with equal or pdf weights), the L2 cap discrepancy (Stolarsky), test\n"
               "integrands with exact integrals, and the quadrature study."};
  app.require_subcommand(1);
  RuleArgs wa;
  auto* wce = app.add_subcommand("wce", "worst-case error of the rule for the measure (last on the line); with "
                                        "--measure sphere --weights equal it is sqrt(4 pi) D(N)");
  wa.add(wce);
  EvalArgs ea;
  auto* ev = addEvalCommand(app, ea);
  GpArgs ga;
  auto* gp = addGpCommand(app, ga);
  CapArgs ca;
  auto* cp = addCapsCommand(app, ca);
  StudyArgs sa;
  addStudyCommand(app, sa);
  if (const auto status = parseCommandLine(app, argc, argv, 1)) return *status;

  try {
    if (*wce) return runWce(wa);
    if (*ev) return runEval(ea);
    if (*gp) return runGp(ga);
    if (*cp) return runCaps(ca);
    return runStudyCommand(sa);
  } catch (const UserError& e) {
    std::cerr << "quadrature: error: " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "quadrature: error: " << e.what() << '\n';
    return 1;
  }
} catch (const std::exception& e) {  // from declaring the options, before the run's own handlers
  std::fprintf(stderr, "quadrature: error: %s\n", e.what());
  return 1;
}
