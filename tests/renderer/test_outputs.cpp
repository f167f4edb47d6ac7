// `render` outputs: no output overwrites an input or another output (also through symlinks), all
// outputs are written or none, stale temporaries of killed runs are removed, a --reference is
// checked from its header and must be an EXR.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

#include "tests/renderer/test_support.h"
#include "image/image.h"

namespace sph::test::renderer {
using namespace sph::render;
using sph::render::render;  // the function, not the namespace
namespace {

namespace fs = std::filesystem;

using RenderRun = CommandResult;

RenderRun render(const std::string& args) {
  return runCommand(std::string(SPH_RENDER_EXE) + " " + scenePath("cornell-box/cornell-box.json") +
                    " --spp 1 --width 8 --height 6 --threads 2 " + args + " 2>&1");
}

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

bool noTemporaries(const fs::path& d) {
  for (const auto& e : fs::directory_iterator(d))
    if (e.path().filename().string().find(".tmp") != std::string::npos) return false;
  return true;
}

TEST(RenderOutputs, AnOutputOnTheReferenceIsRefusedAndTheReferenceKept) {
  const auto d = tempDir();
  const std::string R = (d / "R.exr").string();
  ASSERT_EQ(render("-o " + R).status, 0);
  fs::create_symlink(R, d / "link.exr");
  fs::create_directories(d / "sub");
  const std::string before = bytes(R);
  for (const std::string& o : {R, (d / "link.exr").string(), (d / "sub" / ".." / "R.exr").string()}) {
    const RenderRun r = render("-o " + o + " --reference " + R);
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find("same file"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("--reference"), std::string::npos) << r.out;
  }
  // --variance or --preview may not be the reference either.
  EXPECT_EQ(render("-o " + (d / "a.exr").string() + " --variance " + R + " --reference " + R).status, 1);
  EXPECT_EQ(bytes(R), before);
  EXPECT_FALSE(fs::exists(d / "a.exr"));
}

TEST(RenderOutputs, TwoOutputsOnOneFileAreRefused) {
  const auto d = tempDir();
  const std::string S = (d / "S.exr").string();
  const RenderRun r = render("-o " + S + " --variance " + (d / "." / "S.exr").string());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("--variance"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("same file"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(S));
}

TEST(RenderOutputs, OneUnwritableOutputLeavesTheOthersUntouched) {
  const auto d = tempDir();
  const fs::path good = d / "good.exr", var = d / "var.exr";
  ASSERT_EQ(render("-o " + good.string() + " --variance " + var.string()).status, 0);
  const std::string g = bytes(good), v = bytes(var);
  // /proc accepts no new files: the preview fails after the EXRs are written to their temporaries.
  const RenderRun r = render("--seed 7 -o " + good.string() + " --variance " + var.string() + " --preview /proc/p.png");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("p.png"), std::string::npos) << r.out;
  EXPECT_EQ(bytes(good), g);
  EXPECT_EQ(bytes(var), v);
  EXPECT_TRUE(noTemporaries(d));
}

TEST(RenderOutputs, StaleTemporariesOfKilledRunsAreRemoved) {
  const auto d = tempDir();
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  ::waitpid(dead, nullptr, 0);
  const fs::path stale = d / (".out.tmp" + std::to_string(dead) + ".exr");
  writeText(stale, "left by a killed run");
  ASSERT_EQ(render("-o " + (d / "out.exr").string()).status, 0);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(noTemporaries(d));
}

TEST(RenderOutputs, APngReferenceIsAnErrorNamingTheParameter) {
  const auto d = tempDir();
  const std::string png = (d / "ref.png").string();
  ASSERT_EQ(render("-o " + (d / "a.exr").string() + " --preview " + png).status, 0);
  const RenderRun r = render("-o " + (d / "b.exr").string() + " --reference " + png);
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("--reference " + png + ": not an OpenEXR file"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "b.exr"));
}

TEST(RenderOutputs, TheReferenceSizeIsCheckedFromItsHeader) {
  // A reference of the wrong size whose pixel data is cut off: the size error comes from the
  // header, before any decoding (which would fail differently).
  const auto d = tempDir();
  sph::image::Image big{64, 48, std::vector<float>(64 * 48 * 3, 0.25f), ""};
  for (size_t i = 0; i < big.rgb.size(); ++i) big.rgb[i] = float(i % 97) / 97.0f;
  sph::image::writeExr((d / "big.exr").string(), big, {});
  const std::string all = bytes(d / "big.exr");
  std::ofstream(d / "cut.exr", std::ios::binary) << all.substr(0, all.size() / 2);
  const RenderRun r = render("-o " + (d / "a.exr").string() + " --reference " + (d / "cut.exr").string());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("64x48, the render is 8x6"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "a.exr"));
  // The same cut file at the right size fails at decoding, naming the parameter and the file.
  sph::image::Image ok{8, 6, std::vector<float>(8 * 6 * 3), ""};
  for (size_t i = 0; i < ok.rgb.size(); ++i) ok.rgb[i] = float(i % 13) / 13.0f;
  sph::image::writeExr((d / "ok.exr").string(), ok, {});
  const std::string small = bytes(d / "ok.exr");
  std::ofstream(d / "okcut.exr", std::ios::binary) << small.substr(0, small.size() - 40);
  const RenderRun r2 = render("-o " + (d / "a.exr").string() + " --reference " + (d / "okcut.exr").string());
  EXPECT_EQ(r2.status, 1) << r2.out;
  EXPECT_NE(r2.out.find("--reference " + (d / "okcut.exr").string()), std::string::npos) << r2.out;
  // And a good one is compared.
  const RenderRun r3 = render("-o " + (d / "a.exr").string() + " --reference " + (d / "ok.exr").string());
  EXPECT_EQ(r3.status, 0) << r3.out;
  EXPECT_NE(r3.out.find("RMSE vs"), std::string::npos) << r3.out;
}

TEST(RenderOutputs, AnOutputFolderThatIsAFileOrADirectoryAsOutputIsAnError) {
  const auto d = tempDir();
  fs::create_directories(d / "dir.exr");
  const RenderRun r = render("-o " + (d / "dir.exr").string());
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("is a directory"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::is_empty(d / "dir.exr"));
  EXPECT_TRUE(noTemporaries(d));
}

}  // namespace
}  // namespace sph::test::renderer
