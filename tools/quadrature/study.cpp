#include "tools/quadrature/study.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>

#include "discrepancy/cap.h"
#include "discrepancy/worst_case.h"
#include "tools/quadrature/experiments.h"
#include "discrepancy/discrepancy.h"
#include "samplers/pointset.h"
#include "samplers/registry.h"

namespace sph::quad {
namespace {
using disc::Measure;
constexpr double kPi = std::numbers::pi;

struct Condition {
  Measure mu;
  bool pdf;
};

std::vector<Condition> conditionsFor(Domain d) {
  if (d == Domain::Sphere) return {{Measure::Sphere, false}, {Measure::Sphere, true}};
  return {{Measure::Sphere, false}, {Measure::Hemisphere, false}, {Measure::Hemisphere, true},
          {Measure::Cosine, false}, {Measure::Cosine, true}};
}

struct Job {
  std::string method, rng;
  Domain domain;
  int n;
};

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}
}  // namespace

std::vector<std::string> defaultFunctions() {
  return {"harmonic:l=2", "harmonic:l=6", "vmf:kappa=8", "clamped-cos", "cos-ggx:alpha=0.3", "cap:h=0.5", "cos-cap:h=0.8"};
}

namespace {

// The study's axes, each name checked against its registry (the message names the option).
struct StudyAxes {
  std::vector<std::string> methods, rngs;
  std::vector<Domain> domains;
  std::vector<FunctionSpec> fns;
};

template <class F>
auto withOption(const char* option, F&& f) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(option) + ": " + e.what());
  }
}

StudyAxes studyAxes(const StudyOptions& opt) {
  if (opt.nMin < 1) throw std::invalid_argument("--n-min: must be >= 1");
  if (opt.nMax < opt.nMin) throw std::invalid_argument("--n-max: must be >= --n-min");
  if (opt.nMax > 100000) throw std::invalid_argument("--n-max: at most 100000");
  if (opt.rotations < 1) throw std::invalid_argument("--rotations: must be >= 1");
  if (opt.gpFunctions < 2) throw std::invalid_argument("--gp-functions: must be >= 2");
  if (opt.gpDegree < 0 || opt.gpDegree > 100) throw std::invalid_argument("--gp-degree: must be in [0, 100]");
  if (opt.caps < 2) throw std::invalid_argument("--caps: must be >= 2");
  StudyAxes ax;
  ax.methods = opt.methods.empty() ? methodNames() : opt.methods;
  ax.rngs = opt.rngs.empty() ? generatorNames() : opt.rngs;
  for (const auto& m : ax.methods) withOption("--methods", [&] { return &findMethod(m); });
  for (const auto& g : ax.rngs) withOption("--rngs", [&] { return &findGenerator(g); });
  for (const auto& d : opt.domains.empty() ? std::vector<std::string>{"sphere", "hemisphere"} : opt.domains)
    ax.domains.push_back(withOption("--domains", [&] { return parseDomain(d); }));
  for (const auto& f : opt.functions.empty() ? defaultFunctions() : opt.functions)
    ax.fns.push_back(withOption("--functions", [&] { return parseFunction(f); }));
  return ax;
}

// Random integrands shared by every point set (common random numbers): rotated axes, caps, and
// their exact integrals per measure.
struct Integrands {
  std::vector<std::vector<FunctionSpec>> rotated;              // [f][r]
  std::vector<RandomCap> caps;
  std::map<Measure, std::vector<std::vector<double>>> exact;  // [mu][f][r]
  std::map<Measure, std::vector<double>> capExact;
};

Integrands sharedIntegrands(const StudyOptions& opt, const std::vector<FunctionSpec>& fns) {
  Integrands in;
  std::mt19937_64 rng(opt.seed * 0x9e3779b97f4a7c15ULL + 17);
  in.rotated.resize(fns.size());
  for (size_t f = 0; f < fns.size(); ++f)
    for (int r = 0; r < opt.rotations; ++r) {
      FunctionSpec s = fns[f];
      s.axis = randomAxis(rng);
      in.rotated[f].push_back(s);
    }
  // A pool of caps 16 times the per-rule count; each point set draws its own caps from it (and
  // turns them by a random azimuth), so the identity's Monte Carlo noise is nearly independent
  // across sets while the exact cap measures are computed once.
  in.caps = randomCaps(16 * opt.caps, opt.seed + 1000);
  for (Measure mu : {Measure::Sphere, Measure::Hemisphere, Measure::Cosine}) {
    auto& e = in.exact[mu];
    e.assign(fns.size(), std::vector<double>(size_t(opt.rotations)));
    tbb::parallel_for(size_t(0), fns.size() * size_t(opt.rotations), [&](size_t k) {
      const size_t f = k / size_t(opt.rotations), r = k % size_t(opt.rotations);
      e[f][r] = exactIntegral(in.rotated[f][r], mu);
    });
    in.capExact[mu] = capMeasures(in.caps, mu);
  }
  return in;
}

// The distinct weight vectors (equal weights serve several measures; pdf weights of a method that
// samples the measure are equal weights too): estimates and cap sums are formed once each.
struct DistinctWeights {
  std::vector<std::vector<double>> vectors;
  std::vector<size_t> of;  // condition -> its vector
};

DistinctWeights distinctWeights(const std::vector<std::vector<double>>& ws) {
  DistinctWeights dw;
  std::vector<size_t> distinct;
  dw.of.resize(ws.size());
  for (size_t q = 0; q < ws.size(); ++q) {
    size_t v = 0;
    while (v < distinct.size() && ws[distinct[v]] != ws[q]) ++v;
    if (v == distinct.size()) distinct.push_back(q);
    dw.of[q] = v;
  }
  for (size_t q : distinct) dw.vectors.push_back(ws[q]);
  return dw;
}

// Estimates sum_i w_i f(x_i) per distinct vector: est[v][f][r] (each sum in point order).
std::vector<std::vector<std::vector<double>>> estimates(const std::vector<Vec3>& pts, const DistinctWeights& dw,
                                                        const Integrands& in, int rotations) {
  const auto& dws = dw.vectors;
  const size_t nf = in.rotated.size();
  std::vector<std::vector<std::vector<double>>> est(
      dws.size(), std::vector<std::vector<double>>(nf, std::vector<double>(size_t(rotations))));
  std::vector<double> v(pts.size());
  for (size_t f = 0; f < nf; ++f)
    for (size_t r = 0; r < in.rotated[f].size(); ++r) {
      for (size_t i = 0; i < pts.size(); ++i) v[i] = evaluate(in.rotated[f][r], pts[i]);
      // The distinct vectors' running sums side by side (each in point order): independent
      // additions instead of one sum waiting on the previous addition.
      for (size_t v0 = 0; v0 < dws.size(); v0 += 3) {
        const size_t m = std::min<size_t>(3, dws.size() - v0);
        const double* w[3] = {dws[v0].data(), dws[v0 + (m > 1)].data(), dws[v0 + (m > 2 ? 2 : 0)].data()};
        double e[3] = {};
        for (size_t i = 0; i < pts.size(); ++i)
          for (size_t l = 0; l < 3; ++l) e[l] += w[l][i] * v[i];
        for (size_t l = 0; l < m; ++l) est[v0 + l][f][r] = e[l];
      }
    }
  return est;
}

// The shared caps turned by a random azimuth per set: every measure here is invariant under
// rotations about z, so the exact cap measures stay valid while the sets see different caps.
struct SetCaps {
  std::vector<RandomCap> caps;
  std::vector<size_t> index;  // into the shared pool
};

SetCaps setCaps(const StudyOptions& opt, const std::vector<RandomCap>& pool, size_t ji) {
  SetCaps sc;
  std::mt19937_64 crng(opt.seed * 7919 + ji);
  const double phi = std::uniform_real_distribution<double>(0, 2 * kPi)(crng);
  std::uniform_int_distribution<size_t> pick(0, pool.size() - 1);
  const double c = std::cos(phi), sn = std::sin(phi);
  for (int k = 0; k < opt.caps; ++k) {
    const size_t idx = pick(crng);
    RandomCap cap = pool[idx];
    cap.c = {c * cap.c.x - sn * cap.c.y, sn * cap.c.x + c * cap.c.y, cap.c.z};
    sc.caps.push_back(cap);
    sc.index.push_back(idx);
  }
  return sc;
}

// Everything one point set gives for all its conditions (measure, weights).
struct SetMeasurements {
  std::vector<Vec3> pts;
  std::vector<Condition> conds;
  std::vector<std::vector<double>> ws;
  disc::KernelPairSums sums;
  std::vector<std::vector<double>> herr;  // per condition, for the GP experiment
  DistinctWeights dw;
  std::vector<std::vector<std::vector<double>>> est;
  SetCaps caps;
  std::vector<std::vector<double>> capSums;
};

StudyRow studyRow(const StudyOptions& opt, const Job& job, size_t ji, size_t q, const SetMeasurements& m,
                  const Integrands& in) {
  const Condition& cond = m.conds[q];
  StudyRow row;
  row.method = job.method;
  row.rng = job.rng;
  row.domain = std::string(toString(job.domain));
  row.n = job.n;
  row.measure = std::string(disc::toString(cond.mu));
  row.weights = cond.pdf ? "pdf" : "equal";
  row.dSphere = std::sqrt(m.sums.cuiFreeden[0]) / (2 * std::sqrt(kPi));  // conds[0] is (sphere, equal)
  const auto wc = disc::worstCaseFromTerms(
      disc::kernelTerms(m.pts, m.ws[q], cond.mu, disc::BaseKernel::CuiFreeden, m.sums.cuiFreeden[q]));
  row.wce = wc.wce;
  row.d = wc.D;
  row.dCap = std::sqrt(disc::capDiscrepancy2FromTerms(
      disc::kernelTerms(m.pts, m.ws[q], cond.mu, disc::BaseKernel::Distance, m.sums.distance[q])));
  // Fresh GP functions per rule, so the identity's Monte Carlo noise averages out over the study.
  const GpResult gp = gpExperiment(m.herr[q], opt.gpDegree, opt.gpFunctions,
                                   opt.seed * 1000003 + 2000 + 16 * uint64_t(ji) + uint64_t(q));
  row.gpWce = std::sqrt(gp.wce2);
  row.gpRms = std::sqrt(gp.mse);
  double s2 = 0;
  for (size_t k = 0; k < m.caps.caps.size(); ++k) {
    const double e = m.capSums[m.dw.of[q]][k] - in.capExact.at(cond.mu)[m.caps.index[k]];
    s2 += e * e;
  }
  row.capRms = std::sqrt(s2 / double(m.caps.caps.size()));
  for (size_t f = 0; f < in.rotated.size(); ++f) {
    double se = 0;
    for (int r = 0; r < opt.rotations; ++r) {
      const double e = m.est[m.dw.of[q]][f][size_t(r)] - in.exact.at(cond.mu)[f][size_t(r)];
      se += e * e;
    }
    row.errors.push_back(std::sqrt(se / opt.rotations));
  }
  return row;
}

// One point set's rows, or "" rows and the reason in `skip` when the size is not a full set.
std::vector<StudyRow> studyJob(const StudyOptions& opt, const Job& job, size_t ji, const Integrands& in,
                               std::string& skip) {
  const Method& method = findMethod(job.method);
  if (!method.fullSet(job.domain, job.n)) {
    skip = job.method + "/" + std::string(toString(job.domain)) + "/" + std::to_string(job.n) + ": not a full set (" +
           method.validSizes(job.domain) + ")";
    return {};
  }
  SetMeasurements m;
  m.pts = generatePoints(job.method, job.rng, job.n, opt.seed, job.domain);
  m.conds = conditionsFor(job.domain);
  std::vector<Measure> mus;
  for (const Condition& c : m.conds) {
    m.ws.push_back(c.pdf ? disc::pdfWeights(m.pts, c.mu, method, job.domain) : disc::equalWeights(m.pts.size()));
    mus.push_back(c.mu);
  }
  m.sums = disc::pairSumsBothKernels(m.pts, m.ws,
                                     opt.separatePairPasses ? disc::PairPasses::Separate : disc::PairPasses::Fused);
  m.herr = harmonicErrors(m.pts, m.ws, mus, opt.gpDegree);
  m.dw = distinctWeights(m.ws);
  m.est = estimates(m.pts, m.dw, in, opt.rotations);
  m.caps = setCaps(opt, in.caps, ji);
  m.capSums = capWeightSums(m.pts, m.dw.vectors, m.caps.caps);
  std::vector<StudyRow> rows;
  for (size_t q = 0; q < m.conds.size(); ++q) rows.push_back(studyRow(opt, job, ji, q, m, in));
  return rows;
}

}  // namespace

StudyResult runStudy(const StudyOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  StudyResult res;
  const StudyAxes ax = studyAxes(opt);
  for (const FunctionSpec& f : ax.fns) res.functions.push_back(columnName(f));
  const Integrands in = sharedIntegrands(opt, ax.fns);
  std::vector<Job> jobs;
  for (Domain d : ax.domains)
    for (const auto& m : ax.methods)
      for (const auto& g : ax.rngs)
        for (long long n = opt.nMin; n <= opt.nMax; n *= 2) jobs.push_back({m, g, d, int(n)});
  std::vector<std::vector<StudyRow>> out(jobs.size());
  std::vector<std::string> skip(jobs.size());
  // Largest sets first, so the short ones fill the gaps at the end.
  std::vector<size_t> order(jobs.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return jobs[a].n > jobs[b].n; });
  tbb::parallel_for(size_t(0), order.size(), size_t(1), [&](size_t oi) {
    const size_t ji = order[oi];
    out[ji] = studyJob(opt, jobs[ji], ji, in, skip[ji]);
  });
  for (size_t j = 0; j < jobs.size(); ++j) {
    for (auto& r : out[j]) res.rows.push_back(std::move(r));
    if (!skip[j].empty()) res.skipped.push_back(skip[j] + " [" + jobs[j].rng + "]");
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

std::string studyCsv(const StudyResult& r) {
  std::ostringstream o;
  o << "method,rng,domain,N,measure,weights,D_sphere,D,wce,D_cap,gp_wce,gp_rms,cap_rms";
  for (const auto& f : r.functions) o << ",err_" << f;
  o << '\n';
  for (const StudyRow& row : r.rows) {
    o << row.method << ',' << row.rng << ',' << row.domain << ',' << row.n << ',' << row.measure << ',' << row.weights
      << ',' << fmt(row.dSphere) << ',' << fmt(row.d) << ',' << fmt(row.wce) << ',' << fmt(row.dCap) << ','
      << fmt(row.gpWce) << ',' << fmt(row.gpRms) << ',' << fmt(row.capRms);
    for (double e : row.errors) o << ',' << fmt(e);
    o << '\n';
  }
  return o.str();
}

}  // namespace sph::quad
