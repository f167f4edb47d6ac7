#include "image/metrics.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace sph::image {
namespace {

std::string label(const Image& v) { return v.name.empty() ? std::string("<image>") : "'" + v.name + "'"; }

void checkBuffer(const Image& v) {
  if (v.width <= 0 || v.height <= 0)
    throw std::invalid_argument("image " + label(v) + " has no pixels (" + std::to_string(v.width) + "x" +
                                std::to_string(v.height) + ")");
  if (v.rgb.size() != v.values())
    throw std::invalid_argument("image " + label(v) + " holds " + std::to_string(v.rgb.size()) +
                                " values, expected " + std::to_string(v.values()) + " for " +
                                std::to_string(v.width) + "x" + std::to_string(v.height) + " RGB");
}

}  // namespace

void checkSameSize(const Image& a, const Image& ref) {
  checkBuffer(a);
  checkBuffer(ref);
  if (a.width != ref.width || a.height != ref.height) {
    std::ostringstream os;
    os << "image size mismatch: " << label(a) << " is " << a.width << "x" << a.height << " but reference "
       << label(ref) << " is " << ref.width << "x" << ref.height;
    throw std::invalid_argument(os.str());
  }
}

void checkFinite(const Image& img) {
  checkBuffer(img);
  size_t bad = 0, first = 0;
  for (size_t i = 0; i < img.rgb.size(); ++i)
    if (!std::isfinite(img.rgb[i])) {
      if (bad == 0) first = i;
      ++bad;
    }
  if (bad) {
    const size_t pixel = first / 3;
    std::ostringstream os;
    os << "image " << label(img) << " has " << bad << " non-finite value(s); first at pixel ("
       << pixel % size_t(img.width) << ", " << pixel / size_t(img.width) << ") channel " << "RGB"[first % 3]
       << " = " << img.rgb[first];
    throw std::invalid_argument(os.str());
  }
}

double mse(const Image& a, const Image& ref) {
  checkSameSize(a, ref);
  checkFinite(a);
  checkFinite(ref);
  // Kahan-free but in double: 3·10^6 values of float data keep ~1e-10 relative accuracy.
  double s = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) {
    const double d = double(a.rgb[i]) - double(ref.rgb[i]);
    s += d * d;
  }
  return s / double(a.rgb.size());
}

double rmse(const Image& a, const Image& ref) { return std::sqrt(mse(a, ref)); }

double relMse(const Image& a, const Image& ref, double eps) {
  if (!(eps > 0)) throw std::invalid_argument("relMse: epsilon must be > 0");
  checkSameSize(a, ref);
  checkFinite(a);
  checkFinite(ref);
  double s = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) {
    const double r = ref.rgb[i];
    const double d = double(a.rgb[i]) - r;
    s += d * d / (r * r + eps);
  }
  return s / double(a.rgb.size());
}

double meanValue(const Image& a) {
  checkBuffer(a);
  double s = 0;
  for (float v : a.rgb) s += v;
  return s / double(a.rgb.size());
}

}  // namespace sph::image
