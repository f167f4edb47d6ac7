// The paper's cosine-weighted methods: cosine (phi = 2 pi u, theta = arcsin sqrt v), and the
// systematic and stratified n1 x n2 grids over (phi, sin^2 theta), whose cells have equal
// cosine-weighted measure. On the sphere, as the paper says, hemisphere points are distributed
// onto the sphere by inverting z: slots [0, H) are the upper hemisphere, [H, 2H) the mirrored lower.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "samplers/method.h"
#include "samplers/trig.h"

namespace sph {
namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kTol = 1e-12;

// n1 x n2 = m with n2 the largest divisor of m not above sqrt(m) (n1 >= n2: phi spans the larger
// range). For the paper's N = 96 * 2^k on the hemisphere: 96 = 12 x 8, 192 = 16 x 12, ...
struct Grid {
  int n1 = 1, n2 = 1;
  explicit Grid(int m) {
    m = std::max(m, 1);
    for (int d = int(std::sqrt(double(m))); d >= 1; --d)
      if (m % d == 0) {
        n2 = d;
        break;
      }
    n1 = m / n2;
  }
  int cells() const { return n1 * n2; }
};

enum class Kind { Cosine, Systematic, Stratified };

// Direction with azimuth pi * phiPi and sin^2(theta) = s2, upper (z >= 0) or mirrored.
Vec3 fromPhiS2(double phiPi, double s2, bool lower) {
  s2 = std::clamp(s2, 0.0, 1.0);
  const double r = std::sqrt(s2), z = std::sqrt(1 - s2);
  const SinCos sc = sinCosPi(phiPi);
  return {r * sc.c, r * sc.s, lower ? -z : z};
}

double azimuth(Vec3 w) {
  double phi = std::atan2(w.y, w.x);
  return phi < 0 ? phi + 2 * kPi : phi;
}

class CosineFamily final : public Method {
 public:
  CosineFamily(std::string_view name, std::string_view summary, Kind k) : name_(name), summary_(summary), kind_(k) {}
  std::string_view name() const override { return name_; }
  std::string_view summary() const override { return summary_; }

  int slots(Domain d, int n) const override {
    const int h = hemiSlots(d, n);
    return d == Domain::Sphere ? 2 * h : h;
  }
  bool inCell(int cell, Vec3 w, Domain d, int n) const override {
    const int h = hemiSlots(d, n);
    const bool lower = cell >= h;
    if (d == Domain::Hemisphere && lower) return false;
    if (lower ? w.z > kTol : w.z < -kTol) return false;
    if (kind_ == Kind::Cosine) return true;
    const Grid g(h);
    const int col = (cell % h) / g.n2, row = (cell % h) % g.n2;
    const double phi = azimuth(w), s2 = w.x * w.x + w.y * w.y;
    const double t1 = 2 * kPi / g.n1, t2 = 1.0 / g.n2;
    // The pole (s2 = 0) has every azimuth, so it belongs to every cell of the first row.
    // The seam phi = 2 pi = 0 closes the last column and opens the first.
    const bool phiOk = s2 <= kTol || (phi >= col * t1 - kTol && phi <= (col + 1) * t1 + kTol) ||
                       (col == 0 && phi >= 2 * kPi - kTol) || (col == g.n1 - 1 && phi <= kTol);
    return phiOk && s2 >= row * t2 - kTol && s2 <= (row + 1) * t2 + kTol;
  }
  Vec3 map(int slot, Point2 uv, Domain d, int n) const override {
    const int h = hemiSlots(d, n);
    const bool lower = slot >= h;
    if (kind_ == Kind::Cosine) return fromPhiS2(2 * uv.u, uv.v, lower);
    const Grid g(h);
    const int s = slot % h, col = s / g.n2, row = s % g.n2;
    // phi_i = t1 (u + i), theta_j = arcsin sqrt(t2 (v + j)): the paper's loops.
    return fromPhiS2(2.0 / g.n1 * (uv.u + col), (uv.v + row) / g.n2, lower);
  }
  int slotOf(int i, int n, Domain d, int slotOffset, Fill fill) const override {
    if (kind_ == Kind::Cosine) return Method::slotOf(i, n, d, slotOffset, fill);
    return (i + slotOffset) % slots(d, n);  // one sample per grid cell
  }
  Vec3 setSample(int i, int n, Domain d, std::span<const Point2> pts, int slotOffset, Fill fill) const override {
    if (kind_ == Kind::Cosine) return Method::setSample(i, n, d, pts, slotOffset, fill);
    const int slot = slotOf(i, n, d, slotOffset, fill);
    const int h = hemiSlots(d, n);
    // The mirrored half uses its own points (Independent) or mirrors the upper half (Symmetric).
    const bool ownPoints = slot >= h && fill == Fill::Independent;
    if (kind_ == Kind::Systematic)  // one (u, v) per hemisphere of the set
      return map(slot, pts[ownPoints && n > 1 ? 1 : 0], d, n);
    // Stratified: the paper draws u_i per column and v_j per row, so cell (i, j) takes (u_i, v_j).
    const Grid g(h);
    const int s = slot % h, col = s / g.n2, row = s % g.n2;
    const int base = ownPoints ? n / 2 : 0;
    return map(slot, {pts[base + col].u, pts[base + row].v}, d, n);
  }
  double pdf(Vec3 w, Domain d) const override {
    if (d == Domain::Hemisphere) return w.z > 0 ? w.z / kPi : 0.0;
    return std::fabs(w.z) / (2 * kPi);
  }
  std::optional<SlotUv> invert(Vec3 w, Domain d, int n) const override {
    if (d == Domain::Hemisphere && w.z < 0) return std::nullopt;
    const int h = hemiSlots(d, n);
    const int half = w.z < 0 ? h : 0;
    const double phi = azimuth(w), s2 = std::min(w.x * w.x + w.y * w.y, 1.0);
    if (kind_ == Kind::Cosine) return SlotUv{half, {phi / (2 * kPi), s2}};
    const Grid g(h);
    const double a = phi / (2 * kPi) * g.n1, b = s2 * g.n2;
    const int col = std::min(int(a), g.n1 - 1), row = std::min(int(b), g.n2 - 1);
    return SlotUv{half + col * g.n2 + row, {std::clamp(a - col, 0.0, 1.0), std::clamp(b - row, 0.0, 1.0)}};
  }
  bool uniform() const override { return false; }
  std::string validSizes(Domain d) const override {
    if (kind_ == Kind::Cosine)
      return d == Domain::Sphere ? "N a positive even number (half the points mirrored to z < 0)" : "any N >= 1";
    return d == Domain::Sphere ? "N a positive even number (an n1 x n2 grid of N/2 cells per hemisphere)"
                               : "any N >= 1 (an n1 x n2 = N grid, n2 the largest divisor <= sqrt N)";
  }

 private:
  int hemiSlots(Domain d, int n) const {
    if (kind_ == Kind::Cosine) return 1;
    return Grid(d == Domain::Sphere ? std::max(n / 2, 1) : n).cells();
  }
  std::string_view name_, summary_;
  Kind kind_;
};
}  // namespace

const Method& method_cosine() {
  static const CosineFamily m("cosine", "cosine-weighted (paper): phi = 2 pi u, theta = arcsin sqrt v; pdf cos(theta)/pi",
                              Kind::Cosine);
  return m;
}
const Method& method_systematic() {
  static const CosineFamily m("systematic",
                              "systematic (paper): one (u, v) shifts an n1 x n2 grid over (phi, sin^2 theta); "
                              "cosine-weighted",
                              Kind::Systematic);
  return m;
}
const Method& method_stratified() {
  static const CosineFamily m("stratified",
                              "stratified (paper): u_i per phi column, v_j per theta row of an n1 x n2 grid; "
                              "cosine-weighted",
                              Kind::Stratified);
  return m;
}

}  // namespace sph
