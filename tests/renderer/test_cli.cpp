// The `render` executable: exit codes, atomic output (a failed run leaves no file and keeps an
// old one intact), Ctrl-C writes a partial image marked in its metadata.
#include <fstream>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "tests/renderer/test_support.h"
#include "tests/support/support.h"

namespace sph::test::renderer {
using namespace sph::render;
namespace {

namespace fs = std::filesystem;

using CliRun = CommandResult;

CliRun run(const std::string& args) { return runCommand(std::string(SPH_RENDER_EXE) + " " + args + " 2>&1"); }

size_t filesIn(const fs::path& d) {
  size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++n;
  return n;
}

TEST(Cli, RendersExrPreviewAndVarianceWithSummary) {
  const auto d = tempDir();
  const CliRun r = run(scenePath("cornell-box/cornell-box.json") + " --spp 2 --width 16 --height 12 -o " + (d / "a.exr").string() +
                    " --preview " + (d / "a.png").string() + " --variance " + (d / "v.exr").string());
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("paths/s"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("effects: lobes=R.diffuse lights=area"), std::string::npos) << r.out;
  std::map<std::string, std::string> md;
  const Image img = readExr((d / "a.exr").string(), &md);
  EXPECT_EQ(img.width, 16);
  EXPECT_EQ(img.height, 12);
  EXPECT_EQ(md["spp"], "2");
  EXPECT_TRUE(fs::exists(d / "a.png"));
  EXPECT_TRUE(fs::exists(d / "v.exr"));
  EXPECT_EQ(filesIn(d), 3u);  // no temporary files left behind
}

TEST(Cli, BadInputExitsNonZeroAndWritesNothing) {
  const auto d = tempDir();
  const std::string o = (d / "o.exr").string();
  const std::string cb = scenePath("cornell-box/cornell-box.json");
  CliRun r = run(cb + " --sampler=nope -o " + o);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("quad-sep"), std::string::npos) << r.out;  // lists the valid names
  r = run(cb + " --rng=nope -o " + o);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("halton"), std::string::npos) << r.out;
  r = run((d / "missing.json").string() + " -o " + o);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("no such file"), std::string::npos) << r.out;
  writeText(d / "bad.json", "{\n  \"camera\": {\n    \"fov\": \"wide\"\n  }\n}\n");
  r = run((d / "bad.json").string() + " -o " + o);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("bad.json:3:"), std::string::npos) << r.out;
  r = run(cb + " -o " + (d / "no-such-dir" / "o.exr").string());
  EXPECT_NE(r.status, 0);
  EXPECT_FALSE(fs::exists(o));
  EXPECT_EQ(filesIn(d), 1u);  // only bad.json
}

TEST(Cli, FailedRunLeavesOldOutputIntact) {
  const auto d = tempDir();
  const std::string o = (d / "o.exr").string();
  const std::string cb = scenePath("cornell-box/cornell-box.json");
  ASSERT_EQ(run(cb + " --spp 1 --width 8 --height 8 -o " + o).status, 0);
  const std::string before = readText(o);
  EXPECT_NE(run(cb + " --sampler=bogus -o " + o).status, 0);
  writeText(d / "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 inf\nf 1 2 3\n");
  const CliRun r = run((d / "bad.obj").string() + " -o " + o);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("bad.obj:3:"), std::string::npos) << r.out;
  EXPECT_EQ(readText(o), before);
  // Library level: a write that fails (folder vanished) throws and creates nothing.
  Image img{2, 2, std::vector<float>(12, 0.5f), {}};
  EXPECT_THROW(writeExr((d / "gone" / "x.exr").string(), img, {}), std::runtime_error);
  EXPECT_FALSE(fs::exists(d / "gone"));
}

TEST(CliSlow, InterruptWritesPartialImage) {
  const auto d = tempDir();
  const std::string o = (d / "p.exr").string();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string scene = scenePath("cornell-box/cornell-box.json");
    ::execl(SPH_RENDER_EXE, SPH_RENDER_EXE, scene.c_str(), "--spp", "100000", "--threads", "1", "-o", o.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Wait until the render catches SIGINT (its handler is installed just before rendering), so a
  // loaded machine cannot deliver the signal during start-up; then let it render a little.
  const auto caught = [pid] {
    std::ifstream status("/proc/" + std::to_string(pid) + "/status");
    for (std::string line; std::getline(status, line);)
      if (line.rfind("SigCgt:", 0) == 0) return ((std::stoull(line.substr(7), nullptr, 16) >> (SIGINT - 1)) & 1) != 0;
    return false;
  };
  for (int i = 0; i < 6000 && !caught(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(caught()) << "render never installed its SIGINT handler";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(pid, SIGINT);
  int st = 0;
  ::waitpid(pid, &st, 0);
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 130);
  std::map<std::string, std::string> md;
  const Image img = readExr(o, &md);
  EXPECT_EQ(md["partial"], "true");
  EXPECT_EQ(img.width, 128);
  EXPECT_EQ(filesIn(d), 1u);
}

}  // namespace

namespace {

// The main job's comparison: RMSE against a reference and D(N) of the sampler's set; a reference
// that cannot be compared is an error before rendering, with nothing written.
TEST(Cli, ReferenceComparisonAndDiscrepancyLine) {
  const auto d = tempDir();
  const std::string o = (d / "o.exr").string();
  const std::string cb = scenePath("cornell-box/cornell-box.json");
  ASSERT_EQ(run(cb + " --spp 4 --width 8 --height 8 -o " + o).status, 0);
  // Against itself: RMSE exactly 0. quad-sep on the hemisphere has 12 slots, so N = 12 is scored.
  CliRun r = run(cb + " --spp 4 --width 8 --height 8 --sampler=quad-sep -o " + (d / "p.exr").string() +
                 " --reference " + (d / "p.exr").string());
  EXPECT_NE(r.status, 0) << "the reference does not exist yet";
  r = run(cb + " --spp 4 --width 8 --height 8 -o " + (d / "q.exr").string() + " --reference " + o);
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("RMSE vs " + o + ": 0 "), std::string::npos) << r.out;  // same seed, same image
  EXPECT_NE(r.out.find("D(N): cosine/pcg32, N = 4, hemisphere:"), std::string::npos) << r.out;
  r = run(cb + " --spp 4 --sampler=quad-sep --width 8 --height 8 -o " + (d / "s.exr").string());
  EXPECT_NE(r.out.find("D(N): quad-sep/pcg32, N = 12 (smallest full set >= spp), hemisphere:"), std::string::npos)
      << r.out;
  // Wrong size: an error naming both sizes, no output.
  r = run(cb + " --spp 1 --width 16 --height 8 -o " + (d / "t.exr").string() + " --reference " + o);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("image is 8x8, the render is 16x8"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "t.exr"));
}

}  // namespace

namespace {

// The command line's defaults are the stratified sobol-owen path sampler, pcg32 and solid-angle
// light sampling; naming the
// library's settings (independent, mt19937, area) gives its golden image bit for bit (the golden
// hash of the library's defaults in image-hashes.txt, Cornell box, mis, cosine x mt19937, 20x12,
// 5 spp, seed 3).
TEST(Cli, DefaultsAreSobolOwenPcg32SolidAngleAndIndependentGivesTheGoldenImage) {
  const auto d = tempDir();
  const std::string cb = scenePath("cornell-box/cornell-box.json");
  const std::string args = " --width 20 --height 12 --spp 5 --seed 3 --threads 2";
  ASSERT_EQ(run(cb + args + " -o " + (d / "default.exr").string()).status, 0);
  std::map<std::string, std::string> md;
  const Image def = readExr((d / "default.exr").string(), &md);
  EXPECT_EQ(md["pathSampler"], "sobol-owen");
  EXPECT_EQ(md["rng"], "pcg32");
  EXPECT_EQ(md["sampler"], "cosine");
  EXPECT_EQ(md["lightSampling"], "solid-angle");
  EXPECT_EQ(md["diffusePoints"], "generator");
  const CliRun r = run(cb + args + " --path-sampler independent --rng mt19937 --light-sampling area -o " + (d / "old.exr").string());
  ASSERT_EQ(r.status, 0) << r.out;
  const Image old = readExr((d / "old.exr").string());
  std::ifstream in(std::string(SPH_SOURCE_DIR) + "/tests/renderer/image-hashes.txt");
  std::string expected;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("cornell-box/cornell-box.json mis cosine mt19937 ", 0) == 0) expected = line.substr(48, 16);
  ASSERT_EQ(expected.size(), 16u);
  char got[17];
  std::snprintf(got, sizeof got, "%016llx", (unsigned long long)floatHash(old.rgb));
  EXPECT_EQ(got, expected);
  EXPECT_NE(floatHash(def.rgb), floatHash(old.rgb));
}

}  // namespace
}  // namespace sph::test::renderer
