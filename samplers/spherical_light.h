// Solid-angle sampling of planar area lights from a shading point p: spherical triangles (Arvo
// 1995, "Stratified Sampling of Spherical Triangles", SIGGRAPH) and spherical rectangles (Ureña,
// Fajardo, King 2013, "An Area-Preserving Parametrization for Spherical Rectangles", EGSR).
// Both maps are area-preserving from [0,1]^2 onto the set of directions under which p sees the
// light, so the density is exactly 1 / (solid angle) and a stratified (u, v) gives stratified
// directions.
//
// The quadrangle cells of quad-sep-ea are one spherical rectangle each: the map of
// cube::mapCanonical(Quadrangle, EqualArea) is SphericalRectangle's map for the observer at the
// origin and the rectangle [0,1]^2 on the face x = 1, written in a closed form that the cell's
// geometry allows (tests check the two agree to 1e-12). The triangle cells of tri-sep-ea are cut
// along great circles through a point outside the cell (x = a z), not through a vertex as in
// Arvo's map, so they are a different parametrisation of the same kind.
//
// Fallback to area sampling (documented switch): solid-angle sampling is used when the solid
// angle lies in [kMinSolidAngle, kMaxSolidAngle]. Below, the light looks like a point (the area
// pdf in solid angle varies by < 2 % over a light of angular radius sqrt(1e-3/pi) = 1 degree, so
// there is nothing to gain and the maps' 1 - cos terms lose digits); above, p is nearly on the
// light's plane over its interior, where the spherical polygon approaches a hemisphere with
// vertex angles near pi and the maps' sin(angle) divisions lose precision. Both ends also take
// in the grazing cases: a point near the light's plane sees it either under a tiny solid angle
// (outside the polygon) or under nearly 2 pi (over it). The switch depends only on the geometry
// (p and the light), so the light-hit side of MIS computes the same decision and pdf.
#pragma once
#include "samplers/vec3.h"

namespace sph {

inline constexpr double kMinSolidAngle = 1e-3;                        // steradians
inline constexpr double kMaxSolidAngle = 2 * 3.14159265358979323846 - 0.05;  // steradians
inline bool useSolidAngleSampling(double solidAngle) {
  return solidAngle >= kMinSolidAngle && solidAngle <= kMaxSolidAngle;
}

// Solid angle of triangle (v0, v1, v2) seen from p (either side), Van Oosterom & Strackee 1983,
// "The Solid Angle of a Plane Triangle", IEEE Trans. Biomed. Eng. 30(2):
//   tan(Omega / 2) = |a . (b x c)| / (|a||b||c| + (a.b)|c| + (a.c)|b| + (b.c)|a|), a = v0 - p, ...
// One atan2, accurate for tiny and nearly hemispherical triangles alike.
double triangleSolidAngle(Vec3 p, Vec3 v0, Vec3 v1, Vec3 v2);
// Solid angle of the rectangle s + [0,1] ex + [0,1] ey (ex orthogonal to ey) seen from p, from
// the closed form of a rectangle with one corner at the foot of the perpendicular,
// atan(a b / (h sqrt(h^2 + a^2 + b^2))), combined over the four corners with signs.
double rectangleSolidAngle(Vec3 p, Vec3 s, Vec3 ex, Vec3 ey);

// The spherical triangle under which p sees the triangle (v0, v1, v2).
class SphericalTriangle {
 public:
  SphericalTriangle(Vec3 p, Vec3 v0, Vec3 v1, Vec3 v2);
  // False when p lies in the triangle's plane (or the triangle is degenerate): nothing to sample.
  bool valid() const { return valid_; }
  // Van Oosterom-Strackee on the unit vertex directions.
  double solidAngle() const { return area_; }
  double pdf() const { return 1.0 / area_; }
  // Unit direction from p for (u, v) in [0,1]^2: u sweeps the sub-triangle (A, B, C') with C' on
  // arc AC and area u * solidAngle; v runs along the arc from B to C' uniformly in cos.
  Vec3 sample(Point2 uv) const;
  // Inverse of sample() for a direction inside the spherical triangle.
  Point2 invert(Vec3 w) const;
  // Where the ray p + t w meets the triangle's plane (t > 0 for w inside).
  Vec3 pointAlong(Vec3 w) const;

 private:
  Vec3 p_, v0_, n_;  // plane of the triangle
  Vec3 a_, b_, c_;   // unit vertex directions
  Vec3 tC_;          // unit tangent of arc AC at A: C = cos(b) A + sin(b) tC
  double area_ = 0, cosAB_ = 0, sinAlpha_ = 0, cosAlpha_ = 0;
  bool valid_ = false;
};

// The spherical rectangle under which p sees the rectangle s + [0,1] ex + [0,1] ey.
class SphericalRectangle {
 public:
  SphericalRectangle(Vec3 p, Vec3 s, Vec3 ex, Vec3 ey);
  // False when ex, ey are not orthogonal (relative 1e-6), an edge is zero, or p is in the plane.
  bool valid() const { return valid_; }
  double solidAngle() const { return area_; }
  double pdf() const { return 1.0 / area_; }
  // The point on the rectangle for (u, v) in [0,1]^2 (u along ex, v along ey); its direction
  // from p is distributed with density 1 / solidAngle.
  Vec3 samplePoint(Point2 uv) const;
  Vec3 sample(Point2 uv) const { return normalize(samplePoint(uv) - p_); }
  // Inverse: (u, v) of a point of the rectangle.
  Point2 invertPoint(Vec3 q) const;

 private:
  Vec3 p_, x_, y_, z_;  // local frame: x along ex, y along ey, z towards the far side from p
  double x0_ = 0, x1_ = 0, y0_ = 0, y1_ = 0, z0_ = 0;
  double b0_ = 0, b1_ = 0, k_ = 0, area_ = 0;
  bool valid_ = false;
  double subArea(double xu) const;  // solid angle of [x0, xu] x [y0, y1]
};

// One light sample for next-event estimation: a point on a triangle light and the density of its
// direction from p w.r.t. solid angle. Auto: solid-angle sampling where useSolidAngleSampling()
// holds for the light's solid angle, else area sampling (uniform point, Shirley's square-root
// map: q = (1 - sqrt u) v0 + sqrt u (1 - v) v1 + sqrt u v v2), whose solid-angle density is
// d^2 / (area |cos theta_light|).
enum class LightSampling { Area, SolidAngle, Auto };
struct TriangleLightSample {
  Vec3 point;      // on the triangle
  Vec3 dir;        // unit, from p towards point
  double dist = 0;
  double pdf = 0;  // solid angle; 0 when p sees the light edge-on (no contribution)
  bool bySolidAngle = false;
};
TriangleLightSample sampleTriangleLight(Vec3 p, Vec3 v0, Vec3 v1, Vec3 v2, Point2 uv, LightSampling mode);
// The density sampleTriangleLight() has for the direction from p through the light point q
// (the light-hit side of MIS): the same decision from the same geometry.
double triangleLightPdf(Vec3 p, Vec3 v0, Vec3 v1, Vec3 v2, Vec3 q, LightSampling mode);
// The same for the rectangle s + [0,1] ex + [0,1] ey (ex orthogonal to ey): spherical rectangles
// (Ureña et al. 2013) or a uniform point q = s + u ex + v ey, with the same switch.
TriangleLightSample sampleRectangleLight(Vec3 p, Vec3 s, Vec3 ex, Vec3 ey, Point2 uv, LightSampling mode);
double rectangleLightPdf(Vec3 p, Vec3 s, Vec3 ex, Vec3 ey, Vec3 q, LightSampling mode);

}  // namespace sph
