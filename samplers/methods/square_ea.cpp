// Equal-area square-to-sphere maps: on the sphere Clarberg's octahedral map ("Fast Equal-Area
// Mapping of the (Hemi)Sphere using SIMD", JGT 13(3), 2008; the form in pbrt-v4), on the
// hemisphere the Shirley-Chiu concentric square-to-disk map (1997) lifted by Lambert's azimuthal
// equal-area projection, z = 1 - r^2. Both are continuous and low-distortion, so stratification
// of (u, v) (e.g. sobol-owen) carries over to the sphere.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "samplers/method.h"

namespace sph {
namespace {
constexpr double kPi = std::numbers::pi;

Point2 concentricDisk(Point2 uv) {
  const double a = 2 * uv.u - 1, b = 2 * uv.v - 1;
  if (a == 0 && b == 0) return {0, 0};
  double r, phi;
  if (std::fabs(a) > std::fabs(b)) {
    r = a, phi = kPi / 4 * (b / a);
  } else {
    r = b, phi = kPi / 2 - kPi / 4 * (a / b);
  }
  return {r * std::cos(phi), r * std::sin(phi)};
}

Point2 concentricInverse(double x, double y) {
  const double r = std::hypot(x, y);
  if (r == 0) return {0.5, 0.5};
  double a, b;
  if (std::fabs(x) >= std::fabs(y)) {
    const double s = x >= 0 ? 1 : -1;
    a = s * r;
    b = a * std::atan2(s * y, s * x) * 4 / kPi;
  } else {
    const double s = y >= 0 ? 1 : -1;
    b = s * r;
    a = b * (kPi / 2 - std::atan2(s * y, s * x)) * 4 / kPi;
  }
  return {std::clamp((a + 1) / 2, 0.0, 1.0), std::clamp((b + 1) / 2, 0.0, 1.0)};
}

class SquareEa final : public Method {
 public:
  std::string_view name() const override { return "square-ea"; }
  std::string_view summary() const override {
    return "equal-area square-to-sphere map (Clarberg 2008 octahedral; concentric + Lambert on the hemisphere)";
  }
  int slots(Domain, int) const override { return 1; }
  bool inCell(int cell, Vec3 w, Domain d, int) const override {
    return cell == 0 && (d == Domain::Sphere || w.z >= -1e-12);
  }
  Vec3 map(int, Point2 uv, Domain d, int) const override {
    uv.u = std::clamp(uv.u, 0.0, 1.0), uv.v = std::clamp(uv.v, 0.0, 1.0);
    if (d == Domain::Hemisphere) {
      const Point2 p = concentricDisk(uv);
      const double r2 = std::min(p.u * p.u + p.v * p.v, 1.0);
      const double s = std::sqrt(2 - r2);
      return normalize(Vec3{p.u * s, p.v * s, 1 - r2});
    }
    const double u = 2 * uv.u - 1, v = 2 * uv.v - 1;
    const double up = std::fabs(u), vp = std::fabs(v);
    const double sd = 1 - (up + vp), dd = std::fabs(sd), r = 1 - dd;
    const double phi = (r == 0 ? 1 : (vp - up) / r + 1) * kPi / 4;
    const double z = std::copysign(1 - r * r, sd);
    const double cphi = std::copysign(std::cos(phi), u), sphi = std::copysign(std::sin(phi), v);
    const double s = r * std::sqrt(std::max(0.0, 2 - r * r));
    return normalize(Vec3{cphi * s, sphi * s, z});
  }
  double pdf(Vec3 w, Domain d) const override {
    if (d == Domain::Hemisphere) return w.z >= 0 ? 1 / (2 * kPi) : 0.0;
    return 1 / (4 * kPi);
  }
  std::optional<SlotUv> invert(Vec3 w, Domain d, int) const override {
    if (d == Domain::Hemisphere) {
      if (w.z < 0) return std::nullopt;
      // r^2 = 1 - z = (x^2 + y^2) / (1 + z), and the disk point is the direction's xy / sqrt(2 - r^2).
      const double r2 = (w.x * w.x + w.y * w.y) / (1 + w.z);
      const double s = std::sqrt(2 - r2);
      return SlotUv{0, concentricInverse(w.x / s, w.y / s)};
    }
    const double az = std::fabs(w.z);
    const double r = std::sqrt((w.x * w.x + w.y * w.y) / (1 + az));  // sqrt(1 - |z|) without cancellation
    const double phi = std::atan2(std::fabs(w.y), std::fabs(w.x));
    const double diff = r * (phi * 4 / kPi - 1);
    const double sum = w.z >= 0 ? r : 2 - r;
    const double up = (sum - diff) / 2, vp = (sum + diff) / 2;
    const double u = std::copysign(up, w.x), v = std::copysign(vp, w.y);
    return SlotUv{0, {std::clamp((u + 1) / 2, 0.0, 1.0), std::clamp((v + 1) / 2, 0.0, 1.0)}};
  }
  bool uniform() const override { return true; }
};
}  // namespace

const Method& method_square_ea() {
  static const SquareEa m;
  return m;
}
}  // namespace sph
