// imgcheck on synthetic images: identical and noise-consistent renders pass, an offset of many
// standard deviations fails (with a heat map), and bad input exits 2 with a clear message.
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "tools/imgcheck/imgcheck.h"

namespace sph::test::imgcheck {
namespace fs = std::filesystem;
using sph::imgcheck::Image;

namespace {

Image constant(int w, int h, float v) {
  Image img;
  img.width = w, img.height = h;
  img.rgb.assign(size_t(w) * h * 3, v);
  return img;
}

// A smooth synthetic "render" so pixels differ from each other.
Image gradient(int w, int h) {
  Image img = constant(w, h, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) img.rgb[(size_t(y) * w + x) * 3 + c] = 0.2f + 0.01f * x + 0.02f * y + 0.1f * c;
  return img;
}

struct ToolRun {
  int code;
  std::string out;
};

class ImgcheckTool : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("imgcheck-test-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string put(const std::string& name, const Image& img) {
    const std::string p = (dir / name).string();
    sph::image::writeExr(p, img, {});
    return p;
  }
  ToolRun run(const std::string& args) {
    const std::string log = (dir / "log.txt").string();
    const int st = std::system((std::string(IMGCHECK_EXE) + " " + args + " > " + log + " 2>&1").c_str());
    std::ifstream f(log);
    std::stringstream ss;
    ss << f.rdbuf();
    return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, ss.str()};
  }
};

TEST_F(ImgcheckTool, IdenticalImagesPass) {
  const auto ref = put("ref.exr", gradient(64, 48)), var = put("var.exr", constant(64, 48, 1e-4f));
  const ToolRun r = run(ref + " --reference " + ref + " --variance " + var);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("3072 of 3072 pixels pass"), std::string::npos) << r.out;
}

TEST_F(ImgcheckTool, NoiseConsistentWithTheVariancePassesAtTheNominalRate) {
  // Test = reference + N(0, var): each pixel fails with probability alpha = 0.01, so about 1%
  // of the 4096 pixels fail (sd of the fraction 0.0016); require 0.98..1 and --min-pass 0.97.
  const float var = 0.01f;
  Image ref = gradient(64, 64), test = ref;
  std::mt19937_64 rng(3);
  std::normal_distribution<float> n(0, std::sqrt(var));
  for (float& v : test.rgb) v += n(rng);
  const ToolRun r = run(put("t.exr", test) + " --reference " + put("ref.exr", ref) + " --variance " +
                    put("var.exr", constant(64, 64, var)) + " --min-pass 0.97");
  EXPECT_EQ(r.code, 0) << r.out;
  const auto c = sph::imgcheck::compare(test, ref, constant(64, 64, var), nullptr, {});
  EXPECT_GT(c.passFraction(), 0.98);
  EXPECT_LT(c.passFraction(), 1.0);
}

TEST_F(ImgcheckTool, TestVarianceIsAdded) {
  // Offset of 3 reference sigmas: fails alone, passes once the test's own equal variance is added
  // (|z| = 3 / sqrt(2) = 2.12 < 2.94, the threshold for alpha = 0.01 over 3 channels).
  const float var = 0.01f;
  Image ref = gradient(16, 16), test = ref;
  for (float& v : test.rgb) v += 3 * std::sqrt(var);
  const auto t = put("t.exr", test), rf = put("ref.exr", ref), rv = put("var.exr", constant(16, 16, var));
  EXPECT_EQ(run(t + " --reference " + rf + " --variance " + rv).code, 1);
  EXPECT_EQ(run(t + " --reference " + rf + " --variance " + rv + " --test-variance " + rv).code, 0);
}

// The default floor is the reference estimator's variance at the test's spp, from the renders'
// sph:spp (4096 / 64 = 64): a test whose own variance is underestimated (here 0) but whose noise is
// that of a 64-spp render passes without being told K, as a correct low-spp render must.
TEST_F(ImgcheckTool, DefaultVarianceFloorComesFromTheImagesSpp) {
  const float refVar = 1e-4f;  // variance of the 4096-spp reference's mean
  Image ref = gradient(64, 64), test = ref;
  std::mt19937_64 rng(5);
  std::normal_distribution<float> n(0, std::sqrt(64 * refVar));
  for (float& v : test.rgb) v += n(rng);
  const std::string rf = (dir / "ref.exr").string(), t = (dir / "t.exr").string(), rv = put("var.exr", constant(64, 64, refVar));
  sph::image::writeExr(rf, ref, {{"spp", "4096"}});
  sph::image::writeExr(t, test, {{"spp", "64"}});
  ToolRun r = run(t + " --reference " + rf + " --variance " + rv);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("test variance floor 64 x the reference variance (reference 4096 spp / test 64 spp)"),
            std::string::npos) << r.out;
  // Told no floor, the same images fail; without sph:spp there is none.
  EXPECT_EQ(run(t + " --reference " + rf + " --variance " + rv + " --test-variance-floor 0").code, 1);
  sph::image::writeExr(t, test, {});
  r = run(t + " --reference " + rf + " --variance " + rv);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("test variance floor 0 x the reference variance (none: an image without sph:spp)"),
            std::string::npos) << r.out;
  EXPECT_EQ(run(t + " --reference " + rf + " --variance " + rv + " --test-variance-floor x").code, 2);
}

TEST_F(ImgcheckTool, OffsetByManySigmaFailsAndWritesAHeatMap) {
  Image ref = gradient(32, 32), test = ref;
  // 8 sigma brighter in the left half.
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 16; ++x) test.rgb[(size_t(y) * 32 + x) * 3 + 1] += 8 * 0.1f;
  const std::string heat = (dir / "fail.png").string();
  const ToolRun r = run(put("t.exr", test) + " --reference " + put("ref.exr", ref) + " --variance " +
                    put("var.exr", constant(32, 32, 0.01f)) + " --heatmap " + heat);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("512 of 1024 pixels pass"), std::string::npos) << r.out;
  ASSERT_TRUE(fs::exists(heat));
  const Image h = sph::image::readPng(heat);
  ASSERT_EQ(h.width, 32);
  EXPECT_GT(h.at(3, 3, 0), 0.99f);   // failing: red
  EXPECT_LT(h.at(3, 3, 2), 0.01f);
  EXPECT_LT(h.at(20, 3, 0), 0.5f);   // passing: dim grey
}

TEST_F(ImgcheckTool, NonFiniteTestPixelsAreAnErrorNamingTheFirst) {
  // An all-NaN render must never look like a perfect match ("max |z| 0").
  const Image ref = gradient(8, 8);
  for (float bad : {float(NAN), float(INFINITY), -float(INFINITY)}) {
    Image test = ref;
    test.rgb[(3 * 8 + 6) * 3 + 2] = bad;  // pixel (6, 3)
    test.rgb[(5 * 8 + 1) * 3 + 0] = bad;
    const ToolRun r = run(put("t.exr", test) + " --reference " + put("ref.exr", ref) + " --variance " +
                      put("var.exr", constant(8, 8, 0.01f)) + " --min-pass 0");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("test image"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("(6, 3)"), std::string::npos) << r.out;
  }
  Image allNan = constant(8, 8, NAN);
  EXPECT_EQ(run(put("n.exr", allNan) + " --reference " + put("ref.exr", ref) + " --variance " +
                put("var.exr", constant(8, 8, 0.01f)) + " --min-pass 0")
                .code,
            2);
}

TEST_F(ImgcheckTool, HeatMapOntoAnInputIsRefusedAndTheInputKept) {
  const auto t = put("t.exr", gradient(8, 8)), rf = put("ref.exr", gradient(8, 8)),
             v = put("var.exr", constant(8, 8, 0.01f));
  fs::create_directories(dir / "sub");
  fs::create_symlink(dir / "ref.exr", dir / "link.exr");
  const auto before = fs::file_size(rf);
  // Directly, through "sub/..", and through a symlink; any extension the heat map accepts.
  for (const std::string& heat : {rf, (dir / "sub" / ".." / "t.exr").string(), (dir / "link.exr").string(), v}) {
    const ToolRun r = run(t + " --reference " + rf + " --variance " + v + " --heatmap " + heat);
    EXPECT_EQ(r.code, 2) << heat << "\n" << r.out;
    EXPECT_NE(r.out.find("same file"), std::string::npos) << r.out;
  }
  EXPECT_EQ(fs::file_size(rf), before);
  EXPECT_EQ(sph::image::readExr(rf).rgb, gradient(8, 8).rgb);
  EXPECT_EQ(sph::image::readExr(t).rgb, gradient(8, 8).rgb);
  // A heat map in an unsupported format or a missing folder is an error before any work.
  EXPECT_EQ(run(t + " --reference " + rf + " --variance " + v + " --heatmap " + (dir / "h.tif").string()).code, 2);
  EXPECT_EQ(run(t + " --reference " + rf + " --variance " + v + " --heatmap " + (dir / "no" / "h.png").string()).code, 2);
}

TEST_F(ImgcheckTool, HeatMapAsExr) {
  Image ref = gradient(8, 8), test = ref;
  test.rgb[1] += 1.0f;
  const std::string heat = (dir / "h.exr").string();
  const ToolRun r = run(put("t.exr", test) + " --reference " + put("ref.exr", ref) + " --variance " +
                        put("var.exr", constant(8, 8, 0.01f)) + " --min-pass 0 --heatmap " + heat);
  EXPECT_EQ(r.code, 0) << r.out;
  const Image h = sph::image::readExr(heat);
  EXPECT_EQ(h.at(0, 0, 0), 1.0f);  // failing pixel: red
  EXPECT_LT(h.at(1, 0, 0), 0.5f);
}

TEST_F(ImgcheckTool, APngInputIsAnErrorNamingTheFile) {
  const auto v = put("var.exr", constant(8, 8, 0.01f));
  const std::string png = (dir / "t.png").string();
  sph::image::writePng(png, gradient(8, 8));
  const ToolRun r = run(png + " --reference " + v + " --variance " + v);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("t.png: not an OpenEXR file"), std::string::npos) << r.out;
}

TEST_F(ImgcheckTool, SizeMismatchIsAnError) {
  const ToolRun r = run(put("t.exr", gradient(16, 16)) + " --reference " + put("ref.exr", gradient(16, 8)) +
                    " --variance " + put("var.exr", constant(16, 8, 0.01f)));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("size mismatch"), std::string::npos) << r.out;
}

TEST_F(ImgcheckTool, MissingFileIsAnError) {
  const auto v = put("var.exr", constant(8, 8, 0.01f));
  const ToolRun r = run((dir / "nope.exr").string() + " --reference " + v + " --variance " + v);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("nope.exr"), std::string::npos) << r.out;
}

TEST_F(ImgcheckTool, NaNInTheReferenceIsAnError) {
  Image ref = gradient(8, 8);
  ref.rgb[5 * 3 + 1] = NAN;
  const ToolRun r = run(put("t.exr", gradient(8, 8)) + " --reference " + put("ref.exr", ref) + " --variance " +
                    put("var.exr", constant(8, 8, 0.01f)));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("non-finite"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(5, 0)"), std::string::npos) << r.out;
}

TEST_F(ImgcheckTool, NegativeVarianceAndBadOptionsAreErrors) {
  const auto t = put("t.exr", gradient(8, 8));
  EXPECT_EQ(run(t + " --reference " + t + " --variance " + put("v.exr", constant(8, 8, -1))).code, 2);
  const auto v = put("v2.exr", constant(8, 8, 0.01f));
  EXPECT_EQ(run(t + " --reference " + t + " --variance " + v + " --alpha 0").code, 2);
  EXPECT_EQ(run(t + " --variance " + v).code, 2);  // --reference missing
}

}  // namespace
}  // namespace sph::test::imgcheck
