#include "samplers/spherical_light.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace sph {
namespace {
constexpr double kPi = std::numbers::pi;

double clamp1(double x) { return std::clamp(x, -1.0, 1.0); }
double norm2(Vec3 a) { return dot(a, a); }
// 1 - a.b for unit a, b without cancellation: |a - b|^2 / 2.
double oneMinusDot(Vec3 a, Vec3 b) { return 0.5 * norm2(a - b); }
// Van Oosterom-Strackee on unit vertex directions, and the pieces of it Arvo's map reuses. One
// function for the sampler and for the hit-side pdf, so both get the same bits.
struct UnitTriangle {
  Vec3 a, b, c;
  double det = 0, ab = 0, bc = 0, ca = 0, omega = 0;
};
UnitTriangle unitTriangle(Vec3 p, Vec3 v0, Vec3 v1, Vec3 v2) {
  UnitTriangle t;
  const Vec3 da = v0 - p, db = v1 - p, dc = v2 - p;
  if (!(norm2(da) > 0 && norm2(db) > 0 && norm2(dc) > 0)) return t;
  t.a = normalize(da), t.b = normalize(db), t.c = normalize(dc);
  t.det = std::fabs(dot(t.a, cross(t.b, t.c)));
  t.ab = dot(t.a, t.b), t.bc = dot(t.b, t.c), t.ca = dot(t.c, t.a);
  t.omega = 2 * std::atan2(t.det, 1 + t.ab + t.bc + t.ca);
  return t;
}

// The unit component of a orthogonal to unit b, computed from a - b so that it stays accurate
// when a is close to b.
Vec3 orthogonalPart(Vec3 a, Vec3 b) {
  const Vec3 d = a - b;
  return normalize(d - dot(d, b) * b);
}
}  // namespace

double triangleSolidAngle(Vec3 p, Vec3 v0, Vec3 v1, Vec3 v2) {
  const Vec3 a = v0 - p, b = v1 - p, c = v2 - p;
  const double la = length(a), lb = length(b), lc = length(c);
  const double num = std::fabs(dot(a, cross(b, c)));
  const double den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
  // atan2 keeps the branch right when the denominator is negative (solid angle above pi).
  return 2 * std::atan2(num, den);
}

double rectangleSolidAngle(Vec3 p, Vec3 s, Vec3 ex, Vec3 ey) {
  const double lx = length(ex), ly = length(ey);
  const Vec3 x = (1 / lx) * ex, y = (1 / ly) * ey, z = cross(x, y);
  const Vec3 d = s - p;
  const double h = std::fabs(dot(d, z));
  if (h == 0) return 0;
  const double x0 = dot(d, x), y0 = dot(d, y), x1 = x0 + lx, y1 = y0 + ly;
  // Signed solid angle of [0,a] x [0,b] at height h over the foot of the perpendicular.
  auto corner = [h](double a, double b) { return std::atan(a * b / (h * std::sqrt(h * h + a * a + b * b))); };
  return corner(x1, y1) - corner(x1, y0) - corner(x0, y1) + corner(x0, y0);
}

// ---- spherical triangle (Arvo 1995) ------------------------------------------------------------
SphericalTriangle::SphericalTriangle(Vec3 p, Vec3 v0, Vec3 v1, Vec3 v2) : p_(p), v0_(v0) {
  n_ = cross(v1 - v0, v2 - v0);
  const UnitTriangle t = unitTriangle(p, v0, v1, v2);
  if (!(t.det > 0)) return;
  a_ = t.a, b_ = t.b, c_ = t.c;
  // The vertex angle alpha at A from the plane normals of the edges: with unit A, B, C,
  // (A x B) x (A x C) = det A and (A x B).(A x C) = B.C - (A.B)(A.C), so alpha = atan2 of the two;
  // its sine and cosine follow without trigonometry.
  const double x = t.bc - t.ab * t.ca, r = std::hypot(t.det, x);
  sinAlpha_ = t.det / r, cosAlpha_ = x / r;
  // The area from Van Oosterom-Strackee rather than Girard's alpha + beta + gamma - pi, which
  // cancels for small triangles (1e-10 relative at 1e-3 sr).
  area_ = t.omega;
  cosAB_ = t.ab;
  tC_ = orthogonalPart(c_, a_);
  valid_ = area_ > 0 && std::isfinite(area_) && std::isfinite(tC_.x);
}

Vec3 SphericalTriangle::sample(Point2 uv) const {
  const double u = std::clamp(uv.u, 0.0, 1.0), v = std::clamp(uv.v, 0.0, 1.0);
  // Sub-triangle (A, B, C') of area u * Omega; C' on arc AC at arc length acos(q) from A
  // (Arvo 1995, eq. for cos b-hat).
  // Arvo's q = cos b' = ((v t - u s) cos alpha - v) / ((v s + u t) sin alpha), with s, t = sin, cos
  // of (A' - alpha), u = t - cos alpha, v = s + sin alpha cos c. Written for 1 - q, whose numerator
  // is v (1 - cos A') + u sin A' = 2 sin^2(A'/2) (v + 2 sin(alpha - A'/2) cos(A'/2)), and with
  // u = 2 sin(alpha - A'/2) sin(A'/2): no cancellation when A' is small (near vertex A), where the
  // printed form loses half the digits in sqrt(1 - q^2).
  // All angles from sin and cos of A'/2 and of alpha (one sin, one cos).
  const double h = 0.5 * u * area_, sh = std::sin(h), ch = std::cos(h);
  const double sSub = 2 * sh * ch, cSub = (ch - sh) * (ch + sh);  // sin A', cos A'
  const double s = sSub * cosAlpha_ - cSub * sinAlpha_, t = cSub * cosAlpha_ + sSub * sinAlpha_;  // of A' - alpha
  const double sah = sinAlpha_ * ch - cosAlpha_ * sh;  // sin(alpha - A'/2)
  const double uu = 2 * sah * sh, vv = s + sinAlpha_ * cosAB_;
  const double oneMinusQ =
      std::clamp(2 * sh * sh * (vv + 2 * sah * ch) / ((vv * s + uu * t) * sinAlpha_), 0.0, 2.0);
  const double q = 1 - oneMinusQ;
  const Vec3 cHat = q * a_ + std::sqrt(oneMinusQ * (2 - oneMinusQ)) * tC_;
  // Along arc B -> C', uniform in cos of the arc length from B.
  const double oneMinusZ = v * oneMinusDot(cHat, b_);
  const double z = 1 - oneMinusZ;
  const double sinZ = std::sqrt(std::max(0.0, oneMinusZ * (2 - oneMinusZ)));
  if (!(sinZ > 0)) return b_;
  return normalize(z * b_ + sinZ * orthogonalPart(cHat, b_));
}

Point2 SphericalTriangle::invert(Vec3 w) const {
  const double wb = oneMinusDot(w, b_);
  if (!(wb > 0)) return {0, 0};
  // C': where the great circle through B and w meets arc AC.
  Vec3 cHat = normalize(cross(cross(b_, w), cross(a_, c_)));
  if (dot(cHat, a_ + c_) < 0) cHat = -cHat;
  const double subDen = 1 + dot(a_, b_) + dot(b_, cHat) + dot(cHat, a_);
  const double sub = 2 * std::atan2(std::fabs(dot(a_, cross(b_, cHat))), subDen);
  return {std::clamp(sub / area_, 0.0, 1.0), std::clamp(wb / oneMinusDot(cHat, b_), 0.0, 1.0)};
}

Vec3 SphericalTriangle::pointAlong(Vec3 w) const {
  const double t = dot(n_, v0_ - p_) / dot(n_, w);
  return p_ + t * w;
}

// ---- spherical rectangle (Ureña, Fajardo, King 2013) -------------------------------------------
SphericalRectangle::SphericalRectangle(Vec3 p, Vec3 s, Vec3 ex, Vec3 ey) : p_(p) {
  const double lx = length(ex), ly = length(ey);
  if (!(lx > 0 && ly > 0) || std::fabs(dot(ex, ey)) > 1e-6 * lx * ly) return;
  x_ = (1 / lx) * ex, y_ = (1 / ly) * ey, z_ = cross(x_, y_);
  const Vec3 d = s - p;
  z0_ = dot(d, z_);
  if (z0_ > 0) z_ = -z_, z0_ = -z0_;  // the rectangle at z0 < 0
  if (!(z0_ < 0)) return;
  x0_ = dot(d, x_), y0_ = dot(d, y_), x1_ = x0_ + lx, y1_ = y0_ + ly;
  // Normals of the four planes through p and an edge, and the rectangle's angles between them.
  const Vec3 v00{x0_, y0_, z0_}, v01{x0_, y1_, z0_}, v10{x1_, y0_, z0_}, v11{x1_, y1_, z0_};
  const Vec3 n0 = normalize(cross(v00, v10)), n1 = normalize(cross(v10, v11));
  const Vec3 n2 = normalize(cross(v11, v01)), n3 = normalize(cross(v01, v00));
  auto angle = [](Vec3 a, Vec3 b) { return std::atan2(length(cross(a, b)), -dot(a, b)); };
  const double g0 = angle(n0, n1), g1 = angle(n1, n2), g2 = angle(n2, n3), g3 = angle(n3, n0);
  b0_ = n0.z, b1_ = n2.z;
  k_ = 2 * kPi - g2 - g3;
  area_ = g0 + g1 - k_;
  valid_ = area_ > 0 && std::isfinite(area_);
}

Vec3 SphericalRectangle::samplePoint(Point2 uv) const {
  const double u = std::clamp(uv.u, 0.0, 1.0), v = std::clamp(uv.v, 0.0, 1.0);
  // x of the cut whose left part has solid angle u * S (Ureña et al. 2013, sec. 4).
  const double au = u * area_ + k_;
  const double fu = (std::cos(au) * b0_ - b1_) / std::sin(au);
  double xu;
  if (!std::isfinite(fu)) {
    xu = 0;  // sin(au) = 0: the cut through the foot of the perpendicular
  } else {
    const double cu = clamp1(std::copysign(1.0, fu) / std::sqrt(fu * fu + b0_ * b0_));
    xu = -(cu * z0_) / std::sqrt(std::max(0.0, (1 - cu) * (1 + cu)));
  }
  xu = std::isfinite(xu) ? std::clamp(xu, x0_, x1_) : (xu > 0 ? x1_ : x0_);
  // y along the cut, uniform in h = y / sqrt(d^2 + y^2).
  const double d2 = xu * xu + z0_ * z0_;
  const double h0 = y0_ / std::sqrt(d2 + y0_ * y0_), h1 = y1_ / std::sqrt(d2 + y1_ * y1_);
  const double hv = h0 + v * (h1 - h0);
  const double yv = std::clamp(hv * std::sqrt(d2) / std::sqrt(std::max(1e-300, (1 - hv) * (1 + hv))), y0_, y1_);
  return p_ + xu * x_ + yv * y_ + z0_ * z_;
}

double SphericalRectangle::subArea(double xu) const {
  const double h = -z0_;
  auto corner = [h](double a, double b) { return std::atan(a * b / (h * std::sqrt(h * h + a * a + b * b))); };
  return corner(xu, y1_) - corner(xu, y0_) - corner(x0_, y1_) + corner(x0_, y0_);
}

Point2 SphericalRectangle::invertPoint(Vec3 q) const {
  const Vec3 d = q - p_;
  const double xu = std::clamp(dot(d, x_), x0_, x1_), yv = std::clamp(dot(d, y_), y0_, y1_);
  const double d2 = xu * xu + z0_ * z0_;
  const double h0 = y0_ / std::sqrt(d2 + y0_ * y0_), h1 = y1_ / std::sqrt(d2 + y1_ * y1_);
  const double h = yv / std::sqrt(d2 + yv * yv);
  return {std::clamp(subArea(xu) / area_, 0.0, 1.0), h1 > h0 ? std::clamp((h - h0) / (h1 - h0), 0.0, 1.0) : 0.0};
}

// ---- triangle lights ---------------------------------------------------------------------------
// The solid angle of both sides of MIS comes from unitTriangle (Van Oosterom-Strackee), the same
// arithmetic, so the decision and the pdf agree to the bit.
TriangleLightSample sampleTriangleLight(Vec3 p, Vec3 v0, Vec3 v1, Vec3 v2, Point2 uv, LightSampling mode) {
  TriangleLightSample out;
  const SphericalTriangle st(p, v0, v1, v2);
  const double omega = st.solidAngle();
  const bool solid = mode == LightSampling::SolidAngle || (mode == LightSampling::Auto && useSolidAngleSampling(omega));
  if (solid) {
    if (!st.valid()) return out;
    out.dir = st.sample(uv);
    out.point = st.pointAlong(out.dir);
    out.dist = length(out.point - p);
    out.pdf = 1 / omega;
    out.bySolidAngle = true;
    return out;
  }
  const double su = std::sqrt(std::clamp(uv.u, 0.0, 1.0)), v = std::clamp(uv.v, 0.0, 1.0);
  out.point = (1 - su) * v0 + (su * (1 - v)) * v1 + (su * v) * v2;
  const Vec3 d = out.point - p;
  const double d2 = norm2(d);
  out.dist = std::sqrt(d2);
  if (!(out.dist > 0)) return out;
  out.dir = (1 / out.dist) * d;
  const Vec3 n = cross(v1 - v0, v2 - v0);
  const double twiceArea = length(n);
  const double cosL = std::fabs(dot(n, out.dir)) / twiceArea;
  out.pdf = cosL > 0 ? d2 / (0.5 * twiceArea * cosL) : 0;
  return out;
}

namespace {
// Area sampling's solid-angle density of the light point q seen from p: d^2 / (area |cos|).
double areaPdf(Vec3 p, Vec3 q, Vec3 n, double area) {
  const Vec3 d = q - p;
  const double d2 = norm2(d);
  const double cosL = std::fabs(dot(n, d)) / (length(n) * std::sqrt(d2));
  return cosL > 0 ? d2 / (area * cosL) : 0;
}
}  // namespace

TriangleLightSample sampleRectangleLight(Vec3 p, Vec3 s, Vec3 ex, Vec3 ey, Point2 uv, LightSampling mode) {
  TriangleLightSample out;
  const SphericalRectangle sr(p, s, ex, ey);
  const double omega = sr.valid() ? sr.solidAngle() : 0;
  const bool solid = mode == LightSampling::SolidAngle || (mode == LightSampling::Auto && useSolidAngleSampling(omega));
  if (solid) {
    if (!sr.valid()) return out;
    out.point = sr.samplePoint(uv);
    out.pdf = 1 / omega;
    out.bySolidAngle = true;
  } else {
    out.point = s + std::clamp(uv.u, 0.0, 1.0) * ex + std::clamp(uv.v, 0.0, 1.0) * ey;
    const Vec3 n = cross(ex, ey);
    out.pdf = areaPdf(p, out.point, n, length(n));
  }
  out.dist = length(out.point - p);
  if (!(out.dist > 0)) return TriangleLightSample{};
  out.dir = (1 / out.dist) * (out.point - p);
  return out;
}

double rectangleLightPdf(Vec3 p, Vec3 s, Vec3 ex, Vec3 ey, Vec3 q, LightSampling mode) {
  const SphericalRectangle sr(p, s, ex, ey);
  const double omega = sr.valid() ? sr.solidAngle() : 0;
  if (mode == LightSampling::SolidAngle || (mode == LightSampling::Auto && useSolidAngleSampling(omega)))
    return omega > 0 ? 1 / omega : 0;
  const Vec3 n = cross(ex, ey);
  return areaPdf(p, q, n, length(n));
}

double triangleLightPdf(Vec3 p, Vec3 v0, Vec3 v1, Vec3 v2, Vec3 q, LightSampling mode) {
  const double omega = unitTriangle(p, v0, v1, v2).omega;
  if (mode == LightSampling::SolidAngle || (mode == LightSampling::Auto && useSolidAngleSampling(omega)))
    return omega > 0 ? 1 / omega : 0;
  const Vec3 d = q - p;
  const double d2 = norm2(d);
  const Vec3 n = cross(v1 - v0, v2 - v0);
  const double twiceArea = length(n);
  const double cosL = std::fabs(dot(n, d)) / (twiceArea * std::sqrt(d2));
  return cosL > 0 ? d2 / (0.5 * twiceArea * cosL) : 0;
}

}  // namespace sph
