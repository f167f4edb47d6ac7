// Uniform sampling by the cylindrical equal-area map (Archimedes): z = 1 - v (hemisphere) or
// 1 - 2v (sphere), phi = 2 pi u. The textbook reference for an unbiased, unstratified sampler.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "samplers/method.h"
#include "samplers/trig.h"

namespace sph {
namespace {
constexpr double kPi = std::numbers::pi;

class Uniform final : public Method {
 public:
  std::string_view name() const override { return "uniform"; }
  std::string_view summary() const override {
    return "uniform (cylindrical equal-area map): z = 1 - v (hemisphere) or 1 - 2v (sphere), phi = 2 pi u";
  }
  int slots(Domain, int) const override { return 1; }
  bool inCell(int cell, Vec3 w, Domain d, int) const override {
    return cell == 0 && (d == Domain::Sphere || w.z >= -1e-12);
  }
  Vec3 map(int, Point2 uv, Domain d, int) const override {
    const double z = d == Domain::Sphere ? 1 - 2 * uv.v : 1 - uv.v;
    // sin(theta) = sqrt((1 - z)(1 + z)) keeps precision near the poles.
    const double r = std::sqrt(std::max(0.0, (1 - z) * (1 + z)));
    const SinCos sc = sinCosPi(2 * uv.u);  // phi = 2 pi u
    return {r * sc.c, r * sc.s, z};
  }
  double pdf(Vec3 w, Domain d) const override {
    if (d == Domain::Hemisphere) return w.z >= 0 ? 1 / (2 * kPi) : 0.0;
    return 1 / (4 * kPi);
  }
  std::optional<SlotUv> invert(Vec3 w, Domain d, int) const override {
    if (d == Domain::Hemisphere && w.z < 0) return std::nullopt;
    double phi = std::atan2(w.y, w.x);
    if (phi < 0) phi += 2 * kPi;
    const double v = d == Domain::Sphere ? (1 - w.z) / 2 : 1 - w.z;
    return SlotUv{0, {std::min(phi / (2 * kPi), 1.0), std::clamp(v, 0.0, 1.0)}};
  }
  bool uniform() const override { return true; }
};
}  // namespace

const Method& method_uniform() {
  static const Uniform m;
  return m;
}
}  // namespace sph
