// The `convergence` executable end to end on a tiny OBJ scene: bad references are clear errors
// with a non-zero exit, and a finished study run again renders nothing (resume).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "image/image.h"
#include "renderer/render.h"
#include "tests/support/support.h"

namespace sph::test::convergence {
namespace fs = std::filesystem;

namespace {

using Result = sph::test::support::CommandResult;
Result run(const std::string& args) { return sph::test::support::runCommand(std::string(CONVERGENCE_EXE) + " " + args + " 2>&1"); }

class ConvergenceCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sph_conv_cli_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // A diffuse floor quad and an emissive quad above it: enough for every code path of the study.
    std::ofstream(dir_ / "box.mtl") << "newmtl white\nKd 0.7 0.7 0.7\nnewmtl light\nKd 0 0 0\nKe 8 8 8\n";
    std::ofstream(dir_ / "box.obj") << "mtllib box.mtl\n"
                                       "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\n"
                                       "v -0.3 1 -0.3\nv 0.3 1 -0.3\nv 0.3 1 0.3\nv -0.3 1 0.3\n"
                                       "usemtl white\nf 1 3 2\nf 1 4 3\nusemtl light\nf 5 6 7\nf 5 7 8\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string scene() const { return (dir_ / "box.obj").string(); }
  std::string common() const {
    return scene() + " --width 8 --height 6 --max-depth 3 --no-plots --out " + (dir_ / "out").string();
  }
  void writeRef(const std::string& name, int w, int h, float fill) {
    sph::render::Image im{w, h, std::vector<float>(size_t(w) * h * 3, 0.5f), {}};
    im.rgb[3 * (1 * w + 2) + 1] = fill;
    sph::render::writeExr((dir_ / name).string(), im, {});
  }
  fs::path dir_;
};

size_t lines(const fs::path& p) {
  std::ifstream in(p);
  size_t n = 0;
  std::string l;
  while (std::getline(in, l)) ++n;
  return n;
}

}  // namespace

TEST_F(ConvergenceCli, ReferenceOfAnotherSizeIsAClearError) {
  writeRef("small.exr", 5, 7, 0.5f);
  const Result r = run(common() + " --samplers cosine --rngs mt19937 --spp 1 --seeds 2 --reference " +
                       (dir_ / "small.exr").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("is 5x7 but the study renders"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("8x6"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "runs.csv"));  // nothing rendered
}

TEST_F(ConvergenceCli, NaNInReferenceIsAClearError) {
  writeRef("nan.exr", 8, 6, std::numeric_limits<float>::quiet_NaN());
  const Result r = run(common() + " --samplers cosine --rngs mt19937 --spp 1 --seeds 2 --reference " +
                       (dir_ / "nan.exr").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("non-finite"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pixel (2, 1) channel G"), std::string::npos) << r.out;
}

TEST_F(ConvergenceCli, BadOptionsAreClearErrors) {
  Result r = run(common() + " --samplers no-such-method");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("quad-sep"), std::string::npos) << r.out;  // lists the valid names
  r = run(common() + " --spp 0");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("--spp"), std::string::npos) << r.out;
  r = run(common() + " --reference-seed 1 --seeds 4");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("--reference-seed"), std::string::npos) << r.out;
  // --reference takes exactly one value, so the scene after it stays a scene.
  r = run("--reference " + (dir_ / "absent.exr").string() + " " + common());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("cannot read reference"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("absent.exr"), std::string::npos) << r.out;
  r = run((dir_ / "missing.json").string() + " --out " + (dir_ / "out").string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("missing.json"), std::string::npos) << r.out;
}

TEST_F(ConvergenceCli, StudyRunsAndResumesWithoutRepeatingRuns) {
  const std::string args = common() + " --samplers cosine,quad-sep --rngs mt19937,halton --spp 1,4 --seeds 2 "
                                      "--reference-spp 64 --threads 1";
  const Result first = run(args);
  ASSERT_EQ(first.status, 0) << first.out;
  const fs::path out = dir_ / "out";
  EXPECT_EQ(lines(out / "runs.csv"), 1u + 2 * 2 * 2 * 2);
  EXPECT_TRUE(fs::exists(out / "report.md"));
  EXPECT_TRUE(fs::exists(out / "summary.csv"));
  std::ifstream rep(out / "report.md");
  std::stringstream ss;
  ss << rep.rdbuf();
  EXPECT_NE(ss.str().find("## Scene `box`"), std::string::npos);
  const auto csvTime = fs::last_write_time(out / "runs.csv");

  const Result again = run(args);
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_NE(again.out.find("16 already in"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("0 to render"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find("cached reference"), std::string::npos) << again.out;
  EXPECT_EQ(lines(out / "runs.csv"), 17u);
  EXPECT_EQ(fs::last_write_time(out / "runs.csv"), csvTime);

  // One more seed: only the 8 new runs are rendered.
  const Result wider = run(common() + " --samplers cosine,quad-sep --rngs mt19937,halton --spp 1,4 --seeds 3 "
                                      "--reference-spp 64 --threads 1");
  ASSERT_EQ(wider.status, 0) << wider.out;
  EXPECT_NE(wider.out.find("8 to render"), std::string::npos) << wider.out;
  EXPECT_EQ(lines(out / "runs.csv"), 25u);
}

// The path settings of the study renders are part of the run keys: another --path-sampler renders
// its own runs (the reference, always independent, is reused), and the report names the settings.
TEST_F(ConvergenceCli, PathSamplerIsPartOfTheRunKeys) {
  const std::string args =
      common() + " --samplers cosine --rngs mt19937 --spp 1,4 --seeds 2 --reference-spp 64 --threads 1 --light-sampling area";
  const Result indep = run(args + " --path-sampler independent");
  ASSERT_EQ(indep.status, 0) << indep.out;
  const Result sobol = run(args + " --path-sampler sobol-owen");
  ASSERT_EQ(sobol.status, 0) << sobol.out;
  EXPECT_NE(sobol.out.find("4 runs planned, 0 already in"), std::string::npos) << sobol.out;
  EXPECT_NE(sobol.out.find("cached reference"), std::string::npos) << sobol.out;
  const fs::path out = dir_ / "out";
  EXPECT_EQ(lines(out / "runs.csv"), 9u);
  std::ifstream csv(out / "runs.csv");
  std::stringstream cs;
  cs << csv.rdbuf();
  EXPECT_NE(cs.str().find("+pathSampler=sobol-owen+lightSampling=area+diffusePoints=generator,"), std::string::npos)
      << cs.str();
  std::ifstream rep(out / "report.md");
  std::stringstream rs;
  rs << rep.rdbuf();
  EXPECT_NE(rs.str().find("path sampler `sobol-owen`, light sampling `area`, diffuse points `generator`"),
            std::string::npos);
  const Result again = run(args + " --path-sampler sobol-owen");
  ASSERT_EQ(again.status, 0) << again.out;
  EXPECT_NE(again.out.find("0 to render"), std::string::npos) << again.out;
  const Result bad = run(args + " --path-sampler hashed");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("--path-sampler"), std::string::npos) << bad.out;
}

// The study never overwrites what it reads: a supplied reference or variance where it writes its
// own files is refused before anything is rendered.
TEST_F(ConvergenceCli, AReferenceWhereTheStudyWritesIsRefused) {
  for (const fs::path& p : {dir_ / "out" / "runs" / "r.exr", dir_ / "out" / "reference" / "r.exr"}) {
    fs::create_directories(p.parent_path());
    writeRef(fs::relative(p, dir_).string(), 8, 6, 0.5f);
    const Result r = run(common() + " --samplers cosine --rngs mt19937 --spp 1 --seeds 2 --reference " + p.string());
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_NE(r.out.find("where the study writes"), std::string::npos) << r.out;
    EXPECT_FALSE(fs::exists(dir_ / "out" / "runs.csv"));
  }
  // The study's own CSV as a reference variance, spelled through "runs/..".
  std::ofstream(dir_ / "out" / "summary.csv") << "x\n";
  writeRef("ok.exr", 8, 6, 0.5f);
  const Result r = run(common() + " --samplers cosine --rngs mt19937 --spp 1 --seeds 2 --reference " +
                       (dir_ / "ok.exr").string() + " --reference-variance " +
                       (dir_ / "out" / "runs" / ".." / "summary.csv").string());
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("same file"), std::string::npos) << r.out;
}

TEST_F(ConvergenceCli, APngReferenceIsRefusedNamingIt) {
  const std::string png = (dir_ / "ref.png").string();
  sph::image::writePng(png, {8, 6, std::vector<float>(8 * 6 * 3, 0.5f), ""});
  const Result r = run(common() + " --samplers cosine --rngs mt19937 --spp 1 --seeds 2 --reference " + png);
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find(png + ": not an OpenEXR file"), std::string::npos) << r.out;
}

}  // namespace sph::test::convergence
