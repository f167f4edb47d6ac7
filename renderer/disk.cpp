// The analytic disk (scene.h Disk): construction from an affine map, the exact ray intersection
// in object space, surface parameters and uniform area sampling.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "renderer/scene.h"

namespace sph::render {

namespace {

// x = m (p, w): the linear part (w = 0) or the affine map (w = 1) of a row-major 3 x 4 matrix.
void apply(const double m[12], const double p[3], double w, double out[3]) {
  for (size_t i = 0; i < 3; ++i) out[i] = m[4 * i] * p[0] + m[4 * i + 1] * p[1] + m[4 * i + 2] * p[2] + m[4 * i + 3] * w;
}

// The inverse of a row-major 3 x 4 affine map (false: singular or not finite).
bool invertAffine(const double m[12], double out[12]) {
  const double a = m[0], b = m[1], c = m[2], d = m[4], e = m[5], f = m[6], g = m[8], h = m[9], k = m[10];
  const double A = e * k - f * h, B = f * g - d * k, C = d * h - e * g;
  const double det = a * A + b * B + c * C;
  if (!(std::fabs(det) > 0) || !std::isfinite(det)) return false;
  const double inv[9] = {A / det, (c * h - b * k) / det, (b * f - c * e) / det,
                         B / det, (a * k - c * g) / det, (c * d - a * f) / det,
                         C / det, (b * g - a * h) / det, (a * e - b * d) / det};
  const double t[3] = {m[3], m[7], m[11]};
  for (size_t i = 0; i < 3; ++i) {
    for (size_t j = 0; j < 3; ++j) out[4 * i + j] = inv[3 * i + j];
    out[4 * i + 3] = -(inv[3 * i] * t[0] + inv[3 * i + 1] * t[1] + inv[3 * i + 2] * t[2]);
  }
  for (int i = 0; i < 12; ++i)
    if (!std::isfinite(out[i])) return false;
  return true;
}

}  // namespace

Disk makeDisk(const double m[12], float radius, float innerRadius, float height, float phiMax, bool flip, uint32_t material) {
  if (!(radius > innerRadius) || !(innerRadius >= 0) || !std::isfinite(radius))
    throw std::invalid_argument("needs radius > innerradius >= 0, both finite");
  if (!std::isfinite(height)) throw std::invalid_argument("height must be finite");
  if (!(phiMax > 0 && phiMax <= 2 * kPi)) throw std::invalid_argument("phimax must be in (0, 360] degrees");
  Disk dk;
  for (int i = 0; i < 12; ++i) dk.toWorld[i] = m[i];
  if (!invertAffine(m, dk.toObject)) throw std::invalid_argument("the transform is singular");
  dk.radius = radius, dk.innerRadius = innerRadius, dk.height = height, dk.phiMax = phiMax, dk.material = material;
  // The normal: the inverse transpose of the map applied to +z, i.e. the third row of the inverse.
  const double nx = dk.toObject[8], ny = dk.toObject[9], nz = dk.toObject[10];
  const double nl = std::sqrt(nx * nx + ny * ny + nz * nz), s = flip ? -1 / nl : 1 / nl;
  dk.n = {float(nx * s), float(ny * s), float(nz * s)};
  // In-plane area scale |A e_x x A e_y|, and the object area of the annulus sector.
  const double ux = m[0], uy = m[4], uz = m[8], vx = m[1], vy = m[5], vz = m[9];
  const double cx = uy * vz - uz * vy, cy = uz * vx - ux * vz, cz = ux * vy - uy * vx;
  const double r = radius, ri = innerRadius;
  dk.area = float(0.5 * double(phiMax) * (r * r - ri * ri) * std::sqrt(cx * cx + cy * cy + cz * cz));
  // Bounds of the whole disk's ellipse: centre +- r sqrt(A_i0^2 + A_i1^2) per axis.
  const double c[3] = {0, 0, height};
  double wc[3];
  apply(m, c, 1, wc);
  float big = 0;
  for (size_t i = 0; i < 3; ++i) {
    const double ext = r * std::sqrt(m[4 * i] * m[4 * i] + m[4 * i + 1] * m[4 * i + 1]);
    const double pad = 1e-6 * (std::fabs(wc[i]) + ext) + 1e-30;
    dk.lo[i] = float(wc[i] - ext - pad), dk.hi[i] = float(wc[i] + ext + pad);
    big = std::max(big, std::max(std::fabs(dk.lo[i]), std::fabs(dk.hi[i])));
  }
  dk.scale = big;
  if (!isFinite(dk.n) || !(dk.area > 0) || !std::isfinite(dk.area) || !isFinite(dk.lo) || !isFinite(dk.hi))
    throw std::invalid_argument("the transformed disk is degenerate or not finite");
  return dk;
}

bool Disk::intersect(const float o[3], const float d[3], double tnear, double tfar, double& t, double& x, double& y) const {
  const double od[3] = {o[0], o[1], o[2]}, dd[3] = {d[0], d[1], d[2]};
  double oo[3], ddo[3];
  apply(toObject, od, 1, oo);
  apply(toObject, dd, 0, ddo);
  // The map is affine, so the ray's parameter t is the same in both spaces.
  if (ddo[2] == 0) return false;
  t = (double(height) - oo[2]) / ddo[2];
  if (!(t > tnear && t < tfar)) return false;
  x = oo[0] + t * ddo[0], y = oo[1] + t * ddo[1];
  const double r2 = x * x + y * y, r = radius, ri = innerRadius;
  if (r2 > r * r || r2 < ri * ri) return false;
  if (phiMax < 2 * kPi) {
    double phi = std::atan2(y, x);
    if (phi < 0) phi += 2 * std::numbers::pi;
    if (phi > phiMax) return false;
  }
  return true;
}

V3 Disk::pointAt(double x, double y) const {
  const double p[3] = {x, y, height};
  double w[3];
  apply(toWorld, p, 1, w);
  return {float(w[0]), float(w[1]), float(w[2])};
}

void Disk::surfaceUv(float x, float y, float& u, float& v) const {
  float phi = std::atan2(y, x);
  if (phi < 0) phi += 2 * kPi;
  const float r = std::sqrt(x * x + y * y);
  if (uv == Uv::Mitsuba) {
    // Mitsuba's (r, phi / 2 pi), whose images have v = 0 at the top row: in the renderer's
    // texture coordinates (v = 0 at the bottom row, as pbrt-v4) the same texel is 1 - v.
    u = r, v = 1.0f - phi * (0.5f * kInvPi);
    return;
  }
  u = phi / phiMax, v = (radius - r) / (radius - innerRadius);
}

V3 Disk::sampleArea(float u1, float u2) const {
  double x, y;
  if (innerRadius == 0 && phiMax >= 2 * kPi) {
    // Shirley and Chiu's concentric map of [0, 1)^2 onto the unit disk (pbrt-v4's
    // SampleUniformDiskConcentric): area-preserving, low distortion.
    const double a = 2.0 * u1 - 1, b = 2.0 * u2 - 1;
    if (a == 0 && b == 0) return pointAt(0, 0);
    const double q = std::numbers::pi / 4;
    const bool first = std::fabs(a) > std::fabs(b);
    const double rr = first ? a : b, theta = first ? q * (b / a) : 2 * q - q * (a / b);
    x = double(radius) * rr * std::cos(theta), y = double(radius) * rr * std::sin(theta);
  } else {
    const double ri = innerRadius, r = radius;
    const double rs = std::sqrt(ri * ri + double(u1) * (r * r - ri * ri)), phi = double(u2) * phiMax;
    x = rs * std::cos(phi), y = rs * std::sin(phi);
  }
  return pointAt(x, y);
}

}  // namespace sph::render
