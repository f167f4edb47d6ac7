// discrepancy: generalized discrepancy D(N) of point sets (points, eval, table, readings).
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <functional>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "common/cli.h"
#include "common/cli_app.h"
#include "common/files.h"
#include "common/strings.h"
#include "tools/datadir/datadir.h"
#include "mpi/discrepancy_dist.h"
#include "tools/discrepancy/readings.h"
#include "discrepancy/discrepancy.h"
#include "samplers/point_file.h"
#include "samplers/pointset.h"
#include "samplers/registry.h"

namespace fs = std::filesystem;
using namespace sph;

namespace {


// A file of the data folder, with a missing file reported against the option that defaults to it.
std::string forData(const std::string& option, const std::string& rel) {
  try {
    return dataFile(rel).string();
  } catch (const std::runtime_error& e) {
    throw UserError(option + ": " + e.what() + "; or pass the file explicitly");
  }
}


// Empty fields are kept, so "a,,b" is reported as a bad field rather than read as "a,b".
std::vector<std::string> splitComma(const std::string& s) { return sph::splitTrimmed(s, ',', sph::EmptyFields::Keep); }

// Complete or absent (common/files.h); a path that cannot be written is the user's error.
void writeOutput(const std::string& path, const std::string& text) {
  try {
    sph::writeFileAtomically(path, text);
  } catch (const std::runtime_error& e) {
    throw UserError(e.what());
  }
}

// The paper's Figure 2: (method, rng, N) -> D.
using PaperKey = std::tuple<std::string, std::string, int>;
std::map<PaperKey, double> readPaper(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw UserError("cannot open the paper's table '" + path + "' (use --paper-csv)");
  std::map<PaperKey, double> m;
  std::string line;
  int lineNo = 0;
  bool header = false;
  while (std::getline(f, line)) {
    ++lineNo;
    const std::string t = sph::trimBlanks(line);
    if (t.empty() || t[0] == '#') continue;
    if (!header) {
      if (t != "method,rng,N,D") throw UserError(path + ":" + std::to_string(lineNo) + ": expected header method,rng,N,D");
      header = true;
      continue;
    }
    const auto c = splitComma(t);
    double n = 0, d = 0;
    if (c.size() != 4 || !sph::parseDouble(c[2], n) || !sph::parseDouble(c[3], d) || n < 1 || n != std::floor(n) || !(d >= 0))
      throw UserError(path + ":" + std::to_string(lineNo) + ": expected method,rng,N,D with integer N >= 1 and D >= 0");
    m[{c[0], c[1], int(n)}] = d;
  }
  if (m.empty()) throw UserError(path + ": no data rows");
  return m;
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string padLeft(const std::string& s, size_t w) {
  return s.size() >= w ? " " + s : std::string(w - s.size(), ' ') + s;
}

struct Cell {
  std::string method, rng;
  int n;
  double d;
  double paper;  // < 0 if absent
};

std::vector<int> sizes(int nMin, int nMax) {
  std::vector<int> ns;
  for (long long n = nMin; n <= nMax; n *= 2) ns.push_back(int(n));
  return ns;
}

// For the methods whose column the library does not reproduce (ours/paper far from 1), the line
// that says which reading of the paper does, with that reading's D / paper range over the same
// cells (tools/discrepancy/findings.md has the argument).
std::map<std::string, std::string> readingNotes(const std::vector<Cell>& cells, uint64_t seed,
                                                const DiscrepancyOptions& opt) {
  std::map<std::string, std::string> notes;
  std::map<std::string, std::pair<double, double>> range;  // method -> min, max of reading / paper
  for (const Cell& c : cells) {
    const auto rr = readings::reproducingReading(c.method);
    if (!rr || c.paper <= 0) continue;
    const double ratio = discrepancy(rr->reading->make(c.rng, c.n, seed), opt) / c.paper;
    auto [it, fresh] = range.try_emplace(c.method, ratio, ratio);
    if (!fresh) it->second = {std::min(it->second.first, ratio), std::max(it->second.second, ratio)};
  }
  for (const auto& [m, r] : range) {
    const auto rr = readings::reproducingReading(m);
    notes[m] = "the paper's column is the reading '" + rr->reading->id + "' (" + rr->what +
               "): its D / paper is " + fmt("%.3f", r.first) + " ... " + fmt("%.3f", r.second) +
               " over these cells; " + rr->why + " (tools/discrepancy/findings.md)";
  }
  return notes;
}

// One block per method: rows N, columns generators (the paper's Figure-2 layout).
std::string layout(const std::vector<Cell>& cells, const std::vector<std::string>& methods,
                   const std::vector<std::string>& rngs, const std::vector<int>& ns, bool compare, bool markdown,
                   const std::map<std::string, std::string>& notes = {}) {
  std::ostringstream o;
  auto find = [&](const std::string& m, const std::string& r, int n) -> const Cell* {
    for (const Cell& c : cells)
      if (c.method == m && c.rng == r && c.n == n) return &c;
    return nullptr;
  };
  for (const std::string& m : methods) {
    if (markdown) {
      o << "\n#### " << m << "\n\n| N |";
      for (const auto& r : rngs) o << ' ' << r << (compare ? " (ours / paper / ratio)" : "") << " |";
      o << "\n|---|";
      for (size_t k = 0; k < rngs.size(); ++k) o << "---|";
      o << '\n';
    } else {
      o << "\n" << m << (compare ? "  (ours  paper  ours/paper)" : "") << "\n" << padLeft("N", 8);
      for (const auto& r : rngs) o << padLeft(r, compare ? 30 : 12);
      o << '\n';
    }
    for (int n : ns) {
      o << (markdown ? "| " + std::to_string(n) + " |" : padLeft(std::to_string(n), 8));
      for (const auto& r : rngs) {
        const Cell* c = find(m, r, n);
        std::string s = c ? fmt("%.6f", c->d) : "-";
        if (compare && c)
          s += c->paper >= 0 ? (markdown ? " / " : "  ") + fmt("%.6f", c->paper) + (markdown ? " / " : " ") +
                                   fmt("%6.3f", c->d / c->paper)
                             : " (no paper value)";
        if (markdown)
          o << ' ' << s << " |";
        else
          o << padLeft(s, compare ? 30 : 12);
      }
      o << '\n';
    }
    if (const auto it = notes.find(m); compare && it != notes.end())
      o << (markdown ? "\n" : "  ") << (markdown ? "Note: " : "note: ") << it->second << '\n';
  }
  return o.str();
}

std::string csvOf(const std::vector<Cell>& cells) {
  std::ostringstream o;
  o << "method,rng,N,D,paper_D\n";
  for (const Cell& c : cells)
    o << c.method << ',' << c.rng << ',' << c.n << ',' << fmt("%.17g", c.d) << ','
      << (c.paper >= 0 ? fmt("%.6f", c.paper) : "") << '\n';
  return o.str();
}

// Progress of a long pair sum on stderr (rank 0): a live line on a terminal, else a line per 10 %,
// with the elapsed time and an estimate of the rest. Sets below 20000 points (under a second) stay
// quiet.
std::function<void(double)> pairProgress(size_t n) {
  if (n < 20000 || !sph::mpi::isRoot()) return {};
  const bool tty = ::isatty(2);
  const auto t0 = std::chrono::steady_clock::now();
  std::fprintf(stderr, "discrepancy: %zu points, %.3g pairs\n", n, double(n) * double(n - 1) / 2);
  auto next = std::make_shared<int>(10);
  return [=](double f) {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int pct = int(100 * f);
    if (!tty && pct < *next && f < 1) return;
    *next = pct / 10 * 10 + 10;
    std::fprintf(stderr, "%sdiscrepancy: %3d%% of the pair sum, %.1f s elapsed, about %.1f s left%s", tty ? "\r" : "", pct,
                 el, f > 0 ? el * (1 - f) / f : 0.0, tty && f < 1 ? "" : "\n");
    std::fflush(stderr);
  };
}

// The table's inputs (the paper's CSV, the plot script, the findings the report quotes) against
// its outputs (--csv, --report, --plot with the SVG and the data file written beside it): no output
// may be an input or another output (common/files.h).
void checkTableFiles(const std::string& paperCsv, const std::string& plotScript, const std::string& csvOut,
                     const std::string& plotOut, const std::string& reportOut) {
  std::vector<PathParam> inputs{{"--paper-csv", paperCsv}, {"--plot-script", plotScript}};
  if (!reportOut.empty()) inputs.push_back({"--report (its findings)", forData("--report", "tools/discrepancy/findings.md")});
  std::vector<PathParam> outputs{{"--csv", csvOut}, {"--report", reportOut}, {"--plot", plotOut}};
  if (!plotOut.empty()) {
    outputs.push_back({"--plot (its SVG)", fs::path(plotOut).replace_extension(".svg").string()});
    outputs.push_back({"--plot (its data file)", plotOut + ".data.csv"});
  }
  try {
    checkNoAliasing(inputs, outputs);
  } catch (const std::runtime_error& e) {
    throw UserError(e.what());
  }
}

struct PointsArgs {
  std::string method, rng, domain = "sphere", fill = "independent", out;
  int n = 0;
  uint64_t seed = 0;
};

struct TableArgs {
  std::string methods, rngs, csvOut, plotOut, reportOut;
  // Empty: looked up in the data folder (see tools/datadir) when needed.
  std::string paperCsv, plotScript, python;
  int nMin = 96, nMax = 12288;
  bool compare = false;
  std::string domain = "sphere", fill = "independent";
  uint64_t seed = 0;
};

CLI::App* addPointsCommand(CLI::App& app, PointsArgs& a) {
  auto* pts = app.add_subcommand("points", "write one point set as x,y,z lines (full double precision)");
  pts->add_option("--method", a.method, "sampling method (see `samplers list`)")->required();
  pts->add_option("--rng", a.rng, "generator")->required();
  pts->add_option("--n", a.n, "number of points N")->required();
  addSeedOption(pts, "--seed", a.seed, "seed (0 = the generator's default seeding; 0 .. 2^64-1)");
  pts->add_option("--domain", a.domain, "sphere | hemisphere")->capture_default_str();
  pts->add_option("--fill", a.fill, "independent | symmetric (the paper's copies of one sub-domain)")
      ->capture_default_str();
  pts->add_option("-o,--output", a.out, "output file (default: standard output)");
  return pts;
}

CLI::App* addTableCommand(CLI::App& app, TableArgs& a) {
  auto* tb = app.add_subcommand("table", "D(N) for methods x generators x N = n-min * 2^k <= n-max");
  tb->add_option("--methods", a.methods, "comma-separated methods (default: the paper's six)");
  tb->add_option("--rngs", a.rngs, "comma-separated generators (default: the paper's four)");
  tb->add_option("--n-min", a.nMin, "smallest N")->capture_default_str();
  tb->add_option("--n-max", a.nMax, "largest N")->capture_default_str();
  addSeedOption(tb, "--seed", a.seed, "seed of every generator stream (0 .. 2^64-1)");
  tb->add_option("--domain", a.domain, "sphere | hemisphere")->capture_default_str();
  tb->add_option("--fill", a.fill, "independent | symmetric")->capture_default_str();
  tb->add_flag("--compare-paper", a.compare, "show the paper's Figure-2 value and our/paper ratio beside each cell");
  tb->add_option("--paper-csv", a.paperCsv,
                 "the paper's table (method,rng,N,D); default: data/paper/figure2-discrepancy.csv in the data folder");
  tb->add_option("--csv", a.csvOut, "also write method,rng,N,D,paper_D to this file");
  tb->add_option("--plot", a.plotOut, "also plot (PNG; an SVG is written beside it) with tools/plot_discrepancy.py");
  tb->add_option("--plot-script", a.plotScript, "plot script; default: tools/plot_discrepancy.py in the data folder");
  tb->add_option("--python", a.python,
                 "Python interpreter with matplotlib; default: $SPH_PYTHON, else the one found at configure time, "
                 "else python3 on PATH");
  tb->add_option("--report", a.reportOut,
                 "write the reproduction report (Markdown: this table vs the paper, then every reading)");
  return tb;
}

int runPoints(const PointsArgs& a) {
  if (a.n < 1) throw UserError("--n: must be >= 1, got " + std::to_string(a.n));
  const Domain d = forOption("--domain", [&] { return parseDomain(a.domain); });
  const Fill fill = forOption("--fill", [&] { return parseFill(a.fill); });
  const std::vector<Vec3> p = forOption("", [&] { return generatePoints(a.method, a.rng, a.n, a.seed, d, fill); });
  std::string text;
  text.reserve(p.size() * 72);
  for (const Vec3& v : p) {
    char b[96];
    std::snprintf(b, sizeof b, "%.17g,%.17g,%.17g\n", v.x, v.y, v.z);
    text += b;
  }
  if (a.out.empty())
    std::cout << text;
  else
    writeOutput(a.out, text);
  return 0;
}

int runEval(const std::string& evalFile, const DiscrepancyOptions& opt) {
  // Every rank reads the file itself (a shared filesystem); standard input reaches rank 0 only.
  if (evalFile == "-" && sph::mpi::size() > 1)
    throw UserError("eval: standard input ('-') cannot be read by the " + std::to_string(sph::mpi::size()) +
                    " MPI ranks (mpirun gives it to rank 0 only); write the points to a file every rank sees");
  const std::vector<Vec3> p = forOption("", [&] { return readPointFile(evalFile).points; });
  const double d = sph::mpi::discrepancy(p, opt, pairProgress(p.size()));  // shared over MPI ranks, if any
  if (!sph::mpi::isRoot()) return 0;
  std::printf("N %zu\nD %.17g\nD*sqrt(N) %.6f\n", p.size(), d, d * std::sqrt(double(p.size())));
  return 0;
}

// The table's axes, checked, with the paper's values when they are needed.
struct TableSpec {
  std::vector<std::string> methods, rngs;
  std::vector<int> ns;
  Domain domain = Domain::Sphere;
  Fill fill = Fill::Independent;
  std::map<PaperKey, double> paper;
};

TableSpec tableSpec(TableArgs& a) {
  if (a.nMin < 1) throw UserError("--n-min: must be >= 1, got " + std::to_string(a.nMin));
  if (a.nMax < a.nMin)
    throw UserError("--n-max: must be >= --n-min (" + std::to_string(a.nMin) + "), got " + std::to_string(a.nMax));
  if (a.nMax > 200000) throw UserError("--n-max: at most 200000, got " + std::to_string(a.nMax));
  TableSpec t;
  t.methods = a.methods.empty() ? paperMethodNames() : splitComma(a.methods);
  t.rngs = a.rngs.empty() ? paperGeneratorNames() : splitComma(a.rngs);
  for (const auto& m : t.methods) forOption("--methods", [&] { findMethod(m); });
  for (const auto& r : t.rngs) forOption("--rngs", [&] { findGenerator(r); });
  t.domain = forOption("--domain", [&] { return parseDomain(a.domain); });
  t.fill = forOption("--fill", [&] { return parseFill(a.fill); });
  if (a.compare || !a.reportOut.empty()) {
    if (a.paperCsv.empty()) a.paperCsv = forData("--paper-csv", "data/paper/figure2-discrepancy.csv");
    t.paper = readPaper(a.paperCsv);
  }
  if (!a.plotOut.empty() && a.plotScript.empty()) a.plotScript = forData("--plot-script", "tools/plot_discrepancy.py");
  checkTableFiles(a.paperCsv, a.plotScript, a.csvOut, a.plotOut, a.reportOut);
  t.ns = sizes(a.nMin, a.nMax);
  return t;
}

// The plot (tools/plot_discrepancy.py) of the table's data, written beside it and removed after.
void plotTable(TableArgs& a, const std::vector<Cell>& cells) {
  if (a.python.empty()) a.python = pythonInterpreter();
  const std::string tmpCsv = a.plotOut + ".data.csv";
  writeOutput(tmpCsv, csvOf(cells));
  try {
    runPlotScript("--plot", a.python, a.plotScript, {"--csv", tmpCsv, "--out", a.plotOut});
  } catch (...) {
    fs::remove(tmpCsv);
    throw;
  }
  fs::remove(tmpCsv);
}

// Section 2 of the report: one table per reading of the paper, each cell our D / paper D / ratio.
void writeReadings(std::ostream& r, const TableArgs& a, const TableSpec& t, const DiscrepancyOptions& opt) {
  std::string group;
  for (const auto& rd : readings::allReadings()) {
    if (rd.paperMethod != group) {
      group = rd.paperMethod;
      r << "\n### Paper block: " << group << "\n";
    }
    r << "\n#### " << rd.id << "\n\n" << rd.description << ".\n\n| N |";
    for (const auto& g : t.rngs) r << ' ' << g << " |";
    r << "\n|---|";
    for (size_t k = 0; k < t.rngs.size(); ++k) r << "---|";
    r << '\n';
    std::map<std::string, double> maxDiff;
    for (int nn : t.ns) {
      r << "| " << nn << " |";
      for (const auto& g : t.rngs) {
        const double dv = discrepancy(rd.make(g, nn, a.seed), opt);
        auto it = t.paper.find({rd.paperMethod, g, nn});
        if (it == t.paper.end()) {
          r << ' ' << fmt("%.6f", dv) << " |";
        } else {
          maxDiff[g] = std::max(maxDiff[g], std::fabs(dv - it->second));
          r << ' ' << fmt("%.6f", dv) << " / " << fmt("%.6f", it->second) << " / " << fmt("%.3f", dv / it->second)
            << " |";
        }
      }
      r << '\n';
    }
    r << "| max \\|diff\\| |";
    for (const auto& g : t.rngs) r << ' ' << (maxDiff.count(g) ? fmt("%.2e", maxDiff[g]) : "-") << " |";
    r << '\n';
  }
}

void writeReport(const TableArgs& a, const TableSpec& t, const std::vector<Cell>& cells,
                 const std::map<std::string, std::string>& notes, const DiscrepancyOptions& opt) {
  std::ostringstream r;
  r << "# Reproducing Figure 2 of Penzov et al.: which readings give which columns\n\n"
    << "Generated by `discrepancy table --compare-paper --report " << a.reportOut
    << "` (tools/discrepancy); do not edit by hand. D(N) is the Cui & Freeden (1997) discrepancy computed by "
       "the exact engine in discrepancy/discrepancy.h; paper values from data/paper/figure2-discrepancy.csv. "
       "Seed " << a.seed << " (each generator's default seeding), N = " << a.nMin << " ... " << a.nMax << ".\n\n"
    << "## 1. The library's methods (" << toString(t.domain) << ", fill " << toString(t.fill)
    << ") beside the paper\n\nEach cell: our D / the paper's D / ratio.\n"
    << layout(cells, t.methods, t.rngs, t.ns, true, true, notes);
  r << "\n## 2. Readings of the paper\n\nEach reading is a hypothesis about how the authors built their "
       "point sets (tools/discrepancy/readings.cpp). Columns: generator; each cell our D / paper D / ratio. "
       "\"max |diff|\" is the largest absolute difference from the paper over the column's eight N.\n";
  writeReadings(r, a, t, opt);
  // Findings, written from the numbers above (tools/discrepancy/findings.md, installed as data).
  const std::string findings = forData("--report", "tools/discrepancy/findings.md");
  std::ifstream ff(findings);
  if (!ff) throw UserError("--report: cannot read '" + findings + "'");
  r << "\n## 3. Findings\n\n" << ff.rdbuf();
  writeOutput(a.reportOut, r.str());
}

int runTable(TableArgs& a, const DiscrepancyOptions& opt) {
  const TableSpec t = tableSpec(a);
  std::vector<Cell> cells;
  const auto t0 = std::chrono::steady_clock::now();
  for (const auto& m : t.methods)
    for (const auto& r : t.rngs)
      for (int nn : t.ns) {
        const std::vector<Vec3> p =
            forOption("--n-min/--n-max", [&] { return generatePoints(m, r, nn, a.seed, t.domain, t.fill); });
        auto it = t.paper.find({m, r, nn});
        cells.push_back({m, r, nn, discrepancy(p, opt), it == t.paper.end() ? -1.0 : it->second});
      }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "D(N), " << toString(t.domain) << ", fill " << toString(t.fill) << ", seed " << a.seed << ", kernel "
            << kernelDescription(opt.kernel) << ", "
            << cells.size() << " point sets in " << fmt("%.2f", secs) << " s\n";
  const bool compareOrReport = a.compare || !a.reportOut.empty();
  const auto notes = compareOrReport ? readingNotes(cells, a.seed, opt) : std::map<std::string, std::string>{};
  std::cout << layout(cells, t.methods, t.rngs, t.ns, a.compare, false, notes);
  if (!a.csvOut.empty()) writeOutput(a.csvOut, csvOf(cells));
  if (!a.plotOut.empty()) plotTable(a, cells);
  if (!a.reportOut.empty()) writeReport(a, t, cells, notes, opt);
  return 0;
}

}  // namespace

int main(int argc, char** argv) try {
  sph::mpi::Session mpiSession(argc, argv);  // distributed `eval` under mpirun / srun (docs/mpi.md)
  CLI::App app{"Generalized discrepancy D(N) of point sets on the sphere (Cui & Freeden 1997), and the\n"
               "reproduction of Figure 2 of Penzov et al."};
  app.require_subcommand(1);
  std::string kernelName = "auto";
  app.add_option("--kernel", kernelName, "engine kernel: auto, scalar, sse4, avx2, avx512, log1p")->capture_default_str();
  app.fallthrough();  // --kernel also after the subcommand (`discrepancy eval P.csv --kernel scalar`)
  PointsArgs pointsArgs;
  auto* pts = addPointsCommand(app, pointsArgs);
  auto* ev = app.add_subcommand("eval", "print D(N) of a point set read from a CSV file of x,y,z lines");
  std::string evalFile;
  ev->add_option("file", evalFile, "CSV file (one x,y,z per line; '-' = standard input)")->required();
  TableArgs tableArgs;
  addTableCommand(app, tableArgs);

  if (const auto status = parseCommandLine(app, argc, argv, 2)) return *status;
  if (!*ev && !sph::mpi::isRoot()) return 0;  // only `eval` is shared out; rank 0 does the rest

  try {
    DiscrepancyOptions opt;
    opt.kernel = forOption("--kernel", [&] { return parseDiscrepancyKernel(kernelName); });
    if (!kernelAvailable(opt.kernel)) throw UserError("--kernel: '" + kernelName + "' is not available on this CPU");
    if (*pts) return runPoints(pointsArgs);
    if (*ev) return runEval(evalFile, opt);
    return runTable(tableArgs, opt);
  } catch (const UserError& e) {
    std::cerr << "discrepancy: error: " << sph::mpi::who() << e.what() << '\n';
    return mpiSession.fail(2);
  } catch (const std::exception& e) {
    std::cerr << "discrepancy: error: " << sph::mpi::who() << e.what() << '\n';
    return mpiSession.fail(1);
  }
} catch (const std::exception& e) {  // from declaring the options, before the run's own handlers
  std::fprintf(stderr, "discrepancy: error: %s\n", e.what());
  return 1;
}
