// imgcheck: statistical comparison of a render against a stored reference (see imgcheck.h).
// Exit 0: the fraction of passing pixels is >= --min-pass; 1: it is not; 2: bad input.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "common/files.h"
#include "tools/imgcheck/imgcheck.h"

int main(int argc, char** argv) {
  CLI::App app{"Per-pixel z-test of a render against a reference with a variance image"};
  std::string test, ref, refVar, testVar, heat;
  sph::imgcheck::Options o;
  app.add_option("test", test, "rendered image (EXR)")->required();
  app.add_option("--reference", ref, "reference image (EXR)")->required();
  app.add_option("--variance", refVar, "variance of the reference's pixel means (EXR)")->required();
  app.add_option("--test-variance", testVar, "variance of the test image's pixel means (EXR)");
  app.add_option("--alpha", o.alpha, "per-pixel significance (default 0.01)");
  app.add_option("--min-pass", o.minPass, "fraction of pixels that must pass (default 0.99)");
  app.add_option("--test-variance-floor", o.testVarianceFloor,
                 "use at least K x the reference variance as the test variance (K = reference spp / test spp)");
  app.add_option("--heatmap", heat, "write a heat map of failing pixels (.png, or .exr)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    using namespace sph::imgcheck;
    if (!heat.empty()) {
      checkHeatmapPath(heat);
      sph::checkOutputPath("--heatmap", heat);
      sph::checkNoAliasing({{"test image", test}, {"--reference", ref}, {"--variance", refVar}, {"--test-variance", testVar}},
                           {{"--heatmap", heat}});
    }
    const Image t = sph::image::readExr(test), r = sph::image::readExr(ref), rv = sph::image::readExr(refVar);
    Image tv;
    if (!testVar.empty()) tv = sph::image::readExr(testVar);
    const Result res = compare(t, r, rv, testVar.empty() ? nullptr : &tv, o);
    std::printf("imgcheck: %lld of %lld pixels pass (%.4f; need %.4f), |z| threshold %.3f (alpha %.3g per pixel, %d "
                "channels), max |z| %.3g -> %s\n",
                res.passed, res.pixels, res.passFraction(), o.minPass, res.zCritical, o.alpha, res.channels,
                res.maxAbsZ, res.ok ? "PASS" : "FAIL");
    if (!heat.empty()) {
      writeHeatmap(heat, heatmap(res, r));
      std::printf("imgcheck: heat map written to %s\n", heat.c_str());
    }
    return res.ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "imgcheck: error: %s\n", e.what());
    return 2;
  }
}
