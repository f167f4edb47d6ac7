// Statistical image comparison: a render against a stored reference with a per-pixel z-test
// that uses the reference's variance image (the variance of the reference's pixel mean), and
// optionally the test image's own variance, as Mitsuba 3's render tests do.
#pragma once
#include <string>
#include <vector>

#include "image/image.h"

namespace sph::imgcheck {

using image::Image;  // RGB float; the images are read with image::readExr

struct Options {
  double alpha = 0.01;   // per-pixel significance (Sidak-split over the compared channels)
  double minPass = 0.99;  // fraction of pixels that must pass
  // Lower bound of the test image's variance as this multiple of the reference variance (0 = none).
  // With K = reference spp / test spp it is the reference estimator's variance at the test's spp: a
  // low-spp render's own sample variance is too small exactly where its mean is too small (skewed
  // per-pixel distributions), which alone fails a few percent of pixels of a correct render.
  double testVarianceFloor = 0;
};

struct Result {
  int width = 0, height = 0, channels = 3;
  long long pixels = 0, passed = 0;
  double zCritical = 0;  // |z| above this fails a channel
  double maxAbsZ = 0;
  std::vector<float> absZ;  // per pixel, the largest |z| over channels
  double passFraction() const { return pixels ? double(passed) / double(pixels) : 0.0; }
  bool ok = false;
};

// Throws std::invalid_argument for bad input: size mismatch, NaN/Inf in any image (naming the
// image and its first such pixel), negative variance.
Result compare(const Image& test, const Image& reference, const Image& referenceVariance,
               const Image* testVariance, const Options& options);

// Heat map: passing pixels as dimmed reference luminance, failing ones red to yellow by |z|.
// Display values (write with image::PngTransfer::Direct).
Image heatmap(const Result& r, const Image& reference);
// Writes the heat map as PNG (display values) or EXR, by the extension of `path`, atomically;
// throws std::invalid_argument for another extension.
void writeHeatmap(const std::string& path, const Image& heat);
void checkHeatmapPath(const std::string& path);  // the extension test alone, before any work

}  // namespace sph::imgcheck
