// One rule for every reader and every tool, as a new user or an attacker meets them: command-line
// errors exit with the tool's bad-input status (never CLI11's own codes), seeds and pixels are
// parsed one way, point files hold unit vectors for every reader, large images are refused from
// their headers, a film the system cannot give fails before rendering, a resumed render reports
// the rate of what it traced, and a dry run writes nothing.
#include "tests/hostile/hostile.h"

namespace sph::test::hostile {
namespace {

const std::string kCornell = sourcePath("scenes/cornell-box/cornell-box.json");

ToolRun tool(const char* exe, const std::string& args) { return runArgs(splitArgs(exe, args)); }

struct Tool {
  const char* name;
  const char* exe;
  int badInput;  // the status of any bad input (imgcheck: 1 is a failed check, so 2)
};
std::vector<Tool> tools() {
  std::vector<Tool> t{{"render", SPH_RENDER_EXE, 1}};
#ifdef SPH_CONVERGENCE_EXE
  t.push_back({"convergence", SPH_CONVERGENCE_EXE, 2});
#endif
#ifdef SPH_DISCREPANCY_EXE
  t.push_back({"discrepancy", SPH_DISCREPANCY_EXE, 2});
#endif
#ifdef SPH_QUADRATURE_EXE
  t.push_back({"quadrature", SPH_QUADRATURE_EXE, 1});
#endif
#ifdef SPH_IMGCHECK_EXE
  t.push_back({"imgcheck", SPH_IMGCHECK_EXE, 2});
#endif
#ifdef SPH_REPORT_EXE
  t.push_back({"report", SPH_REPORT_EXE, 1});
#endif
#ifdef SPH_FADE_EXE
  t.push_back({"fade", SPH_FADE_EXE, 1});
#endif
  return t;
}

TEST(ToolConventions, ParseErrorsExitWithTheBadInputStatus) {
  for (const Tool& t : tools()) {
    const ToolRun bad = tool(t.exe, "--no-such-option 1");
    EXPECT_EQ(bad.status, t.badInput) << t.name << ": " << bad.out;
    EXPECT_TRUE(has(bad.out, "Run with --help for more information.")) << t.name << ": " << bad.out;
    const ToolRun help = tool(t.exe, "--help");
    EXPECT_EQ(help.status, 0) << t.name << ": " << help.out;
  }
  // A value CLI11 rejects (its ValidationError, 105 before) and a missing value (106 before).
  EXPECT_EQ(render(kCornell + " --spp 0 -o x.exr").status, 1);
  EXPECT_EQ(render(kCornell + " -o").status, 1);
}

TEST(ToolConventions, RenderHelpShowsTheDefaults) {
  const ToolRun h = render("--help");
  for (const char* d : {"--spp INT:INT in [1 - 16777216]=16", "--seed TEXT=0", "--max-depth INT:INT in [0 - 1024]=8",
                        "--max-memory TEXT=auto", "--threads INT:INT in [0 - 4096]=0"})
    EXPECT_TRUE(has(h.out, d)) << d << "\n" << h.out;
}

#if defined(SPH_DISCREPANCY_EXE) && defined(SPH_QUADRATURE_EXE)
// `-1`, 2^64 and 10^23 used to wrap or saturate into the same seed in `discrepancy` and
// `quadrature` (render refused them): one parser (common/cli_app.h) for every --seed.
TEST(ToolConventions, SeedsAreParsedOneWay) {
  TempDir d;
  const std::string pts = (d / "p.csv").string();
  ASSERT_EQ(tool(SPH_DISCREPANCY_EXE, "points --method cosine --rng halton --n 96 --domain hemisphere -o " + pts).status, 0);
  for (const char* seed : {"-1", "18446744073709551616", "100000000000000000000000", "1e23", "12abc", "0x10"}) {
    const std::string msg = std::string("--seed: expected an integer in [0, 2^64 - 1], got '") + seed + "'";
    ToolRun r = tool(SPH_DISCREPANCY_EXE, std::string("points --method cosine --rng mt19937 --n 4 --seed ") + seed);
    EXPECT_EQ(r.status, 2) << seed << ": " << r.out;
    EXPECT_TRUE(has(r.out, msg)) << r.out;
    r = tool(SPH_DISCREPANCY_EXE, std::string("table --methods cosine --rngs mt19937 --n-max 96 --seed ") + seed);
    EXPECT_TRUE(has(r.out, msg)) << r.out;
    for (const char* sub : {"eval", "gp", "caps"}) {
      r = tool(SPH_QUADRATURE_EXE, std::string(sub) + " " + pts + " --measure hemisphere --seed " + seed +
                                       (std::string(sub) == "eval" ? " --function vmf:kappa=8 --rotations 4" : ""));
      EXPECT_EQ(r.status, 1) << sub << " " << seed << ": " << r.out;
      EXPECT_TRUE(has(r.out, msg)) << r.out;
    }
    r = tool(SPH_QUADRATURE_EXE, std::string("study --methods cosine --rngs halton --n-max 96 --csv q.csv --seed ") + seed);
    EXPECT_TRUE(has(r.out, msg)) << r.out;
  }
  // The largest seed is a seed, and another seed gives other points.
  const ToolRun a = tool(SPH_DISCREPANCY_EXE, "points --method cosine --rng mt19937 --n 4 --seed 18446744073709551615");
  const ToolRun b = tool(SPH_DISCREPANCY_EXE, "points --method cosine --rng mt19937 --n 4 --seed 18446744073709551614");
  ASSERT_EQ(a.status, 0) << a.out;
  EXPECT_NE(a.out, b.out);
}

// The one rule of every point-file reader: a point off the unit sphere is an error at its line,
// never silently normalised (discrepancy eval used to, quadrature refused).
TEST(ToolConventions, PointFilesHoldUnitVectorsForEveryReader) {
  TempDir d;
  const std::vector<std::pair<std::string, std::string>> cases{
      {"0,0,1\n0,2,0\n", ":2: not a unit vector (|x| = 2"},
      {"1e308,0,0\n", ":1: not a unit vector (|x| = 1e+308"},
      {"1e200,1e200,0\n", ":1: not a unit vector (|x| = 1.41421356237e+200"},
      {"0,0,1.000001\n", ":1: not a unit vector"}};
  int i = 0;
  for (const auto& [text, msg] : cases) {
    const fs::path f = d / ("p" + std::to_string(i++) + ".csv");
    writeBytes(f, text);
    const ToolRun e = tool(SPH_DISCREPANCY_EXE, "eval " + f.string());
    EXPECT_EQ(e.status, 2) << e.out;
    EXPECT_TRUE(has(e.out, f.string() + msg)) << e.out;
    const ToolRun w = tool(SPH_QUADRATURE_EXE, "wce " + f.string());
    EXPECT_EQ(w.status, 1) << w.out;
    EXPECT_TRUE(has(w.out, f.string() + msg)) << w.out;
  }
  // Unit to rounding is accepted by both.
  writeBytes(d / "ok.csv", "0.6,0.8,0\n0,0,1\n");
  EXPECT_EQ(tool(SPH_DISCREPANCY_EXE, "eval " + (d / "ok.csv").string()).status, 0);
  EXPECT_EQ(tool(SPH_QUADRATURE_EXE, "wce " + (d / "ok.csv").string()).status, 0);
  // --kernel, documented for every subcommand, also after it.
  const ToolRun k = tool(SPH_DISCREPANCY_EXE, "eval " + (d / "ok.csv").string() + " --kernel scalar");
  EXPECT_EQ(k.status, 0) << k.out;
}
#endif

TEST(RenderOptions, DebugPixelAndSampleAreStrict) {
  for (const char* px : {"1,2,3", "-1,2", "1,", ",2", "1;2", "+1,2", "1,2x", "4294967296,1", "1, 2"}) {
    const ToolRun r = runArgs({SPH_RENDER_EXE, kCornell, "--debug-pixel", px});
    EXPECT_EQ(r.status, 1) << px << ": " << r.out;
    EXPECT_TRUE(has(r.out, std::string("--debug-pixel: expected X,Y (two non-negative integers), got '") + px + "'"))
        << r.out;
  }
  const ToolRun s = render(kCornell + " --debug-pixel 1,2 --debug-sample -1");
  EXPECT_EQ(s.status, 1) << s.out;
  EXPECT_TRUE(has(s.out, "--debug-sample: Value -1 not in range")) << s.out;
  const ToolRun ok = render(kCornell + " --spp 2 --debug-pixel 10,10 --debug-sample 1");
  EXPECT_EQ(ok.status, 0) << ok.out;
  EXPECT_TRUE(has(ok.out, "pixel (10, 10) sample 1")) << ok.out;
}

#ifdef SPH_IMGCHECK_EXE
// A 2048^2 EXR compresses to little but decodes to 48 MiB per image: with a 64 MiB limit the check
// is refused from the headers, before any pixel is decoded (the process stays small).
TEST(ImgcheckLimits, HeadersAreCheckedBeforeDecoding) {
  TempDir d;
  render::Image big{2048, 2048, std::vector<float>(size_t(2048) * 2048 * 3, 0.25f), {}};
  render::writeExr((d / "big.exr").string(), big, {});
  big = {};
  const std::string f = (d / "big.exr").string();
  const ToolRun r = tool(SPH_IMGCHECK_EXE, f + " --reference " + f + " --variance " + f + " --max-memory 64M");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_TRUE(has(r.out, "this check needs an estimated")) << r.out;
  EXPECT_TRUE(has(r.out, "more than the memory limit of 64.0 MiB")) << r.out;
  if (!kAddressSanitizer) {
    EXPECT_LT(r.maxRssKb, 40 * 1024) << "peak memory of a refused check";
  }
  writeBytes(d / "small.exr", "");
  render::writeExr((d / "small.exr").string(), render::Image{16, 8, std::vector<float>(16 * 8 * 3, 0.5f), {}}, {});
  const ToolRun m = tool(SPH_IMGCHECK_EXE, f + " --reference " + (d / "small.exr").string() + " --variance " + f);
  EXPECT_EQ(m.status, 2) << m.out;
  EXPECT_TRUE(has(m.out, "size mismatch: --reference")) << m.out;
}
#endif

// 8000^2 pixels need 4.5 GiB of film; under a 3 GiB address space (ulimit -v) with --max-memory
// 1T the render used to trace for 40 s and then print only "std::bad_alloc".
TEST(RenderMemory, FilmTheSystemRefusesFailsBeforeRendering) {
  if (kAddressSanitizer) GTEST_SKIP() << "an address-space limit cannot be combined with AddressSanitizer";
  TempDir d;
  const ToolRun r = runArgs(splitArgs(SPH_RENDER_EXE, kCornell + " --width 8000 --height 8000 --max-memory 1T -o " +
                                                          (d / "o.exr").string()),
                            uint64_t(3) << 30);
  EXPECT_EQ(r.signal, 0) << r.out;
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_TRUE(has(r.out, "cannot allocate the film (per-pixel accumulators and image + variance outputs, 8000x8000"))
      << r.out;
  EXPECT_TRUE(has(r.out, "--max-memory")) << r.out;
  EXPECT_LT(r.seconds, 15.0) << "refused after rendering?";
  EXPECT_FALSE(fs::exists(d / "o.exr"));
}

// A rerun that finds every band in the checkpoint traces nothing: its rate is 0, not all paths
// over the rerun's time.
TEST(RenderCheckpoint, ResumedRateCountsOnlyTracedPaths) {
  TempDir d;
  const std::string cmd = kCornell + " --width 16 --height 16 --spp 4 --checkpoint " + (d / "c.ckpt").string() + " -o " +
                          (d / "o.exr").string();
  const ToolRun first = render(cmd);
  ASSERT_EQ(first.status, 0) << first.out;
  EXPECT_FALSE(has(first.out, "from the checkpoint")) << first.out;
  const ToolRun again = render(cmd);
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_TRUE(has(again.out, "0.00 paths/s, 0.00 rays/s, 1024 of the paths from the checkpoint")) << again.out;
}

#ifdef SPH_CONVERGENCE_EXE
// render and convergence declare their shared render options once (tools/render_options): the
// same names, checks and defaults in both --help texts.
TEST(ToolConventions, RenderAndConvergenceShareTheirRenderDefaults) {
  const std::string r = render("--help").out, c = convergence("--help").out;
  auto line = [](const std::string& help, const std::string& opt) {
    const size_t at = help.find("  " + opt + " ");
    return at == std::string::npos ? std::string("(absent)") : help.substr(at, help.find('\n', at) - at);
  };
  for (const char* opt : {"--threads", "--width", "--height", "--max-depth", "--integrator", "--effects", "--path-sampler",
                          "--light-sampling", "--diffuse-points"}) {
    EXPECT_NE(line(r, opt), "(absent)") << opt;
    EXPECT_EQ(line(r, opt), line(c, opt)) << opt;
  }
  EXPECT_TRUE(has(c, "--path-sampler TEXT:{independent,sobol-owen,zsobol}=sobol-owen")) << c;
  EXPECT_TRUE(has(c, "--light-sampling TEXT:{area,solid-angle}=solid-angle")) << c;
}

TEST(ConvergenceOptions, DryRunWritesNothing) {
  TempDir d;
  const ToolRun r = convergence(kCornell + " --samplers cosine --rngs halton --spp 1..4 --dry-run --out " +
                                (d / "x" / "y").string());
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(has(r.out, "runs,")) << r.out;
  EXPECT_FALSE(fs::exists(d / "x")) << "a dry run created its output folder";
}
#endif

}  // namespace
}  // namespace sph::test::hostile
