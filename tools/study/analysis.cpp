#include "tools/study/analysis.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

namespace sph::conv {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string g(double v, int prec = 3) {
  if (!std::isfinite(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", prec, v);
  return buf;
}

std::string fmtSeconds(double s) {
  if (!std::isfinite(s)) return "–";
  char buf[64];
  if (s < 1.0)
    std::snprintf(buf, sizeof buf, "%.3g s", s);
  else
    std::snprintf(buf, sizeof buf, "%.2f s", s);
  return buf;
}

std::string seriesId(const RunRow& r) {
  const RunKey& k = r.key;
  std::ostringstream os;
  os << k.sceneHash << '|' << k.sampler << '|' << k.rng << '|' << k.width << 'x' << k.height << '|' << k.maxDepth
     << '|' << k.integrator << '|' << k.effects << '|' << k.reference << '|' << k.code;
  return os.str();
}

// Built by append: GCC 12 warns (-Wrestrict, a false positive) on "literal" + std::string&& once
// this is inlined into the table writer.
std::string timeCell(const TimeToRmse& t) {
  std::string s;
  switch (t.kind) {
    case TimeToRmse::Kind::Interpolated:
      return s.append(fmtSeconds(t.seconds)).append(" (").append(g(t.spp, 3)).append(" spp)");
    case TimeToRmse::Kind::Extrapolated:
      return s.append("~").append(fmtSeconds(t.seconds)).append(" (").append(g(t.spp, 3)).append(" spp, extrap.)");
    case TimeToRmse::Kind::AtFirstPoint:
      return s.append("≤ ").append(fmtSeconds(t.seconds));
    case TimeToRmse::Kind::NotReached:
      return s.append("not reached (best ").append(g(t.bestRmse)).append(")");
  }
  return "";
}

const Series* findSeries(const std::vector<const Series*>& ss, const std::string& sampler, const std::string& rng) {
  for (const Series* s : ss)
    if (s->sampler == sampler && s->rng == rng) return s;
  return nullptr;
}

}  // namespace

PowerFit fitLogLog(const std::vector<double>& x, const std::vector<double>& y) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (!(x[i] > 0) || !(y[i] > 0) || !std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
    ++n;
  }
  if (n < 2) return {kNaN, kNaN, n};
  const double den = n * sxx - sx * sx;
  if (den == 0) return {kNaN, kNaN, n};
  const double b = (n * sxy - sx * sy) / den;
  return {b, (sy - b * sx) / n, n};
}

std::vector<Series> aggregate(const std::vector<RunRow>& rows, int minSlopeSpp, CostKind cost) {
  std::map<std::string, size_t> sceneOrder;
  for (const RunRow& r : rows) sceneOrder.emplace(r.key.sceneHash, sceneOrder.size());
  std::map<std::string, std::map<int, std::vector<const RunRow*>>> groups;
  for (const RunRow& r : rows) groups[seriesId(r)][r.key.spp].push_back(&r);

  std::vector<Series> out;
  for (const auto& [id, bySpp] : groups) {
    const RunRow& first = *bySpp.begin()->second.front();
    Series s;
    s.scene = first.scene;
    s.sceneHash = first.key.sceneHash;
    s.sampler = first.key.sampler;
    s.rng = first.key.rng;
    s.integrator = first.key.integrator;
    s.effects = first.key.effects;
    s.reference = first.key.reference;
    s.width = first.key.width;
    s.height = first.key.height;
    s.maxDepth = first.key.maxDepth;
    for (const auto& [spp, runs] : bySpp) {
      ConfigPoint p;
      p.spp = spp;
      p.seeds = int(runs.size());
      p.rmseMin = std::numeric_limits<double>::infinity();
      p.rmseMax = 0;
      for (const RunRow* r : runs) {
        p.mse += r->mse;
        p.relMse += r->relMse;
        p.wallSeconds += r->seconds;
        p.cpuSeconds += r->cpuSeconds;
        p.pathsPerSec += r->pathsPerSec;
        p.dn += r->dn;
        p.nonFinite += r->nonFinite;
        p.rmseMin = std::min(p.rmseMin, r->rmse);
        p.rmseMax = std::max(p.rmseMax, r->rmse);
      }
      const double n = double(runs.size());
      p.mse /= n, p.relMse /= n, p.wallSeconds /= n, p.cpuSeconds /= n, p.pathsPerSec /= n, p.dn /= n;
      p.seconds = cost == CostKind::Cpu ? p.cpuSeconds : p.wallSeconds;
      p.rmse = std::sqrt(p.mse);
      p.efficiency = (p.mse > 0 && p.seconds > 0) ? 1.0 / (p.mse * p.seconds) : kNaN;
      p.dnN = runs.front()->dnN;
      p.dnDomain = runs.front()->dnDomain;
      s.points.push_back(p);
    }
    std::vector<double> xs, ys;
    for (const ConfigPoint& p : s.points)
      if (p.spp >= minSlopeSpp) xs.push_back(p.spp), ys.push_back(p.rmse);
    const PowerFit f = fitLogLog(xs, ys);
    s.slope = f.slope;
    s.slopePoints = f.n;
    out.push_back(std::move(s));
  }
  std::stable_sort(out.begin(), out.end(), [&](const Series& a, const Series& b) {
    return std::tuple(sceneOrder[a.sceneHash], a.sampler, a.rng) < std::tuple(sceneOrder[b.sceneHash], b.sampler, b.rng);
  });
  return out;
}

TimeToRmse timeToReach(const Series& s, double target, double maxExtrapolation) {
  TimeToRmse r;
  r.bestRmse = std::numeric_limits<double>::infinity();
  for (const ConfigPoint& p : s.points) r.bestRmse = std::min(r.bestRmse, p.rmse);
  if (s.points.empty() || !(target > 0)) return r;
  if (s.points.front().rmse <= target) {
    r.kind = TimeToRmse::Kind::AtFirstPoint;
    r.seconds = s.points.front().seconds;
    r.spp = s.points.front().spp;
    return r;
  }
  for (size_t i = 1; i < s.points.size(); ++i) {
    const ConfigPoint& a = s.points[i - 1];
    const ConfigPoint& b = s.points[i];
    if (b.rmse > target) continue;
    // Power law between the two points: log t and log spp are linear in log RMSE.
    const double la = std::log(a.rmse), lb = std::log(b.rmse);
    const double f = (lb == la) ? 1.0 : (std::log(target) - la) / (lb - la);
    r.kind = TimeToRmse::Kind::Interpolated;
    r.seconds = std::exp(std::log(a.seconds) + f * (std::log(b.seconds) - std::log(a.seconds)));
    r.spp = std::exp(std::log(double(a.spp)) + f * (std::log(double(b.spp)) - std::log(double(a.spp))));
    return r;
  }
  // Just beyond the last point: continue the last segment's power law if it is decreasing.
  if (s.points.size() >= 2 && target * maxExtrapolation >= s.points.back().rmse) {
    const ConfigPoint& a = s.points[s.points.size() - 2];
    const ConfigPoint& b = s.points.back();
    const double la = std::log(a.rmse), lb = std::log(b.rmse);
    if (lb < la) {
      const double f = (std::log(target) - la) / (lb - la);
      r.kind = TimeToRmse::Kind::Extrapolated;
      r.seconds = std::exp(std::log(a.seconds) + f * (std::log(b.seconds) - std::log(a.seconds)));
      r.spp = std::exp(std::log(double(a.spp)) + f * (std::log(double(b.spp)) - std::log(double(a.spp))));
    }
  }
  return r;
}

std::vector<double> defaultTargets(const std::vector<Series>& sceneSeries, const ReportContext& ctx) {
  std::vector<const Series*> ptrs;
  ptrs.reserve(sceneSeries.size());
  for (const Series& s : sceneSeries) ptrs.push_back(&s);
  const Series* base = findSeries(ptrs, ctx.baselineSampler, ctx.baselineRng);
  if (!base && !ptrs.empty()) base = ptrs.front();
  std::vector<double> t;
  if (!base || base->points.empty()) return t;
  const ConfigPoint& last = base->points.back();
  for (const ConfigPoint& p : base->points)
    if (p.spp * 16 == last.spp) t.push_back(p.rmse);
  t.push_back(last.rmse);
  return t;
}

namespace {

// "How the numbers are made": what each column of the report means.
void writeMethods(std::ostream& md, const ReportContext& ctx) {
  md << "## How the numbers are made\n\n"
     << "- **RMSE**: root mean square over all pixels and the three linear-RGB channels of (run − reference); "
        "per configuration it is sqrt(mean MSE over seeds), i.e. the RMS error of one run.\n"
     << "- **rel. MSE**: mean((x − ref)² / (ref² + ε)) with ε = " << kRelMseEpsilon
     << ", mean over seeds.\n"
     << "- **slope**: least-squares slope of log RMSE against log spp (−0.5 is plain Monte Carlo). The "
        "reference's own noise is part of every RMSE (noise floor given per scene), so slopes flatten once "
        "RMSE approaches it.\n"
     << (ctx.cost == CostKind::Cpu
             ? "- **cost s**: CPU seconds of one run (user + system time of all render threads, the process CPU clock around "
               "the render call). CPU time rather than wall time because other processes share the machine and "
               "stretch wall time unevenly; the wall time is listed too.\n"
             : "- **cost s**: wall seconds of one run as the renderer reports them.\n")
     << "- **1/(MSE·s)**: efficiency with that cost, higher is better.\n"
     << "- **time to RMSE T**: seconds one run needs to reach RMSE T, interpolated log-log between the two "
        "measured spp levels around T (and the spp that takes); \"≤\" means the cheapest run already reaches "
        "it; \"~ … extrap.\" continues the last two points' power law for a target at most 1.25× below the "
        "last measured RMSE. Targets: the baseline's (" << ctx.baselineSampler << " × " << ctx.baselineRng
     << ") RMSE at 1/16 of the largest spp and at the largest spp. × = baseline time / this time (> 1 is faster).\n"
     << "- **D(N′)**: the Cui–Freeden discrepancy of the sampler's N′-point direction set "
        "(generatePoints with the run's generator and seed, stream 0) on the scene's integration domain; N′ "
        "is the smallest full-set size of the method that is ≥ spp (N′ = spp when spp is a full set). The "
        "renderer's per-pixel sets are other streams of the same construction.\n"
     << "- **bias**: per seed the image-mean luminance difference to the reference; the mean over seeds "
        "divided by its standard error (seeds, plus the reference's variance when known) is a Student t, "
        "reported as the normal-equivalent σ of its two-sided p-value. **Flag** when σ > " << g(ctx.flagSigma)
     << " (p < 6.3e-5). \"σ max\" is the largest over the spp levels. Per pixel, the fraction of |t| > 4 is "
        "listed in the bias section next to its expectation without bias.\n\n";

}

// One scene's part of the report: its series ranked by RMSE at the largest spp, the baseline and
// the RMSE targets with the baseline's time to each.
struct SceneReport {
  const SceneInfo& info;
  std::vector<Series> series;
  std::vector<const Series*> ranked;
  const Series* base = nullptr;
  std::vector<double> targets;
  std::vector<TimeToRmse> baseTimes;
  std::vector<int> spps;  // every spp of the scene's series, ascending
};

bool reached(const TimeToRmse& t) {
  return t.kind == TimeToRmse::Kind::Interpolated || t.kind == TimeToRmse::Kind::Extrapolated;
}

void writeSceneHeader(std::ostream& md, const SceneReport& r, const ReportContext& ctx, size_t si) {
  const SceneInfo& sc = r.info;
  const Series& any = r.series.front();
  md << "- scene hash `" << sc.sceneHash << "`, " << any.width << "×" << any.height << " px, max depth "
     << any.maxDepth << ", integrator `" << any.integrator << "`, effects `" << any.effects << "`";
  if (!sc.effectsSummary.empty()) md << " (" << sc.effectsSummary << ")";
  md << "\n";
  if (!any.points.empty()) md << "- D(N′) domain: " << any.points.front().dnDomain << "\n";
  md << "- reference: " << sc.referenceDescription << "\n";
  if (sc.referenceNoiseRmse >= 0)
    md << "- reference noise floor (RMS standard error of its pixels): " << g(sc.referenceNoiseRmse) << "\n";
  md << "- RMSE targets: ";
  for (size_t i = 0; i < r.targets.size(); ++i) md << (i ? ", " : "") << "T" << i + 1 << " = " << g(r.targets[i]);
  md << "\n\n";
  if (si < ctx.plots.size() && !ctx.plots[si].empty()) md << "![" << sc.scene << "](" << ctx.plots[si] << ")\n\n";
}

// Headline: who wins at which cost.
void writeHeadline(std::ostream& md, const SceneReport& r, const ReportContext& ctx) {
  const Series* base = r.base;
  const Series* bestRmse = r.ranked.front();
  const Series* bestEff = nullptr;
  for (const Series* s : r.ranked)
    if (!bestEff || s->points.back().efficiency > bestEff->points.back().efficiency) bestEff = s;
  md << "- lowest RMSE at " << bestRmse->points.back().spp << " spp: **" << bestRmse->label() << "** ("
     << g(bestRmse->points.back().rmse, 4);
  if (base) md << " vs " << g(base->points.back().rmse, 4) << " for the baseline";
  md << ")\n- highest efficiency 1/(MSE·s) at that spp: **" << bestEff->label() << "** ("
     << g(bestEff->points.back().efficiency, 3);
  if (base) md << " vs " << g(base->points.back().efficiency, 3) << " for the baseline";
  md << ")\n";
  for (size_t i = 0; i < r.targets.size(); ++i) {
    const Series* fastest = nullptr;
    double best = std::numeric_limits<double>::infinity();
    for (const Series* s : r.ranked) {
      const TimeToRmse t = timeToReach(*s, r.targets[i]);
      if (reached(t) && t.seconds < best) best = t.seconds, fastest = s;
    }
    if (!fastest) continue;
    md << "- fastest to T" << i + 1 << " = " << g(r.targets[i]) << ": **" << fastest->label() << "** ("
       << fmtSeconds(best);
    if (reached(r.baseTimes[i]))
      md << " vs " << fmtSeconds(r.baseTimes[i].seconds) << " for the baseline, "
         << g(r.baseTimes[i].seconds / best, 3) << "× faster";
    md << ")\n";
  }
  size_t nFlag = 0;
  for (const Series* s : r.ranked)
    for (const ConfigPoint& q : s->points)
      if (q.bias && q.bias->flagged) ++nFlag;
  md << "- configurations flagged as biased (> " << g(ctx.flagSigma) << "σ): " << nFlag << "\n\n";
}

// The main table: one row per configuration at its largest spp.
void writeSceneTable(std::ostream& md, const SceneReport& r) {
  md << "| sampler | rng | slope | spp | RMSE | rel. MSE | cost s | wall s | paths/s (wall) | 1/(MSE·s) | D(N′) (N′)";
  for (size_t i = 0; i < r.targets.size(); ++i) md << " | time to T" << i + 1 << " | ×";
  md << " | bias σ max (spp) | 4σ flag |\n|---|---|---|---|---|---|---|---|---|---|---";
  for (size_t i = 0; i < r.targets.size(); ++i) md << "|---|---";
  md << "|---|---|\n";
  for (const Series* s : r.ranked) {
    const ConfigPoint& p = s->points.back();
    md << "| " << s->sampler << " | " << s->rng << " | " << g(s->slope, 3) << " | " << p.spp << " | " << g(p.rmse, 4)
       << " | " << g(p.relMse, 3) << " | " << fmtSeconds(p.seconds) << " | " << fmtSeconds(p.wallSeconds) << " | "
       << g(p.pathsPerSec, 3) << " | "
       << g(p.efficiency, 3) << " | " << g(p.dn, 3) << " (" << p.dnN << ")";
    for (size_t i = 0; i < r.targets.size(); ++i) {
      const TimeToRmse t = timeToReach(*s, r.targets[i]);
      md << " | " << timeCell(t) << " | ";
      if (t.kind != TimeToRmse::Kind::NotReached && r.baseTimes[i].kind != TimeToRmse::Kind::NotReached &&
          t.seconds > 0)
        md << g(r.baseTimes[i].seconds / t.seconds, 3);
      else
        md << "–";
    }
    double worst = -1;
    int worstSpp = 0;
    bool flagged = false;
    for (const ConfigPoint& q : s->points)
      if (q.bias) {
        if (q.bias->sigma > worst) worst = q.bias->sigma, worstSpp = q.spp;
        flagged = flagged || q.bias->flagged;
      }
    md << " | " << (worst >= 0 ? g(worst, 3) + " (" + std::to_string(worstSpp) + ")" : "–") << " | "
       << (worst < 0 ? "n/a" : (flagged ? "**BIASED?**" : "no")) << " |\n";
  }
  md << "\n";
}

void writeRmsePerSpp(std::ostream& md, const SceneReport& r) {
  md << "<details><summary>RMSE at every spp (" << r.info.scene << ")</summary>\n\n| sampler × rng";
  for (int n : r.spps) md << " | " << n;
  md << " |\n|---";
  for (size_t i = 0; i < r.spps.size(); ++i) md << "|---";
  md << "|\n";
  for (const Series* s : r.ranked) {
    md << "| " << s->label();
    for (int n : r.spps) {
      auto it = std::find_if(s->points.begin(), s->points.end(), [&](const ConfigPoint& p) { return p.spp == n; });
      md << " | " << (it == s->points.end() ? "" : g(it->rmse, 3));
    }
    md << " |\n";
  }
  md << "\n</details>\n\n";
}

// Heavy tails: a seed whose RMSE is far above what the other configurations at that spp reach
// is a firefly (a rare sample with a huge weight f/pdf), typical of maps whose pdf gets small.
void writeOutliers(std::ostream& md, const SceneReport& r) {
  std::ostringstream out;
  size_t n = 0;
  for (int spp : r.spps) {
    std::vector<double> all;
    for (const Series* s : r.ranked)
      for (const ConfigPoint& p : s->points)
        if (p.spp == spp) all.push_back(p.rmse);
    if (all.size() < 3) continue;
    std::nth_element(all.begin(), all.begin() + all.size() / 2, all.end());
    const double med = all[all.size() / 2];
    for (const Series* s : r.ranked)
      for (const ConfigPoint& p : s->points)
        if (p.spp == spp && p.rmseMax > 2.0 * med) {
          out << "| " << s->label() << " | " << spp << " | " << g(p.rmseMax, 3) << " | " << g(p.rmseMin, 3) << " | "
              << g(med, 3) << " |\n";
          ++n;
        }
  }
  md << "Outlier runs (a seed with RMSE > 2× the median RMSE of all configurations at that spp: fireflies): "
     << n << (n ? "\n\n| sampler × rng | spp | worst seed RMSE | best seed RMSE | median at spp |\n|---|---|---|---|---|\n" +
                      out.str()
                : std::string("\n"))
     << "\n";
}

// Bias details: every flagged configuration, and the per-pixel diagnostic at the largest spp.
void writeBiasDetails(std::ostream& md, const SceneReport& r) {
  md << "<details><summary>Bias test details (" << r.info.scene << ")</summary>\n\n"
     << "| sampler × rng | spp | seeds | mean bias | rel. bias | SE | dof | σ | pixels |t|>4 | expected |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Series* s : r.ranked)
    for (const ConfigPoint& q : s->points) {
      if (!q.bias) continue;
      if (!(q.bias->flagged || &q == &s->points.back())) continue;
      const BiasResult& b = *q.bias;
      md << "| " << s->label() << (b.flagged ? " **(flag)**" : "") << " | " << q.spp << " | " << b.runs << " | "
         << g(b.meanBias, 3) << " | " << g(b.relBias, 3) << " | " << g(b.stdError, 3) << " | " << g(b.dof, 3)
         << " | " << g(b.sigma, 3) << " | "
         << g(b.pixelsTested ? double(b.pixelsOver4) / double(b.pixelsTested) : 0.0, 3) << " | "
         << g(b.expectedFracOver4, 3) << " |\n";
    }
  md << "\n</details>\n\n";
}

SceneReport sceneReport(const SceneInfo& sc, const std::vector<Series>& series, const ReportContext& ctx) {
  SceneReport r{sc, {}, {}, nullptr, {}, {}, {}};
  for (const Series& s : series)
    if (s.sceneHash == sc.sceneHash) r.series.push_back(s);
  if (r.series.empty()) return r;
  r.targets = ctx.targets.empty() ? defaultTargets(r.series, ctx) : ctx.targets;
  for (const Series& s : r.series) r.ranked.push_back(&s);
  r.base = findSeries(r.ranked, ctx.baselineSampler, ctx.baselineRng);
  for (double t : r.targets) r.baseTimes.push_back(r.base ? timeToReach(*r.base, t) : TimeToRmse{});
  // Rank by RMSE at the largest spp common to the scene.
  std::sort(r.ranked.begin(), r.ranked.end(), [](const Series* a, const Series* b) {
    return a->points.back().rmse < b->points.back().rmse;
  });
  for (const Series& s : r.series)
    for (const ConfigPoint& p : s.points)
      if (std::find(r.spps.begin(), r.spps.end(), p.spp) == r.spps.end()) r.spps.push_back(p.spp);
  std::sort(r.spps.begin(), r.spps.end());
  return r;
}

}  // namespace

std::string markdownReport(const std::vector<Series>& series, const ReportContext& ctx) {
  std::ostringstream md;
  md << "# " << ctx.title << "\n\n";
  if (!ctx.command.empty()) md << "Command:\n\n```sh\n" << ctx.command << "\n```\n\n";
  for (const std::string& n : ctx.notes) md << "- " << n << "\n";
  if (!ctx.notes.empty()) md << "\n";
  writeMethods(md, ctx);
  for (size_t si = 0; si < ctx.scenes.size(); ++si) {
    const SceneReport r = sceneReport(ctx.scenes[si], series, ctx);
    md << "## Scene `" << r.info.scene << "`\n\n";
    if (r.series.empty()) {
      md << "No finished runs.\n\n";
      continue;
    }
    writeSceneHeader(md, r, ctx, si);
    writeHeadline(md, r, ctx);
    writeSceneTable(md, r);
    writeRmsePerSpp(md, r);
    writeOutliers(md, r);
    writeBiasDetails(md, r);
  }
  return md.str();
}

std::string summaryCsv(const std::vector<Series>& series, CostKind cost) {
  std::ostringstream os;
  os << "scene,scene_hash,sampler,rng,spp,seeds,rmse,rmse_min,rmse_max,rel_mse,seconds,paths_per_s,efficiency,dn,"
        "dn_n,dn_domain,slope,bias_sigma,bias_flag,wall_seconds,cpu_seconds,cost_kind\n";
  char buf[64];
  auto d = [&](double v) {
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return std::string(buf);
  };
  for (const Series& s : series)
    for (const ConfigPoint& p : s.points) {
      std::string scene = s.scene;
      std::replace(scene.begin(), scene.end(), ',', ';');
      os << scene << ',' << s.sceneHash << ',' << s.sampler << ',' << s.rng << ',' << p.spp << ',' << p.seeds << ','
         << d(p.rmse) << ',' << d(p.rmseMin) << ',' << d(p.rmseMax) << ',' << d(p.relMse) << ',' << d(p.seconds)
         << ',' << d(p.pathsPerSec) << ',' << d(p.efficiency) << ',' << d(p.dn) << ',' << p.dnN << ','
         << p.dnDomain << ',' << d(s.slope) << ',' << (p.bias ? d(p.bias->sigma) : "") << ','
         << (p.bias ? (p.bias->flagged ? "1" : "0") : "") << ',' << d(p.wallSeconds) << ',' << d(p.cpuSeconds)
         << ',' << (cost == CostKind::Cpu ? "cpu" : "wall") << '\n';
    }
  return os.str();
}

}  // namespace sph::conv
