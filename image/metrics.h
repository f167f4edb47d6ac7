// Error metrics of an image against a reference. Every metric runs over all pixels and all three
// channels, so RMSE here equals OpenImageIO's ImageBufAlgo::compare().rms_error on the same pair
// (a test checks this).
#pragma once
#include "image/image.h"

namespace sph::image {

// ε of the relative MSE, mean((x − ref)² / (ref² + ε)). 0.01 is the value common in the
// denoising literature (e.g. Rousselle et al. 2011); it keeps near-black pixels from dominating.
inline constexpr double kRelMseEpsilon = 1e-2;

// Throw std::invalid_argument naming both images when their sizes differ or a buffer does not
// hold width·height·3 values.
void checkSameSize(const Image& a, const Image& ref);
// Throw std::invalid_argument naming the image, the first non-finite pixel (x, y, channel) and
// the count of non-finite values.
void checkFinite(const Image& img);

double mse(const Image& a, const Image& ref);
double rmse(const Image& a, const Image& ref);
double relMse(const Image& a, const Image& ref, double eps = kRelMseEpsilon);
// Mean of all values (all channels).
double meanValue(const Image& a);

}  // namespace sph::image
