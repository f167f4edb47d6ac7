// `convergence` never overwrites what it reads: a supplied reference or variance where the study
// writes its own files is refused before anything is rendered; a reference is checked from its
// EXR header (a PNG is refused by name).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "image/image.h"

namespace fs = std::filesystem;

namespace {

struct Result {
  int code;
  std::string output;
};

Result run(const std::string& args) {
  const std::string cmd = std::string(CONVERGENCE_EXE) + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return {-1, "popen failed"};
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int st = ::pclose(p);
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

class ConvergenceOutputs : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() / ("sph_conv_out_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir / "out" / "runs");
    std::ofstream(dir / "box.obj") << "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nf 1 3 2\nf 1 4 3\n";
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string common() const {
    return (dir / "box.obj").string() + " --width 8 --height 6 --max-depth 2 --no-plots --samplers cosine --rngs "
                                        "mt19937 --spp 1 --seeds 2 --out " +
           (dir / "out").string();
  }
  std::string ref(const fs::path& p) const {
    sph::image::writeExr(p.string(), {8, 6, std::vector<float>(8 * 6 * 3, 0.5f), ""}, {});
    return p.string();
  }
};

}  // namespace

TEST_F(ConvergenceOutputs, AReferenceWhereTheStudyWritesIsRefused) {
  for (const fs::path& p : {dir / "out" / "runs" / "r.exr", dir / "out" / "reference" / "r.exr"}) {
    fs::create_directories(p.parent_path());
    const std::string before = ref(p);
    const Result r = run(common() + " --reference " + p.string());
    EXPECT_EQ(r.code, 2) << r.output;
    EXPECT_NE(r.output.find("where the study writes"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out" / "runs.csv"));
  }
  // The study's own CSV as a reference variance, spelled through "runs/..".
  std::ofstream(dir / "out" / "summary.csv") << "x\n";
  const Result r = run(common() + " --reference " + ref(dir / "ok.exr") + " --reference-variance " +
                       (dir / "out" / "runs" / ".." / "summary.csv").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("same file"), std::string::npos) << r.output;
}

TEST_F(ConvergenceOutputs, APngReferenceIsRefusedNamingIt) {
  const std::string png = (dir / "ref.png").string();
  sph::image::writePng(png, {8, 6, std::vector<float>(8 * 6 * 3, 0.5f), ""});
  const Result r = run(common() + " --reference " + png);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find(png + ": not an OpenEXR file"), std::string::npos) << r.output;
}
