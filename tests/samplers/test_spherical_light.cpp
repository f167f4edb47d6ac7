// Solid-angle sampling of triangle and rectangle lights: solid angles against closed forms and
// against numerical integration, the maps against their pdf (chi-square in the light's own area
// coordinates, so small and grazing lights are resolved as well as large ones), round trips of
// the inverses, the quad-sep-ea cell map as a special case of the rectangle map, the documented
// switch to area sampling, and an irradiance estimate against Lambert's closed form.
// Statistical tests: fixed seeds, family-wise level 0.01 (Šidák over the configurations).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "tests/common/chi2.h"
#include "tests/samplers/params.h"
#include "samplers/cube_cells.h"
#include "samplers/spherical_light.h"
#include "tests/support/support.h"

namespace sph::test::samplers {
using sph::Point2;
using sph::SphericalRectangle;
using sph::SphericalTriangle;
using sph::Vec3;

namespace {

using sph::test::support::kPi;
constexpr double kAlpha = 0.01;

struct Tri {
  std::string name;
  Vec3 p, v0, v1, v2;
};
struct Rect {
  std::string name;
  Vec3 p, s, ex, ey;
};

// Height above the centroid (along the normal) at which the triangle's solid angle is `target`
// (solid angle falls monotonically with height along the normal through an interior point).
double heightFor(const Tri& t, double target) {
  const Vec3 c = (1.0 / 3) * (t.v0 + t.v1 + t.v2), n = sph::normalize(cross(t.v1 - t.v0, t.v2 - t.v0));
  double lo = 1e-12, hi = 1e6;
  for (int it = 0; it < 200; ++it) {
    const double mid = std::sqrt(lo * hi);
    (sph::triangleSolidAngle(c + mid * n, t.v0, t.v1, t.v2) > target ? lo : hi) = mid;
  }
  return lo;
}

std::vector<Tri> triangles() {
  std::vector<Tri> out = {
      {"general", {0, 0, 0}, {-1, -1, 2}, {1.5, -0.5, 2.2}, {0.2, 1.3, 1.8}},
      {"close-large", {0.3, 0.2, 0.05}, {0, 0, 0}, {2, 0, 0}, {0, 2, 0}},
      {"small", {0, 0, 0}, {10, 0, 0}, {10, 0.6, 0}, {10, 0, 0.6}},
      {"grazing-beside-edge", {-0.01, 0.5, 0.01}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}},
      {"sliver", {0, 0, 0}, {0, 0, 5}, {3, 0.05, 5}, {-3, 0.1, 5}},
      {"obtuse-from-below", {0.2, 0.1, -0.7}, {-2, 0, 0}, {2, 0.1, 0}, {0, 0.4, 0}},
  };
  Tri t{"", {0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {0.3, 0.8, 0}};
  const Vec3 c = (1.0 / 3) * (t.v0 + t.v1 + t.v2);
  out.push_back({"at-lower-threshold", c + Vec3{0, 0, heightFor(t, 1.05 * sph::kMinSolidAngle)}, t.v0, t.v1, t.v2});
  out.push_back({"at-upper-threshold", c + Vec3{0, 0, heightFor(t, sph::kMaxSolidAngle - 1e-3)}, t.v0, t.v1, t.v2});
  sph::test::samplers::Rng rng(1995);
  for (int k = 0; k < 4; ++k) {
    auto r = [&] { return 4 * rng.u01() - 2; };
    out.push_back({"random-" + std::to_string(k), {r(), r(), r()}, {r(), r(), r()}, {r(), r(), r()}, {r(), r(), r()}});
  }
  return out;
}

std::vector<Rect> rectangles() {
  return {
      {"quad-sep-ea-cell", {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
      {"cornell-light-from-floor", {278, 0, 279.5}, {343, 548.8, 227}, {-130, 0, 0}, {0, 0, 105}},
      {"close-over-interior", {0.4, 1.1, 0.05}, {0, 0, 0}, {1, 0, 0}, {0, 2, 0}},
      {"grazing-beside-edge", {1.02, 0.5, 0.01}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}},
      {"foot-outside", {3, -1, 1.5}, {0, 0, 0}, {0.5, 0.5, 0}, {-1, 1, 0}},
      {"small", {0, 0, 0}, {20, -0.3, -0.3}, {0, 0.6, 0}, {0, 0, 0.6}},
      {"below-tilted", {0.1, 0.2, -0.3}, {-1, -1, 0}, {2, 0, 0.5}, {0, 2, 0}},
  };
}

// ---- solid angles --------------------------------------------------------------------------
TEST(SolidAngle, ClosedForms) {
  const Vec3 o{0, 0, 0};
  // An octant: pi / 2. The canonical tri-sep cell (an eighth of a cube face): pi / 12.
  EXPECT_NEAR(sph::triangleSolidAngle(o, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}), kPi / 2, 1e-14);
  EXPECT_NEAR(SphericalTriangle(o, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}).solidAngle(), kPi / 2, 1e-14);
  EXPECT_NEAR(sph::triangleSolidAngle(o, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}), kPi / 12, 1e-14);
  EXPECT_NEAR(SphericalTriangle(o, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}).solidAngle(), kPi / 12, 1e-14);
  // A face of a regular tetrahedron seen from its centre: pi (the Van Oosterom-Strackee
  // denominator is 0 there); from a point nearer the face: more than pi.
  const Vec3 t0{1, 1, 1}, t1{1, -1, -1}, t2{-1, 1, -1}, t3{-1, -1, 1};
  EXPECT_NEAR(sph::triangleSolidAngle(o, t0, t1, t2), kPi, 1e-14);
  EXPECT_NEAR(SphericalTriangle(o, t0, t1, t2).solidAngle(), kPi, 1e-14);
  // The four faces of the tetrahedron from any interior point cover the sphere: 4 pi.
  const Vec3 q{0.31, -0.2, -0.35};
  const double total = sph::triangleSolidAngle(q, t0, t1, t2) + sph::triangleSolidAngle(q, t0, t1, t3) +
                       sph::triangleSolidAngle(q, t0, t2, t3) + sph::triangleSolidAngle(q, t1, t2, t3);
  EXPECT_NEAR(total, 4 * kPi, 1e-13);
  EXPECT_GT(sph::triangleSolidAngle(q, t0, t1, t2), kPi);
  // Rectangles: a quarter cube face pi / 6, a whole face 4 pi / 6, and the six faces 4 pi.
  EXPECT_NEAR(sph::rectangleSolidAngle(o, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}), kPi / 6, 1e-14);
  EXPECT_NEAR(SphericalRectangle(o, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}).solidAngle(), kPi / 6, 1e-14);
  EXPECT_NEAR(sph::rectangleSolidAngle(o, {1, -1, -1}, {0, 2, 0}, {0, 0, 2}), 4 * kPi / 6, 1e-14);
  const Vec3 c{0.3, -0.6, 0.1};  // off-centre inside the cube [-1,1]^3
  double cube = 0;
  for (int axis = 0; axis < 3; ++axis)
    for (double side : {-1.0, 1.0}) {
      Vec3 s{-1, -1, -1}, ex{0, 0, 0}, ey{0, 0, 0};
      s[axis] = side;
      ex[(axis + 1) % 3] = 2, ey[(axis + 2) % 3] = 2;
      cube += sph::rectangleSolidAngle(c, s, ex, ey);
      const SphericalRectangle r(c, s, ex, ey);
      ASSERT_TRUE(r.valid());
      EXPECT_NEAR(r.solidAngle(), sph::rectangleSolidAngle(c, s, ex, ey), 1e-13);
    }
  EXPECT_NEAR(cube, 4 * kPi, 1e-13);
}

// Girard's theorem (the sum of the vertex angles, each from the two edge-plane normals, minus pi)
// agrees with Van Oosterom-Strackee, to its own cancellation error (1e-10 relative at 1e-3 sr);
// for rectangles, the corner closed form, Ureña's angle formula and two triangles agree.
TEST(SolidAngle, FormulasAgree) {
  auto angle = [](Vec3 a, Vec3 b, Vec3 c) {  // vertex angle at a of the spherical triangle
    const Vec3 n1 = sph::normalize(cross(a, b)), n2 = sph::normalize(cross(a, c));
    return std::acos(std::clamp(dot(n1, n2), -1.0, 1.0));
  };
  for (const Tri& t : triangles()) {
    const SphericalTriangle st(t.p, t.v0, t.v1, t.v2);
    ASSERT_TRUE(st.valid()) << t.name;
    const double vos = sph::triangleSolidAngle(t.p, t.v0, t.v1, t.v2);
    const Vec3 a = sph::normalize(t.v0 - t.p), b = sph::normalize(t.v1 - t.p), c = sph::normalize(t.v2 - t.p);
    const double girard = angle(a, b, c) + angle(b, c, a) + angle(c, a, b) - kPi;
    EXPECT_NEAR(girard, vos, 1e-12 + 1e-8 * vos) << t.name;
    EXPECT_NEAR(st.solidAngle(), vos, 1e-13 * vos) << t.name;
  }
  for (const Rect& r : rectangles()) {
    const SphericalRectangle sr(r.p, r.s, r.ex, r.ey);
    ASSERT_TRUE(sr.valid()) << r.name;
    const double closed = sph::rectangleSolidAngle(r.p, r.s, r.ex, r.ey);
    const double tris = sph::triangleSolidAngle(r.p, r.s, r.s + r.ex, r.s + r.ex + r.ey) +
                        sph::triangleSolidAngle(r.p, r.s, r.s + r.ex + r.ey, r.s + r.ey);
    EXPECT_NEAR(sr.solidAngle(), closed, 1e-11 * closed) << r.name;
    EXPECT_NEAR(tris, closed, 1e-11 * closed) << r.name;
  }
}

TEST(SolidAngle, DegenerateConfigurationsAreInvalid) {
  // p in the light's plane, a zero-area triangle, non-orthogonal or zero edges.
  EXPECT_FALSE(SphericalTriangle({5, 5, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}).valid());
  EXPECT_FALSE(SphericalTriangle({0, 0, 1}, {0, 0, 0}, {1, 0, 0}, {2, 0, 0}).valid());
  EXPECT_FALSE(SphericalTriangle({0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 1}).valid());  // p is a vertex
  EXPECT_FALSE(SphericalRectangle({0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}).valid());
  EXPECT_FALSE(SphericalRectangle({0, 0, 1}, {0, 0, 0}, {1, 0, 0}, {0.1, 1, 0}).valid());
  EXPECT_FALSE(SphericalRectangle({0, 0, 1}, {0, 0, 0}, {0, 0, 0}, {0, 1, 0}).valid());
  EXPECT_EQ(sph::triangleSolidAngle({5, 5, 0}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}), 0.0);
}

// ---- the quad-sep-ea cell map is the rectangle map -------------------------------------------
TEST(SphericalRectangle, ReproducesTheQuadSepEaCellMap) {
  const SphericalRectangle r({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1});
  double worst = 0;
  for (int a = 0; a <= 32; ++a)
    for (int b = 0; b <= 32; ++b) {
      const Point2 uv{a / 32.0, b / 32.0};
      const Vec3 w = r.sample(uv);
      const Vec3 c = sph::cube::mapCanonical(sph::cube::Shape::Quadrangle, sph::cube::CellMap::EqualArea, uv);
      worst = std::max(worst, length(w - c));
    }
  EXPECT_LT(worst, 1e-12);
}

// ---- maps: inside, round trips, corners ------------------------------------------------------
// Barycentric coordinates of q in the triangle's plane.
std::array<double, 3> barycentric(const Tri& t, Vec3 q) {
  const Vec3 n = cross(t.v1 - t.v0, t.v2 - t.v0);
  const double a = dot(n, n);
  const double b1 = dot(cross(t.v2 - t.v0, q - t.v0), n) / a * -1;
  const double b2 = dot(cross(t.v1 - t.v0, q - t.v0), n) / a;
  return {1 - b1 - b2, b1, b2};
}

TEST(SphericalTriangle, MapStaysInsideAndInvertsAndHitsTheCorners) {
  for (const Tri& t : triangles()) {
    const SphericalTriangle st(t.p, t.v0, t.v1, t.v2);
    double worstInv = 0, worstOut = 0, worstNorm = 0;
    for (int a = 0; a <= 64; ++a)
      for (int b = 0; b <= 64; ++b) {
        const Point2 uv{a / 64.0, b / 64.0};
        const Vec3 w = st.sample(uv);
        worstNorm = std::max(worstNorm, std::fabs(length(w) - 1));
        const auto bc = barycentric(t, st.pointAlong(w));
        worstOut = std::max(worstOut, -std::min({bc[0], bc[1], bc[2]}));
        if (a >= 1 && a <= 63 && b >= 1 && b <= 63) {  // away from the corners, where the inverse is singular
          const Point2 back = st.invert(w);
          worstInv = std::max({worstInv, std::fabs(back.u - uv.u), std::fabs(back.v - uv.v)});
        }
      }
    EXPECT_LT(worstNorm, 1e-14) << t.name;
    EXPECT_LT(worstOut, 1e-9) << t.name;
    EXPECT_LT(worstInv, 1e-7) << t.name;
    // (1, 1) is C, (u, 0) is B, and (0, 1) is A (the sub-triangle of zero area has C' = A).
    auto dir = [&](Vec3 v) { return sph::normalize(v - t.p); };
    EXPECT_LT(length(st.sample({1, 1}) - dir(t.v2)), 1e-9) << t.name;
    EXPECT_LT(length(st.sample({0.3, 0}) - dir(t.v1)), 1e-12) << t.name;
    EXPECT_LT(length(st.sample({0, 1}) - dir(t.v0)), 1e-12) << t.name;
  }
}

TEST(SphericalRectangle, MapStaysInsideAndInverts) {
  for (const Rect& r : rectangles()) {
    const SphericalRectangle sr(r.p, r.s, r.ex, r.ey);
    double worstInv = 0, worstOut = 0;
    const double lx = length(r.ex), ly = length(r.ey);
    for (int a = 0; a <= 64; ++a)
      for (int b = 0; b <= 64; ++b) {
        const Point2 uv{a / 64.0, b / 64.0};
        const Vec3 q = sr.samplePoint(uv);
        const double s = dot(q - r.s, r.ex) / (lx * lx), t = dot(q - r.s, r.ey) / (ly * ly);
        const double off = std::fabs(dot(q - r.s, sph::normalize(cross(r.ex, r.ey)))) / std::max(lx, ly);
        worstOut = std::max({worstOut, -s, s - 1, -t, t - 1, off});
        const Point2 back = sr.invertPoint(q);
        worstInv = std::max({worstInv, std::fabs(back.u - uv.u), std::fabs(back.v - uv.v)});
      }
    EXPECT_LT(worstOut, 1e-9) << r.name;
    EXPECT_LT(worstInv, 1e-8) << r.name;
  }
}

// ---- chi-square in the light's area coordinates ----------------------------------------------
// A light parametrised smoothly by (s, t) in [0,1]^2 with area Jacobian J(s, t) (dA = J ds dt):
// the density of a light sampler in (s, t) is J |cos theta_light| / (d^2 Omega). Bins are
// integrated by adaptive Gauss-Legendre (the integrand peaks sharply when p is close to the light).
struct AreaParam {
  std::function<Vec3(double, double)> point;        // (s, t) -> point on the light
  std::function<Point2(Vec3)> coords;               // point -> (s, t)
  std::function<double(double, double)> jacobian;
  Vec3 normal;  // unit
};

double densityST(const AreaParam& ap, Vec3 p, double s, double t) {
  const Vec3 d = ap.point(s, t) - p;
  const double d2 = dot(d, d);
  return ap.jacobian(s, t) * std::fabs(dot(ap.normal, d)) / (d2 * std::sqrt(d2));
}

double gauss(const AreaParam& ap, Vec3 p, double s0, double s1, double t0, double t1) {
  static const double x[5] = {-0.9061798459386640, -0.5384693101056831, 0, 0.5384693101056831, 0.9061798459386640};
  static const double w[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                              0.2369268850561891};
  double sum = 0;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j)
      sum += w[i] * w[j] *
             densityST(ap, p, s0 + (s1 - s0) * (x[i] + 1) / 2, t0 + (t1 - t0) * (x[j] + 1) / 2);
  return sum * (s1 - s0) * (t1 - t0) / 4;
}

double adaptive(const AreaParam& ap, Vec3 p, double s0, double s1, double t0, double t1, double whole, double tol,
                int depth) {
  const double sm = (s0 + s1) / 2, tm = (t0 + t1) / 2;
  const double q[4] = {gauss(ap, p, s0, sm, t0, tm), gauss(ap, p, sm, s1, t0, tm), gauss(ap, p, s0, sm, tm, t1),
                       gauss(ap, p, sm, s1, tm, t1)};
  const double split = q[0] + q[1] + q[2] + q[3];
  if (depth >= 14 || std::fabs(split - whole) < tol) return split;
  return adaptive(ap, p, s0, sm, t0, tm, q[0], tol / 4, depth + 1) + adaptive(ap, p, sm, s1, t0, tm, q[1], tol / 4, depth + 1) +
         adaptive(ap, p, s0, sm, tm, t1, q[2], tol / 4, depth + 1) + adaptive(ap, p, sm, s1, tm, t1, q[3], tol / 4, depth + 1);
}

struct Chi2Out {
  double pValue = 0, integral = 0;  // integral: of cos/d^2 over the light (the solid angle)
  int dof = 0;
  int64_t outside = 0;
};

Chi2Out chiSquare(const AreaParam& ap, Vec3 p, double omega, const std::function<Vec3(Point2)>& samplePoint,
                  uint64_t seed, int bins = 16, int n = 1000000) {
  Chi2Out out;
  std::vector<double> expected(size_t(bins) * bins);
  for (int a = 0; a < bins; ++a)
    for (int b = 0; b < bins; ++b) {
      const double s0 = double(a) / bins, s1 = double(a + 1) / bins, t0 = double(b) / bins, t1 = double(b + 1) / bins;
      const double g = gauss(ap, p, s0, s1, t0, t1);
      expected[size_t(a) * bins + b] = adaptive(ap, p, s0, s1, t0, t1, g, 1e-10 * omega, 0);
    }
  for (double e : expected) out.integral += e;
  std::vector<double> observed(expected.size(), 0);
  sph::test::samplers::Rng rng(seed);
  for (int i = 0; i < n; ++i) {
    const Point2 st = ap.coords(samplePoint(rng.point()));
    if (!(st.u >= -1e-9 && st.u <= 1 + 1e-9 && st.v >= -1e-9 && st.v <= 1 + 1e-9)) {
      ++out.outside;
      continue;
    }
    const int a = std::clamp(int(st.u * bins), 0, bins - 1), b = std::clamp(int(st.v * bins), 0, bins - 1);
    observed[size_t(a) * bins + b] += 1;
  }
  // Pool bins expecting fewer than 5 samples into one cell.
  double x2 = 0, poolE = 0, poolO = 0;
  int cells = 0;
  for (size_t k = 0; k < expected.size(); ++k) {
    const double e = n * expected[k] / omega;
    if (e < 5) {
      poolE += e, poolO += observed[k];
      continue;
    }
    x2 += (observed[k] - e) * (observed[k] - e) / e;
    ++cells;
  }
  if (poolE > 0) x2 += (poolO - poolE) * (poolO - poolE) / std::max(poolE, 1e-300), ++cells;
  out.dof = cells - 1;
  out.pValue = sph::test::common::chiSquareSurvival(out.dof, x2);
  return out;
}

AreaParam triangleParam(const Tri& t) {
  // (r, u) = (1 - b0, b2 / (1 - b0)): q = (1 - r) v0 + r (1 - u) v1 + r u v2, dA = 2 area r dr du
  // (the square of Shirley's map without its square root, so the integrand stays smooth).
  AreaParam ap;
  ap.point = [t](double r, double u) { return (1 - r) * t.v0 + (r * (1 - u)) * t.v1 + (r * u) * t.v2; };
  ap.coords = [t](Vec3 q) {
    const auto bc = barycentric(t, q);
    const double r = 1 - bc[0];
    return Point2{r, r > 0 ? bc[2] / r : 0.0};
  };
  const Vec3 n = cross(t.v1 - t.v0, t.v2 - t.v0);
  const double area = 0.5 * length(n);
  ap.jacobian = [area](double r, double) { return 2 * area * r; };
  ap.normal = sph::normalize(n);
  return ap;
}

AreaParam rectParam(const Rect& r) {
  AreaParam ap;
  ap.point = [r](double s, double t) { return r.s + s * r.ex + t * r.ey; };
  ap.coords = [r](Vec3 q) { return Point2{dot(q - r.s, r.ex) / dot(r.ex, r.ex), dot(q - r.s, r.ey) / dot(r.ey, r.ey)}; };
  const Vec3 n = cross(r.ex, r.ey);
  const double area = length(n);
  ap.jacobian = [area](double, double) { return area; };
  ap.normal = sph::normalize(n);
  return ap;
}

TEST(SphericalTriangle, ChiSquareAgainstOneOverSolidAngle) {
  const auto tris = triangles();
  const double level = sph::test::common::sidak(kAlpha, int(tris.size()));
  uint64_t seed = 100;
  for (const Tri& t : tris) {
    const SphericalTriangle st(t.p, t.v0, t.v1, t.v2);
    const AreaParam ap = triangleParam(t);
    const Chi2Out r = chiSquare(ap, t.p, st.solidAngle(), [&](Point2 uv) { return st.pointAlong(st.sample(uv)); }, seed++);
    // The density integrates to 1: the numerically integrated solid angle matches.
    EXPECT_NEAR(r.integral, st.solidAngle(), 1e-8 * st.solidAngle()) << t.name;
    EXPECT_EQ(r.outside, 0) << t.name;
    EXPECT_GT(r.pValue, level) << t.name << " (dof " << r.dof << ")";
  }
}

TEST(SphericalRectangle, ChiSquareAgainstOneOverSolidAngle) {
  const auto rects = rectangles();
  const double level = sph::test::common::sidak(kAlpha, int(rects.size()));
  uint64_t seed = 200;
  for (const Rect& rc : rects) {
    const SphericalRectangle sr(rc.p, rc.s, rc.ex, rc.ey);
    const Chi2Out r = chiSquare(rectParam(rc), rc.p, sr.solidAngle(), [&](Point2 uv) { return sr.samplePoint(uv); }, seed++);
    EXPECT_NEAR(r.integral, sr.solidAngle(), 1e-8 * sr.solidAngle()) << rc.name;
    EXPECT_EQ(r.outside, 0) << rc.name;
    EXPECT_GT(r.pValue, level) << rc.name << " (dof " << r.dof << ")";
  }
}

// The chi-square above can fail: area sampling (uniform in (s, t)) tested against the
// solid-angle density is rejected where the two differ (a light close to p).
TEST(SphericalTriangle, ChiSquareRejectsAreaSamplingAsSolidAngleSampling) {
  const Tri t = triangles()[1];
  const SphericalTriangle st(t.p, t.v0, t.v1, t.v2);
  const AreaParam ap = triangleParam(t);
  const Chi2Out r = chiSquare(ap, t.p, st.solidAngle(), [&](Point2 uv) { return ap.point(std::sqrt(uv.u), uv.v); }, 5);
  EXPECT_LT(r.pValue, 1e-10);
}

// Direction histogram on the sphere with the shared chi-square library (the test the sphere
// methods pass), for the lights large enough to cover many of its bins.
TEST(SphericalTriangle, SphereHistogramChiSquare) {
  const auto tris = triangles();
  std::vector<Tri> big;
  for (const Tri& t : tris)
    if (sph::triangleSolidAngle(t.p, t.v0, t.v1, t.v2) > 0.5) big.push_back(t);
  ASSERT_GE(big.size(), 3u);
  for (const Tri& t : big) {
    const SphericalTriangle st(t.p, t.v0, t.v1, t.v2);
    const Vec3 a = sph::normalize(t.v0 - t.p), b = sph::normalize(t.v1 - t.p), c = sph::normalize(t.v2 - t.p);
    const double orient = dot(a, cross(b, c)) > 0 ? 1 : -1;
    auto inside = [&](Vec3 w) {
      return orient * dot(w, cross(a, b)) >= 0 && orient * dot(w, cross(b, c)) >= 0 && orient * dot(w, cross(c, a)) >= 0;
    };
    sph::test::samplers::Rng rng(31);
    sph::test::common::Options o;
    o.region = sph::test::common::Region::Sphere;
    o.samples = 200000;
    o.numTests = int(big.size());
    o.alpha = kAlpha;
    const auto res = sph::test::common::test(
        [&](int64_t) {
          sph::test::common::Sample s;
          s.valid = true, s.w = st.sample(rng.point()), s.pdf = st.pdf();
          return s;
        },
        [&](const Vec3& w) { return inside(w) ? st.pdf() : 0.0; }, o);
    EXPECT_TRUE(res.passed) << t.name << ": " << res.message;
  }
}

// ---- the switch to area sampling, pdfs of both strategies -------------------------------------
TEST(TriangleLight, SwitchFollowsTheDocumentedThresholds) {
  EXPECT_FALSE(sph::useSolidAngleSampling(0.999 * sph::kMinSolidAngle));
  EXPECT_TRUE(sph::useSolidAngleSampling(sph::kMinSolidAngle));
  EXPECT_TRUE(sph::useSolidAngleSampling(sph::kMaxSolidAngle));
  EXPECT_FALSE(sph::useSolidAngleSampling(sph::kMaxSolidAngle + 1e-9));
  const Vec3 v0{0, 0, 0}, v1{1, 0, 0}, v2{0, 1, 0};
  // Grazing: beside an edge, 1e-6 above the plane (tiny solid angle); over the interior, 1e-4
  // above it (nearly 2 pi): area sampling. A point 0.5 above: solid angle.
  const Vec3 beside{-0.1, 0.3, 1e-6}, over{0.2, 0.2, 1e-4}, above{0.2, 0.2, 0.5};
  EXPECT_FALSE(sph::sampleTriangleLight(beside, v0, v1, v2, {0.5, 0.5}, sph::LightSampling::Auto).bySolidAngle);
  EXPECT_FALSE(sph::sampleTriangleLight(over, v0, v1, v2, {0.5, 0.5}, sph::LightSampling::Auto).bySolidAngle);
  EXPECT_TRUE(sph::sampleTriangleLight(above, v0, v1, v2, {0.5, 0.5}, sph::LightSampling::Auto).bySolidAngle);
  EXPECT_FALSE(sph::sampleTriangleLight(above, v0, v1, v2, {0.5, 0.5}, sph::LightSampling::Area).bySolidAngle);
  EXPECT_TRUE(sph::sampleTriangleLight(over, v0, v1, v2, {0.5, 0.5}, sph::LightSampling::SolidAngle).bySolidAngle);
}

// The pdf sampleTriangleLight returns is the one triangleLightPdf computes for the same point (the
// two sides of MIS agree), in every mode and configuration.
TEST(TriangleLight, SampleAndHitPdfsAgree) {
  for (const Tri& t : triangles())
    for (auto mode : {sph::LightSampling::Area, sph::LightSampling::SolidAngle, sph::LightSampling::Auto}) {
      sph::test::samplers::Rng rng(8);
      for (int i = 0; i < 200; ++i) {
        const auto s = sph::sampleTriangleLight(t.p, t.v0, t.v1, t.v2, rng.point(), mode);
        ASSERT_GT(s.pdf, 0) << t.name;
        const double hit = sph::triangleLightPdf(t.p, t.v0, t.v1, t.v2, s.point, mode);
        ASSERT_NEAR(hit, s.pdf, 1e-9 * s.pdf) << t.name << " mode " << int(mode);
        ASSERT_NEAR(length(s.point - t.p), s.dist, 1e-12 * s.dist);
        ASSERT_LT(length(t.p + s.dist * s.dir - s.point), 1e-9 * s.dist);
      }
    }
}

// Irradiance from a uniformly emitting polygon, Lambert's closed form
// E = 1/2 sum_i acos(a_i . a_{i+1}) n . unit(a_i x a_{i+1}) (unit vertex directions a_i, sign by
// orientation), against the estimate mean(cos / pdf) of every strategy (z-test, family-wise
// level 0.01).
TEST(TriangleLight, IrradianceMatchesLambertsFormulaForEveryStrategy) {
  std::vector<std::pair<Tri, Vec3>> cases;  // triangle, receiver normal (all vertices above it)
  for (const Tri& t : triangles()) {
    Vec3 n = sph::normalize((1.0 / 3) * (t.v0 + t.v1 + t.v2) - t.p);
    bool ok = true;
    for (Vec3 v : {t.v0, t.v1, t.v2}) ok = ok && dot(v - t.p, n) > 0;
    if (ok) cases.push_back({t, n});
  }
  ASSERT_GE(cases.size(), 6u);
  const double level = sph::test::common::sidak(kAlpha, int(cases.size()) * 3);
  for (const auto& [t, n] : cases) {
    const Vec3 a[3] = {sph::normalize(t.v0 - t.p), sph::normalize(t.v1 - t.p), sph::normalize(t.v2 - t.p)};
    double e = 0;
    for (int i = 0; i < 3; ++i) {
      const Vec3 x = a[i], y = a[(i + 1) % 3];
      e += 0.5 * std::atan2(length(cross(x, y)), dot(x, y)) * dot(n, sph::normalize(cross(x, y)));
    }
    e = std::fabs(e);
    for (auto mode : {sph::LightSampling::Area, sph::LightSampling::SolidAngle, sph::LightSampling::Auto}) {
      sph::test::samplers::Rng rng(77);
      const int N = 100000;
      double sum = 0, sum2 = 0;
      for (int i = 0; i < N; ++i) {
        const auto s = sph::sampleTriangleLight(t.p, t.v0, t.v1, t.v2, rng.point(), mode);
        const double f = std::max(0.0, dot(n, s.dir)) / s.pdf;
        sum += f, sum2 += f * f;
      }
      const double mean = sum / N, var = std::max(0.0, sum2 / N - mean * mean) / (N - 1);
      const double z = var > 0 ? (mean - e) / std::sqrt(var) : (std::fabs(mean - e) < 1e-12 * e ? 0 : 1e9);
      EXPECT_GT(sph::test::common::chiSquareSurvival(1, z * z), level)
          << t.name << " mode " << int(mode) << ": estimate " << mean << " vs closed form " << e << " (z " << z << ")";
    }
  }
}

// Rectangle lights: the sample's pdf is the hit side's, in every mode, and the irradiance estimate
// of every strategy matches Lambert's formula for the four-sided polygon.
TEST(RectangleLight, SampleAndHitPdfsAgreeAndIrradianceMatchesLambert) {
  std::vector<std::pair<Rect, Vec3>> cases;
  for (const Rect& r : rectangles()) {
    const Vec3 c = r.s + 0.5 * r.ex + 0.5 * r.ey;
    const Vec3 n = sph::normalize(c - r.p);
    bool ok = true;
    for (Vec3 v : {r.s, r.s + r.ex, r.s + r.ex + r.ey, r.s + r.ey}) ok = ok && dot(v - r.p, n) > 0;
    if (ok) cases.push_back({r, n});
  }
  ASSERT_GE(cases.size(), 5u);
  const double level = sph::test::common::sidak(kAlpha, int(cases.size()) * 3);
  for (const auto& [r, n] : cases) {
    const Vec3 poly[4] = {r.s, r.s + r.ex, r.s + r.ex + r.ey, r.s + r.ey};
    double e = 0;
    for (int i = 0; i < 4; ++i) {
      const Vec3 x = sph::normalize(poly[i] - r.p), y = sph::normalize(poly[(i + 1) % 4] - r.p);
      e += 0.5 * std::atan2(length(cross(x, y)), dot(x, y)) * dot(n, sph::normalize(cross(x, y)));
    }
    e = std::fabs(e);
    for (auto mode : {sph::LightSampling::Area, sph::LightSampling::SolidAngle, sph::LightSampling::Auto}) {
      sph::test::samplers::Rng rng(91);
      const int N = 100000;
      double sum = 0, sum2 = 0;
      for (int i = 0; i < N; ++i) {
        const auto smp = sph::sampleRectangleLight(r.p, r.s, r.ex, r.ey, rng.point(), mode);
        ASSERT_GT(smp.pdf, 0) << r.name;
        if (i < 200) {
          const double hit = sph::rectangleLightPdf(r.p, r.s, r.ex, r.ey, smp.point, mode);
          ASSERT_NEAR(hit, smp.pdf, 1e-9 * smp.pdf) << r.name << " mode " << int(mode);
        }
        const double f = std::max(0.0, dot(n, smp.dir)) / smp.pdf;
        sum += f, sum2 += f * f;
      }
      const double mean = sum / N, var = std::max(0.0, sum2 / N - mean * mean) / (N - 1);
      const double z = var > 0 ? (mean - e) / std::sqrt(var) : (std::fabs(mean - e) < 1e-12 * e ? 0 : 1e9);
      EXPECT_GT(sph::test::common::chiSquareSurvival(1, z * z), level)
          << r.name << " mode " << int(mode) << ": estimate " << mean << " vs closed form " << e << " (z " << z << ")";
    }
  }
}

}  // namespace
}  // namespace sph::test::samplers
