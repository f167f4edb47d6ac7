// CLI tests of `render` and `convergence` on careless or hostile options: every bad value is an
// error naming the option, with a non-zero exit, never a crash or a silent substitute; a render or
// study that would not fit in memory is refused before it allocates; the D(N) diagnostic is
// capped; Ctrl-C ends every phase promptly.
#include <signal.h>
#include <sys/stat.h>

#include <thread>

#include "tests/hostile/hostile.h"

namespace sph::test::hostile {
namespace {

const std::string kCornell = sourcePath("scenes/cornell-box/cornell-box.json");

void expectRefused(const ToolRun& r, const std::string& message) {
  EXPECT_EQ(r.signal, 0) << r.out;
  EXPECT_NE(r.status, 0) << r.out;
  EXPECT_TRUE(has(r.out, message)) << r.out;
}

TEST(RenderOptions, ThreadCountIsCapped) {
  TempDir d;
  expectRefused(render(kCornell + " --threads 70000 -o " + (d / "o.exr").string()), "--threads: Value 70000 not in range 0 to 4096");
  expectRefused(render(kCornell + " --threads -1 -o " + (d / "o.exr").string()), "--threads");
  EXPECT_FALSE(fs::exists(d / "o.exr"));
}

TEST(RenderOptions, SeedMustFitIn64Bits) {
  TempDir d;
  const std::string o = " -o " + (d / "o.exr").string() + " --width 4 --height 4 --spp 1";
  expectRefused(render(kCornell + " --seed 18446744073709551616" + o), "--seed: expected an integer in [0, 2^64 - 1]");
  expectRefused(render(kCornell + " --seed -1" + o), "--seed: expected an integer");
  expectRefused(render(kCornell + " --seed 12abc" + o), "--seed: expected an integer");
  EXPECT_FALSE(fs::exists(d / "o.exr"));
  const ToolRun r = render(kCornell + " --seed 18446744073709551615" + o);
  ASSERT_EQ(r.status, 0) << r.out;
  std::map<std::string, std::string> md;
  (void)render::readExr((d / "o.exr").string(), &md);
  EXPECT_EQ(md["seed"], "18446744073709551615");
}

TEST(RenderMemory, RefusedWithTheFigureAndTheLimit) {
  TempDir d;
  const std::string o = " -o " + (d / "o.exr").string();
  // 32768^2 pixels: 76 B of accumulators and outputs + 12 B of output encoding per pixel.
  ToolRun r = render(kCornell + " --width 32768 --height 32768 --max-memory 8G" + o);
  expectRefused(r, "this render needs an estimated 88.00 GiB, more than the memory limit of 8.00 GiB (--max-memory");
  EXPECT_TRUE(has(r.out, "76.00 GiB  per-pixel accumulators and image + variance outputs, 32768x32768 x 76 B")) << r.out;
  // The per-thread direction sets of a structured sampler: spp x depths x 20 B per worker.
  r = render(kCornell + " --width 1 --height 1 --spp 16777216 --max-depth 64 --sampler quad-sep --max-memory 4G" + o);
  expectRefused(r, "this render needs an estimated 20.0");
  EXPECT_TRUE(has(r.out, "direction sets: 1 worker(s) x 16777216 spp x 64 depths x 20 B")) << r.out;
  expectRefused(render(kCornell + " --max-memory 12Q" + o), "--max-memory: expected 'auto' or a positive size");
  expectRefused(render(kCornell + " --max-memory 0" + o), "--max-memory: expected 'auto' or a positive size");
  EXPECT_FALSE(fs::exists(d / "o.exr"));
  // Within the limit it renders.
  ASSERT_EQ(render(kCornell + " --width 8 --height 8 --spp 1 --max-memory 64M" + o).status, 0);
}

// The estimate covers what the render really allocates: the extra peak memory of a large image
// over a tiny one is at most the estimate's difference, and not far below it.
TEST(RenderMemorySlow, EstimateBoundsTheMeasuredPeak) {
  TempDir d;
  const std::string args = " --spp 1 --max-depth 1 --threads 2 -o " + (d / "o.exr").string();
  const ToolRun small = render(kCornell + " --width 8 --height 8" + args);
  const ToolRun large = render(kCornell + " --width 1024 --height 1024" + args);
  ASSERT_EQ(small.status, 0) << small.out;
  ASSERT_EQ(large.status, 0) << large.out;
  const double extra = double(large.maxRssKb - small.maxRssKb) * 1024;
  const double estimated = (1024.0 * 1024 - 64) * (76 + 12);  // cosine x pcg32 (the defaults): stream mode, no sets
  std::printf("peak memory of a 1024x1024 render over an 8x8 one: measured %.1f MiB, estimated %.1f MiB\n",
              extra / 1048576, estimated / 1048576);
  EXPECT_LT(extra, 1.1 * estimated) << "measured " << extra << " B extra, estimated " << estimated;
  EXPECT_GT(extra, 0.5 * estimated) << "measured " << extra << " B extra, estimated " << estimated;
}

// An input image that is not a regular file is refused by what it is (a FIFO would block the
// image reader forever).
TEST(RenderOptions, ReferenceMustBeARegularFile) {
  TempDir d;
  ASSERT_EQ(::mkfifo((d / "ref.exr").c_str(), 0600), 0);
  const std::string o = " --width 4 --height 4 --spp 1 -o " + (d / "o.exr").string();
  expectRefused(render(kCornell + o + " --reference " + (d / "ref.exr").string()),
                "--reference " + (d / "ref.exr").string() + ": is a FIFO, not an image file");
  fs::create_directories(d / "dir.exr");
  expectRefused(render(kCornell + o + " --reference " + (d / "dir.exr").string()), ": is a directory, not an image file");
  EXPECT_FALSE(fs::exists(d / "o.exr"));
}

// D(N) at N = spp is O(N^2): above 65536 points it is not computed, and the line says so.
TEST(RenderDiscrepancy, DiagnosticIsCappedAndSaysSo) {
  TempDir d;
  const std::string o = " --width 1 --height 1 --max-depth 1 -o " + (d / "o.exr").string();
  ToolRun r = render(kCornell + " --spp 131072" + o);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(has(r.out, "D(N): cosine/pcg32, N = 131072, hemisphere: not computed (the diagnostic's cost grows as "
                         "N^2; its limit is N = 65536"))
      << r.out;
  r = render(kCornell + " --spp 1024" + o);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(has(r.out, "D(N): cosine/pcg32, N = 1024, hemisphere: 0.")) << r.out;
}

// 2^24 spp on one pixel used to spend hours in the diagnostic.
TEST(RenderDiscrepancySlow, HugeSppOnOnePixelFinishes) {
  TempDir d;
  const ToolRun r = render(kCornell + " --width 1 --height 1 --spp 16777216 --max-depth 1 -o " + (d / "o.exr").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(has(r.out, "N = 16777216, hemisphere: not computed")) << r.out;
}

// Ctrl-C: one SIGINT ends the process promptly in every phase after the render (writing, the
// diagnostic) and while loading (the scene is parsed and its BVH built under the default action).
// stdout is line-buffered through stdbuf so the test sees when the diagnostic starts.
struct Child {
  pid_t pid = -1;
  FILE* out = nullptr;
};
Child spawn(const std::vector<std::string>& argv) {
  int fds[2];
  EXPECT_EQ(::pipe(fds), 0);
  Child c;
  c.pid = ::fork();
  if (c.pid == 0) {
    ::dup2(fds[1], 1);
    ::dup2(fds[1], 2);
    ::close(fds[0]);
    std::vector<char*> a;
    for (const std::string& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    ::execvp(a[0], a.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  c.out = ::fdopen(fds[0], "r");
  return c;
}

TEST(RenderInterruptSlow, CtrlCEndsTheDiagnosticAtOnce) {
  TempDir d;
  // N = 65536 (the cap) takes seconds; the render of one pixel takes a fraction of one.
  Child c = spawn({"stdbuf", "-oL", SPH_RENDER_EXE, kCornell, "--width", "1", "--height", "1", "--spp", "65536",
                   "--max-depth", "1", "-o", (d / "o.exr").string()});
  char line[4096];
  bool rendered = false;
  while (std::fgets(line, sizeof line, c.out))
    if (std::string(line).rfind("render: 1x1", 0) == 0) {
      rendered = true;
      break;
    }
  ASSERT_TRUE(rendered);
  const auto t0 = std::chrono::steady_clock::now();
  ::kill(c.pid, SIGINT);
  std::string rest;
  while (std::fgets(line, sizeof line, c.out)) rest += line;
  int st = 0;
  ::waitpid(c.pid, &st, 0);
  std::fclose(c.out);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (has(rest, "D(N):")) GTEST_SKIP() << "the diagnostic finished before the signal arrived";
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGINT) << rest;
  EXPECT_LT(waited, 2.0);
  // The image had been written (atomically) before the diagnostic.
  EXPECT_EQ(render::readExr((d / "o.exr").string()).width, 1);
}

TEST(RenderInterruptSlow, CtrlCEndsLoadingAtOnce) {
  TempDir d;
  std::string obj;
  for (int i = 0; i < 1500000; ++i) obj += "v " + std::to_string(i % 1000) + " " + std::to_string(i / 1000) + " 0\n";
  for (int i = 1; i + 1001 <= 1500000; i += 2) obj += "f " + std::to_string(i) + " " + std::to_string(i + 1) + " " + std::to_string(i + 1001) + "\n";
  writeBytes(d / "big.obj", obj);
  Child c = spawn({SPH_RENDER_EXE, (d / "big.obj").string(), "-o", (d / "o.exr").string()});
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto t0 = std::chrono::steady_clock::now();
  ::kill(c.pid, SIGINT);
  int st = 0;
  ::waitpid(c.pid, &st, 0);
  std::fclose(c.out);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGINT);
  EXPECT_LT(waited, 1.0);
  EXPECT_FALSE(fs::exists(d / "o.exr"));
}

#ifdef SPH_CONVERGENCE_EXE
std::string study(const TempDir& d) {
  return kCornell + " --out " + (d / "out").string() + " --samplers cosine --rngs mt19937 --spp 1 --seeds 2 --dry-run";
}

TEST(ConvergenceOptions, EveryBadValueIsAnError) {
  TempDir d;
  expectRefused(convergence(study(d) + " --threads 70000"), "--threads: Value 70000 not in range 0 to 4096");
  expectRefused(convergence(study(d) + " --width -4"), "--width: Value -4 not in range 0 to 32768");
  expectRefused(convergence(study(d) + " --height 40000"), "--height: Value 40000 not in range 0 to 32768");
  expectRefused(convergence(study(d) + " --max-depth 5000"), "--max-depth");
  expectRefused(convergence(study(d) + " --reference-spp 0"), "--reference-spp");
  expectRefused(convergence(study(d) + " --seed-base 18446744073709551616"), "--seed-base: expected an integer in [0, 2^64 - 1]");
  expectRefused(convergence(study(d) + " --seed-base -3"), "--seed-base: expected an integer");
  expectRefused(convergence(study(d) + " --seed-base 18446744073709551615"), "--seed-base + --seeds overflows 64 bits");
  expectRefused(convergence(study(d) + " --reference-seed 2e9"), "--reference-seed: expected an integer");
  expectRefused(convergence(study(d) + " --baseline nope:mt19937"), "unknown sampler method 'nope'");
  expectRefused(convergence(study(d) + " --baseline cosine:nope"), "unknown generator (rng) 'nope'");
  expectRefused(convergence(study(d) + " --baseline cosine"), "--baseline: expected sampler:rng");
  expectRefused(convergence(study(d) + " --baseline uniform:mt19937"), "--baseline uniform:mt19937 is not one of the studied configurations");
  expectRefused(convergence(study(d) + " --max-memory lots"), "--max-memory: expected 'auto' or a positive size");
  ASSERT_EQ(::mkfifo((d / "ref.exr").c_str(), 0600), 0);
  expectRefused(convergence(study(d) + " --reference " + (d / "ref.exr").string()), ": is a FIFO, not an image file");
  // The default baseline is always a studied configuration (cosine with the first generator, or
  // the first sampler): no study starts with a warning about its own defaults.
  for (const char* samplers : {"uniform", "cosine,uniform"}) {
    const ToolRun r =
        convergence(kCornell + " --out " + (d / "out").string() + " --samplers " + samplers + " --rngs pcg32 --spp 1 --dry-run");
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_FALSE(has(r.out, "warning")) << r.out;
  }
}

// The cap itself is safe: a study at 4096 threads runs (70000 crashed inside TBB).
TEST(ConvergenceOptions, ThreadCapItselfRuns) {
  TempDir d;
  const ToolRun r = convergence(kCornell + " --out " + (d / "out").string() +
                            " --samplers cosine --rngs mt19937 --spp 1 --seeds 2 --reference-spp 8 --width 8 --height 8"
                            " --no-plots --threads 4096");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_TRUE(fs::exists(d / "out" / "report.md"));
}

TEST(ConvergenceMemory, RefusedWithTheFigureAndTheLimit) {
  TempDir d;
  const ToolRun r = convergence(study(d) + " --width 32768 --height 32768 --max-memory 16G");
  expectRefused(r, "this study needs an estimated ");
  EXPECT_TRUE(has(r.out, "more than the memory limit of 16.00 GiB")) << r.out;
  EXPECT_TRUE(has(r.out, "cornell-box: reference + variance images, 32768x32768 x 24 B")) << r.out;
  EXPECT_FALSE(fs::exists(d / "out" / "runs.csv"));
}
#endif

}  // namespace
}  // namespace sph::test::hostile
