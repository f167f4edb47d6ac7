#include "samplers/cube_cells.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sph::cube {
namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kTol = 1e-12;

Vec3 faceToUnit(double x, double y, double z) { return normalize(Vec3{x, y, z}); }

// All 6 permutations of (0, 1, 2).
constexpr std::array<std::array<int, 3>, 6> kPerms = {
    {{0, 1, 2}, {1, 0, 2}, {0, 2, 1}, {2, 0, 1}, {1, 2, 0}, {2, 1, 0}}};

bool inDomain(const Cell& c, Domain d) {
  if (d == Domain::Sphere) return true;
  // The cell is in the upper hemisphere iff the canonical coordinate sent to world z is >= 0 over
  // the whole cell, i.e. its sign is +1 (every canonical coordinate is >= 0 on the cells).
  for (int k = 0; k < 3; ++k)
    if (c.axis[k] == 2) return c.sign[k] > 0;
  return false;
}

std::vector<Cell> signedImages(Shape s, bool (*keep)(const std::array<int, 3>&), int slots, Domain d) {
  std::vector<Cell> out;
  for (const auto& p : kPerms) {
    if (!keep(p)) continue;
    for (int m = 0; m < 8; ++m) {
      Cell c{s, p, {m & 1 ? -1.0 : 1.0, m & 2 ? -1.0 : 1.0, m & 4 ? -1.0 : 1.0}, slots};
      if (inDomain(c, d)) out.push_back(c);
    }
  }
  return out;
}

// Q is symmetric under swapping its in-face axes, so only one order per face is kept:
// the two in-face world axes in ascending order (canonical z is then world z on side faces,
// so v runs vertically as in the paper's side-face quadrangle).
bool quadOrder(const std::array<int, 3>& p) { return p[1] < p[2]; }
bool anyOrder(const std::array<int, 3>&) { return true; }
bool topBottomTriangle(const std::array<int, 3>& p) { return p[2] == 2; }
bool sideQuad(const std::array<int, 3>& p) { return p[0] != 2 && p[1] < p[2]; }
}  // namespace

Vec3 toWorld(const Cell& c, Vec3 q) {
  Vec3 w;
  for (int k = 0; k < 3; ++k) w[c.axis[k]] = c.sign[k] * q[k];
  return w;
}

Vec3 toCanonical(const Cell& c, Vec3 w) {
  Vec3 q;
  for (int k = 0; k < 3; ++k) q[k] = c.sign[k] * w[c.axis[k]];
  return q;
}

double area(Shape s) { return s == Shape::Triangle ? kPi / 12 : kPi / 6; }

// Exact equal-area maps. Both cells are central projections of planar regions on a face at
// distance 1, where dω = dA / (1 + x² + y²)^{3/2}; the marginal and conditional CDFs of that
// density have closed-form inverses (the special cases of Arvo 1995 for the triangle and of
// Ureña, Fajardo, King 2013 for the rectangle):
//  triangle {0<=y<=x<=1} on z = 1: ∫_0^x dy/(1+x²+y²)^{3/2} = x/((1+x²)√(1+2x²)), whose integral is
//    atan√(1+2a²) − π/4  ⇒  a = √(2t)/(1−t), t = tan(uπ/12);
//    conditional:  y/√(1+a²+y²) = v·a/√(1+2a²).
//  quadrangle {0<=y,z<=1} on x = 1: solid angle of [0,a]×[0,b] is atan(ab/√(1+a²+b²)) ⇒
//    a/√(2+a²) = tan(uπ/6);  conditional:  b/√(1+a²+b²) = v/√(2+a²).
// Each "s/√(c + s²) = q" is solved as s = q√c/√(1−q²), without cancellation.
Vec3 mapCanonical(Shape s, CellMap m, Point2 uv) {
  const double u = std::clamp(uv.u, 0.0, 1.0), v = std::clamp(uv.v, 0.0, 1.0);
  if (s == Shape::Triangle) {
    if (m == CellMap::Paper) {
      const double t = std::min(std::tan(u * kPi / 4), 1.0);  // φ0 = uπ/4, θ = atan(v / cos φ0)
      return faceToUnit(v, v * t, 1);
    }
    const double t = std::tan(u * kPi / 12);
    const double a = std::min(std::sqrt(2 * t) / (1 - t), 1.0);
    const double q = v * a / std::sqrt(1 + 2 * a * a);
    const double y = std::min(q * std::sqrt(1 + a * a) / std::sqrt(1 - q * q), a);
    return faceToUnit(a, y, 1);
  }
  if (m == CellMap::Paper) {
    const double t = std::min(std::tan(u * kPi / 4), 1.0);  // θ = arccot(v cos φ0): side point (1, tan φ0, v)
    return faceToUnit(1, t, v);
  }
  const double su = std::tan(u * kPi / 6);
  const double a = std::min(su * std::sqrt(2.0) / std::sqrt(1 - su * su), 1.0);
  const double q = v / std::sqrt(2 + a * a);
  const double b = std::min(q * std::sqrt(1 + a * a) / std::sqrt(1 - q * q), 1.0);
  return faceToUnit(1, a, b);
}

Point2 invertCanonical(Shape s, CellMap m, Vec3 q) {
  if (s == Shape::Triangle) {
    const double x = q.x / q.z, y = q.y / q.z;  // face point on z = 1
    if (m == CellMap::Paper) {
      const double u = x > 0 ? std::atan2(y, x) * 4 / kPi : 0.0;
      return {std::clamp(u, 0.0, 1.0), std::clamp(x, 0.0, 1.0)};
    }
    const double T = std::sqrt(1 + 2 * x * x);
    const double alpha = std::atan(2 * x * x / ((1 + T) * (1 + T)));  // = atan T − π/4 without cancellation
    const double c = 1 + x * x;
    const double v = x > 0 ? (y / std::sqrt(c + y * y)) * T / x : 0.0;
    return {std::clamp(alpha * 12 / kPi, 0.0, 1.0), std::clamp(v, 0.0, 1.0)};
  }
  const double a = q.y / q.x, b = q.z / q.x;  // face point on x = 1
  if (m == CellMap::Paper) return {std::clamp(std::atan(a) * 4 / kPi, 0.0, 1.0), std::clamp(b, 0.0, 1.0)};
  const double u = std::atan(a / std::sqrt(2 + a * a)) * 6 / kPi;
  const double v = b / std::sqrt(1 + a * a + b * b) * std::sqrt(2 + a * a);
  return {std::clamp(u, 0.0, 1.0), std::clamp(v, 0.0, 1.0)};
}

// Density of the paper maps = (dA/dω) / |∂(face point)/∂(u,v)|:
//  triangle: x = v, y = v tan φ0 ⇒ |J| = (π/4) v sec²φ0 = (π/4)(x²+y²)/x; infinite at the face centre.
//  quadrangle: y = tan φ0, z = v ⇒ |J| = (π/4)(1 + y²); bounded.
double densityCanonical(Shape s, CellMap m, Vec3 q) {
  if (m == CellMap::EqualArea) return 1.0 / area(s);
  if (s == Shape::Triangle) {
    const double x = q.x / q.z, y = q.y / q.z;
    const double r2 = x * x + y * y;
    if (r2 == 0) return INFINITY;
    return std::pow(1 + r2, 1.5) * x / (kPi / 4 * r2);
  }
  const double y = q.y / q.x, z = q.z / q.x;
  return std::pow(1 + y * y + z * z, 1.5) / (kPi / 4 * (1 + y * y));
}

bool inCanonical(Shape s, Vec3 q) {
  if (s == Shape::Triangle) return q.y >= -kTol && q.y <= q.x + kTol && q.x <= q.z + kTol;
  return q.y >= -kTol && q.z >= -kTol && q.y <= q.x + kTol && q.z <= q.x + kTol;
}

std::vector<Cell> triangles(Domain d) { return signedImages(Shape::Triangle, anyOrder, 1, d); }
std::vector<Cell> quadrangles(Domain d) { return signedImages(Shape::Quadrangle, quadOrder, 1, d); }
std::vector<Cell> combined(Domain d, bool areaProportional) {
  auto out = signedImages(Shape::Triangle, topBottomTriangle, 1, d);
  const auto q = signedImages(Shape::Quadrangle, sideQuad, areaProportional ? 2 : 1, d);
  out.insert(out.end(), q.begin(), q.end());
  return out;
}

int locate(const std::vector<Cell>& cells, Vec3 w) {
  for (size_t i = 0; i < cells.size(); ++i)
    if (inCanonical(cells[i].shape, toCanonical(cells[i], w))) return int(i);
  return -1;
}

}  // namespace sph::cube
