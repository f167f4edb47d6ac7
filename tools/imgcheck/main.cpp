// imgcheck: statistical comparison of a render against a stored reference (see imgcheck.h).
// Exit 0: the fraction of passing pixels is >= --min-pass; 1: it is not; 2: bad input.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "common/cli_app.h"
#include "common/files.h"
#include "common/memory.h"
#include "common/strings.h"
#include "tools/imgcheck/imgcheck.h"

namespace {

// Every input's header before any pixel is decoded: all of the test image's size, and their
// decoding within the memory limit, so a small file declaring a huge image costs nothing.
std::vector<sph::image::ExrHeader> checkHeaders(const std::vector<sph::PathParam>& inputs, uint64_t memoryLimit) {
  std::vector<sph::image::ExrHeader> headers;
  sph::MemoryEstimate mem;
  int w = 0, h = 0;
  for (const sph::PathParam& in : inputs) {
    if (in.path.empty()) continue;
    const sph::image::ExrHeader hd = [&] {
      try {
        return sph::image::readExrHeader(in.path);
      } catch (const std::exception& e) {
        throw std::runtime_error(in.param + ": " + e.what());
      }
    }();
    if (w == 0) w = hd.width, h = hd.height;
    if (hd.width != w || hd.height != h)
      throw std::runtime_error("size mismatch: " + in.param + " " + in.path + " is " + std::to_string(hd.width) + "x" +
                               std::to_string(hd.height) + ", the test image is " + std::to_string(w) + "x" +
                               std::to_string(h));
    // 12 B per pixel decoded, up to 24 B more while read (any pixel type converted to float).
    mem.add(in.param + " " + in.path + ", decoded", double(hd.width) * hd.height * 36.0);
    headers.push_back(hd);
  }
  mem.add("per-pixel |z| and the heat map", double(w) * h * 16.0);
  mem.check(memoryLimit, "this check");
  return headers;
}

// --test-variance-floor auto: K = reference spp / test spp from the renders' sph:spp, the
// reference estimator's variance at the test's spp (imgcheck.h), when both images say their spp
// and the test has fewer; else no floor. Returns K and says where it came from.
double autoVarianceFloor(const sph::image::ExrHeader& test, const sph::image::ExrHeader& ref, std::string& why) {
  const auto t = test.metadata.find("spp"), r = ref.metadata.find("spp");
  if (t == test.metadata.end() || r == ref.metadata.end()) {
    why = "none: an image without sph:spp";
    return 0;
  }
  double ts = 0, rs = 0;
  if (!sph::parseDouble(t->second, ts) || !sph::parseDouble(r->second, rs) || !(ts >= 1) || !(rs >= ts)) {
    why = "none: sph:spp " + t->second + " (test), " + r->second + " (reference)";
    return 0;
  }
  why = "reference " + r->second + " spp / test " + t->second + " spp";
  return rs / ts;
}

}  // namespace

int main(int argc, char** argv) try {
  CLI::App app{"Per-pixel z-test of a render against a reference with a variance image"};
  std::string test, ref, refVar, testVar, heat;
  sph::imgcheck::Options o;
  app.add_option("test", test, "rendered image (EXR)")->required();
  app.add_option("--reference", ref, "reference image (EXR)")->required();
  app.add_option("--variance", refVar, "variance of the reference's pixel means (EXR)")->required();
  app.add_option("--test-variance", testVar, "variance of the test image's pixel means (EXR)");
  app.add_option("--alpha", o.alpha, "per-pixel significance (default 0.01)");
  app.add_option("--min-pass", o.minPass, "fraction of pixels that must pass (default 0.99)");
  std::string floorText = "auto";
  app.add_option("--test-variance-floor", floorText,
                 "use at least K x the reference variance as the test variance: a number K, or auto = reference spp / "
                 "test spp from the images' sph:spp (0 without it)")
      ->capture_default_str();
  app.add_option("--heatmap", heat, "write a heat map of failing pixels (.png, or .exr)");
  std::string maxMemory = "auto";
  app.add_option("--max-memory", maxMemory,
                 "refuse images whose decoding needs more (bytes, or with K/M/G/T; auto = 3/4 of the machine's memory)")
      ->capture_default_str();
  if (const auto status = sph::parseCommandLine(app, argc, argv, 2)) return *status;
  try {
    using namespace sph::imgcheck;
    const std::vector<sph::PathParam> inputs{
        {"test image", test}, {"--reference", ref}, {"--variance", refVar}, {"--test-variance", testVar}};
    if (!heat.empty()) {
      checkHeatmapPath(heat);
      sph::checkOutputPath("--heatmap", heat);
      sph::checkNoAliasing(inputs, {{"--heatmap", heat}});
    }
    const auto headers = checkHeaders(inputs, sph::parseMemoryLimit(maxMemory, "--max-memory"));
    if (floorText == "auto") {
      std::string why;
      o.testVarianceFloor = autoVarianceFloor(headers[0], headers[1], why);
      std::printf("imgcheck: test variance floor %g x the reference variance (%s)\n", o.testVarianceFloor, why.c_str());
    } else if (!sph::parseDouble(floorText, o.testVarianceFloor)) {
      throw std::runtime_error("--test-variance-floor: expected auto or a number >= 0, got '" + floorText + "'");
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
} catch (const std::exception& e) {  // from declaring the options, before the run's own handlers
  std::fprintf(stderr, "imgcheck: error: %s\n", e.what());
  return 2;
}
