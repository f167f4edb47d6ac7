// Statistical image comparison: a render against a stored reference with a per-pixel z-test
// that uses the reference's variance image (the variance of the reference's pixel mean), and
// optionally the test image's own variance, as Mitsuba 3's render tests do.
#pragma once
#include <string>
#include <vector>

namespace sph::imgcheck {

struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;  // interleaved, row-major
  float at(int x, int y, int c) const { return pixels[(size_t(y) * width + x) * channels + c]; }
};

// Reads any OIIO-readable image as float; throws std::runtime_error naming the file.
Image readImage(const std::string& path);
void writeImage(const std::string& path, const Image& img);  // EXR as float, PNG etc. as 8-bit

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
  int width = 0, height = 0, channels = 0;  // compared channels (up to 3)
  long long pixels = 0, passed = 0;
  double zCritical = 0;  // |z| above this fails a channel
  double maxAbsZ = 0;
  std::vector<float> absZ;  // per pixel, the largest |z| over channels (inf for NaN in test)
  double passFraction() const { return pixels ? double(passed) / double(pixels) : 0.0; }
  bool ok = false;
};

// Throws std::invalid_argument for bad input: size or channel mismatch, NaN/Inf in the
// reference or a variance image, negative variance.
Result compare(const Image& test, const Image& reference, const Image& referenceVariance,
               const Image* testVariance, const Options& options);

// Heat map: passing pixels as dimmed reference luminance, failing ones red to yellow by |z|.
Image heatmap(const Result& r, const Image& reference);

}  // namespace sph::imgcheck
