#include "tools/imgcheck/imgcheck.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <boost/math/special_functions/erf.hpp>

namespace sph::imgcheck {

namespace {
void checkFinite(const Image& img, const char* what, bool nonNegative) {
  for (size_t i = 0; i < img.rgb.size(); ++i) {
    const float v = img.rgb[i];
    const long long p = (long long)(i / 3);
    if (!std::isfinite(v))
      throw std::invalid_argument(std::string(what) + " has a non-finite value (" + std::to_string(v) + ") at pixel (" +
                                  std::to_string(p % img.width) + ", " + std::to_string(p / img.width) + ")");
    if (nonNegative && v < 0)
      throw std::invalid_argument(std::string(what) + " has a negative variance at pixel (" +
                                  std::to_string(p % img.width) + ", " + std::to_string(p / img.width) + ")");
  }
}
void checkSize(const Image& a, const Image& b, const char* what) {
  if (a.width != b.width || a.height != b.height)
    throw std::invalid_argument(std::string("size mismatch: ") + what + " is " + std::to_string(b.width) + "x" +
                                std::to_string(b.height) + ", the test image " + std::to_string(a.width) + "x" +
                                std::to_string(a.height));
}
}  // namespace

Result compare(const Image& test, const Image& ref, const Image& refVar, const Image* testVar, const Options& o) {
  if (!(o.alpha > 0 && o.alpha < 1)) throw std::invalid_argument("--alpha must be in (0, 1)");
  if (!(o.minPass >= 0 && o.minPass <= 1)) throw std::invalid_argument("--min-pass must be in [0, 1]");
  if (!(o.testVarianceFloor >= 0 && std::isfinite(o.testVarianceFloor)))
    throw std::invalid_argument("--test-variance-floor must be finite and >= 0");
  checkSize(test, ref, "the reference");
  checkSize(test, refVar, "the reference variance");
  if (testVar) checkSize(test, *testVar, "the test variance");
  const int c = 3;
  checkFinite(test, "the test image", false);
  checkFinite(ref, "the reference", false);
  checkFinite(refVar, "the reference variance", true);
  if (testVar) checkFinite(*testVar, "the test variance", true);

  Result r;
  r.width = test.width, r.height = test.height, r.channels = c;
  r.pixels = (long long)test.width * test.height;
  // Two-sided test per channel at the Sidak-split level, so a pixel's false-failure rate is alpha.
  const double alphaC = -std::expm1(std::log1p(-o.alpha) / c);
  r.zCritical = std::sqrt(2.0) * boost::math::erfc_inv(alphaC);
  r.absZ.assign(size_t(r.pixels), 0.0f);
  for (int y = 0; y < test.height; ++y)
    for (int x = 0; x < test.width; ++x) {
      double worst = 0;
      for (int k = 0; k < c; ++k) {
        const double t = test.at(x, y, k), m = ref.at(x, y, k);
        const double rv = refVar.at(x, y, k);
        double var = rv + std::max(testVar ? double(testVar->at(x, y, k)) : 0.0, o.testVarianceFloor * rv);
        // A floor for exactly-known pixels (zero variance, e.g. background): relative 1e-6.
        const double floorSd = 1e-6 * std::max(1.0, std::abs(m));
        var = std::max(var, floorSd * floorSd);
        const double z = std::abs(t - m) / std::sqrt(var);
        worst = std::max(worst, z);
      }
      r.absZ[size_t(y) * test.width + x] = float(worst);
      if (worst <= r.zCritical) ++r.passed;
      r.maxAbsZ = std::max(r.maxAbsZ, worst);
    }
  r.ok = r.passFraction() >= o.minPass;
  return r;
}

Image heatmap(const Result& r, const Image& ref) {
  Image h;
  h.width = r.width, h.height = r.height, h.name = "heat map";
  h.rgb.resize(h.values());
  for (int y = 0; y < h.height; ++y)
    for (int x = 0; x < h.width; ++x) {
      float* p = &h.rgb[(size_t(y) * h.width + x) * 3];
      const float z = r.absZ[size_t(y) * h.width + x];
      if (z <= r.zCritical) {
        double lum = 0;
        for (int k = 0; k < 3; ++k) lum += ref.at(x, y, k) / 3;
        const float g = float(0.35 * std::clamp(lum / (1 + lum), 0.0, 1.0));  // tone-mapped, dimmed
        p[0] = p[1] = p[2] = g;
      } else {
        // Red at the threshold, yellow at 4x the threshold or beyond.
        const float t = float(std::clamp((z / r.zCritical - 1) / 3, 0.0, 1.0));
        p[0] = 1, p[1] = t, p[2] = 0;
      }
    }
  return h;
}

void checkHeatmapPath(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext != ".png" && ext != ".exr")
    throw std::invalid_argument("--heatmap " + path + ": the file name must end in .png or .exr");
}

void writeHeatmap(const std::string& path, const Image& heat) {
  checkHeatmapPath(path);
  if (std::filesystem::path(path).extension() == ".png")
    image::writePng(path, heat, image::PngTransfer::Direct);
  else
    image::writeExr(path, heat, {{"content", "imgcheck heat map"}});
}

}  // namespace sph::imgcheck
