// Randomised spherical Fibonacci point sets (Swinbank & Purser 2006; Marques et al. 2013):
// slot s of an N-point set sits at z = 1 - 2(s + v)/N (sphere; 1 - (s + v)/N on the hemisphere),
// phi = 2 pi (frac(s / golden ratio) + u), with one (u, v) per set. With (u, v) uniform and a
// uniform slot offset every sample is uniform on the domain, so the set is unbiased for rendering;
// the lattice keeps D(N) ~ 0.255 N^{-3/4} (measured with the discrepancy engine; N^{-3/4} is the
// optimal order of the spherical-cap discrepancy, Beck 1984).
#include <algorithm>
#include <cmath>
#include <numbers>

#include "samplers/method.h"
#include "samplers/trig.h"

namespace sph {
namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kInvGolden = 0.6180339887498948482;  // 1 / golden ratio

class Fibonacci final : public Method {
 public:
  std::string_view name() const override { return "fibonacci"; }
  std::string_view summary() const override {
    return "randomised spherical Fibonacci lattice: N slots in z, golden-angle azimuths, one (u, v) shift per set";
  }
  int slots(Domain, int n) const override { return std::max(n, 1); }
  int cells(Domain, int) const override { return 1; }
  int cellOfSlot(int, Domain, int) const override { return 0; }
  bool inCell(int cell, Vec3 w, Domain d, int) const override {
    return cell == 0 && (d == Domain::Sphere || w.z >= -1e-12);
  }
  Vec3 map(int slot, Point2 uv, Domain d, int n) const override {
    n = std::max(n, 1);
    const double t = (slot + std::clamp(uv.v, 0.0, 1.0)) / n;  // in [0, 1]
    const double z = d == Domain::Sphere ? 1 - 2 * t : 1 - t;
    const double r = std::sqrt(std::max(0.0, (1 - z) * (1 + z)));
    const double frac = std::fmod(slot * kInvGolden, 1.0);
    const SinCos sc = sinCosPi(2 * (frac + uv.u));  // phi = 2 pi (frac + u)
    return {r * sc.c, r * sc.s, z};
  }
  int slotOf(int i, int n, Domain d, int slotOffset, Fill) const override { return (i + slotOffset) % slots(d, n); }
  Vec3 setSample(int i, int n, Domain d, std::span<const Point2> pts, int slotOffset, Fill fill) const override {
    return map(slotOf(i, n, d, slotOffset, fill), pts[0], d, n);
  }
  double pdf(Vec3 w, Domain d) const override {
    if (d == Domain::Hemisphere) return w.z >= 0 ? 1 / (2 * kPi) : 0.0;
    return 1 / (4 * kPi);
  }
  std::optional<SlotUv> invert(Vec3 w, Domain d, int n) const override {
    if (d == Domain::Hemisphere && w.z < 0) return std::nullopt;
    n = std::max(n, 1);
    const double t = d == Domain::Sphere ? (1 - w.z) / 2 : 1 - w.z;
    const double st = std::clamp(t * n, 0.0, double(n));
    const int slot = std::min(int(st), n - 1);
    double phi = std::atan2(w.y, w.x) / (2 * kPi);
    double u = phi - std::fmod(slot * kInvGolden, 1.0);
    u -= std::floor(u);
    return SlotUv{slot, {u, std::clamp(st - slot, 0.0, 1.0)}};
  }
  bool uniform() const override { return true; }
};
}  // namespace

const Method& method_fibonacci() {
  static const Fibonacci m;
  return m;
}
}  // namespace sph
