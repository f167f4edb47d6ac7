#include "renderer/env.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sph::render {

std::string_view toString(EnvMapping m) {
  switch (m) {
    case EnvMapping::EqualArea: return "equal-area";
    case EnvMapping::LatLong: return "latlong";
    case EnvMapping::MitsubaLatLong: return "mitsuba-latlong";
  }
  return "?";
}
EnvMapping parseEnvMapping(std::string_view s) {
  for (const EnvMapping m : {EnvMapping::EqualArea, EnvMapping::LatLong, EnvMapping::MitsubaLatLong})
    if (s == toString(m)) return m;
  throw std::invalid_argument("unknown environment mapping '" + std::string(s) +
                              "' (valid: equal-area, latlong, mitsuba-latlong)");
}

// Clarberg's map: |u| + |v| <= 1 (in [-1, 1]^2) is the +z hemisphere; the distance r from the
// diagonal's outer corner gives z = +-(1 - r^2), and the position along it the azimuth.
V3 equalAreaSquareToSphere(Uv p) {
  const float u = 2 * p.u - 1, v = 2 * p.v - 1;
  const float au = std::fabs(u), av = std::fabs(v);
  const float sd = 1 - (au + av);  // signed distance from the diagonal: > 0 in the +z hemisphere
  const float r = 1 - std::fabs(sd);
  const float phi = r == 0 ? kPi / 4 : ((av - au) / r + 1) * (kPi / 4);
  const float z = std::copysign(1 - r * r, sd);
  const float sinTheta = r * std::sqrt(std::max(0.0f, 2 - r * r));
  return {std::copysign(std::cos(phi), u) * sinTheta, std::copysign(std::sin(phi), v) * sinTheta, z};
}

Uv equalAreaSphereToSquare(V3 d) {
  const float x = std::fabs(d.x), y = std::fabs(d.y), z = std::fabs(d.z);
  const float r = std::sqrt(std::max(0.0f, 1 - z));
  const float a = std::max(x, y), b = std::min(x, y);
  float phi = a == 0 ? 0 : std::atan(b / a) * (2 / kPi);  // in [0, 1] over the first octant's 45 degrees
  if (x < y) phi = 1 - phi;
  float v = phi * r, u = r - v;
  if (d.z < 0) {  // the -z hemisphere: the outer triangles, mirrored across the diagonal
    std::swap(u, v);
    u = 1 - u, v = 1 - v;
  }
  u = std::copysign(u, d.x), v = std::copysign(v, d.y);
  return {std::clamp(0.5f * (u + 1), 0.0f, 1.0f), std::clamp(0.5f * (v + 1), 0.0f, 1.0f)};
}

V3 latLongToSphere(Uv p) {
  const float phi = 2 * kPi * p.u, theta = kPi * p.v;
  const float st = std::sin(theta);
  return {std::sin(phi) * st, std::cos(theta), -std::cos(phi) * st};
}

Uv sphereToLatLong(V3 d) {
  float u = std::atan2(d.x, -d.z) * (0.5f / kPi);
  u -= std::floor(u);
  const float v = std::acos(std::clamp(d.y, -1.0f, 1.0f)) * kInvPi;
  return {std::min(u, 1.0f), std::clamp(v, 0.0f, 1.0f)};
}

PiecewiseConstant2D::PiecewiseConstant2D(const std::vector<double>& f, int nu, int nv) : nu_(nu), nv_(nv) {
  if (nu < 1 || nv < 1 || f.size() != size_t(nu) * size_t(nv))
    throw std::invalid_argument("piecewise-constant density: " + std::to_string(f.size()) + " values for " +
                                std::to_string(nu) + "x" + std::to_string(nv) + " cells");
  rowCdf_.assign(size_t(nv) + 1, 0.0);
  colCdf_.assign(size_t(nv) * (size_t(nu) + 1), 0.0);
  double total = 0;
  for (int y = 0; y < nv; ++y) {
    double* c = colCdf_.data() + size_t(y) * (size_t(nu) + 1);
    for (int x = 0; x < nu; ++x) {
      const double v = f[size_t(y) * nu + x];
      if (!(v >= 0) || !std::isfinite(v)) throw std::invalid_argument("piecewise-constant density: a negative or non-finite value");
      c[x + 1] = c[x] + v;
    }
    const double row = c[nu];
    for (int x = 1; x <= nu; ++x) c[x] = row > 0 ? c[x] / row : double(x) / nu;
    c[nu] = 1;
    rowCdf_[size_t(y) + 1] = rowCdf_[size_t(y)] + row;
    total += row;
  }
  if (!(total > 0)) throw std::invalid_argument("piecewise-constant density: all values are zero");
  for (int y = 1; y <= nv; ++y) rowCdf_[size_t(y)] /= total;
  rowCdf_[size_t(nv)] = 1;
  const double mean = total / (double(nu) * nv);
  density_.resize(f.size());
  for (size_t i = 0; i < f.size(); ++i) density_[i] = float(f[i] / mean);
}

int PiecewiseConstant2D::find(const double* cdf, int n, double u) {
  // The last i with cdf[i] <= u, kept inside [0, n - 1]; cells of zero mass are never chosen
  // (u < 1 lands past equal consecutive values).
  const int i = int(std::upper_bound(cdf, cdf + n + 1, u) - cdf) - 1;
  return std::clamp(i, 0, n - 1);
}

Uv PiecewiseConstant2D::sample(float u1, float u2, float& pdf) const {
  const double a = std::min(double(u1), 1.0 - 1e-12), b = std::min(double(u2), 1.0 - 1e-12);
  const int y = find(rowCdf_.data(), nv_, a);
  const double* c = colCdf_.data() + size_t(y) * (size_t(nu_) + 1);
  const int x = find(c, nu_, b);
  const double dy = rowCdf_[size_t(y) + 1] - rowCdf_[size_t(y)], dx = c[x + 1] - c[x];
  const double fy = dy > 0 ? (a - rowCdf_[size_t(y)]) / dy : 0.5, fx = dx > 0 ? (b - c[x]) / dx : 0.5;
  // Kept strictly inside the cell, so that pdf() at the returned point names the same cell.
  const double lo = 1e-6, hi = 1 - 1e-6;
  Uv p{float((x + std::clamp(fx, lo, hi)) / nu_), float((y + std::clamp(fy, lo, hi)) / nv_)};
  pdf = density_[size_t(y) * nu_ + x];
  return p;
}

float PiecewiseConstant2D::pdf(Uv p) const {
  const int x = std::clamp(int(p.u * float(nu_)), 0, nu_ - 1), y = std::clamp(int(p.v * float(nv_)), 0, nv_ - 1);
  return density_[size_t(y) * nu_ + x];
}

EnvironmentMap::EnvironmentMap(image::Image texels, EnvMapping mapping, const Frame& toWorld)
    : img_(std::move(texels)), mapping_(mapping), toWorld_(toWorld) {
  image::checkShape(img_);
  checkTexels();
  const int w = img_.width, h = img_.height;
  dist_ = gridTexels() ? PiecewiseConstant2D(cellDensity(), w, h - 1) : PiecewiseConstant2D(cellDensity(), w, h);
  double sa = 0, sum[3] = {0, 0, 0};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double omega = texelSolidAngle(x, y);
      for (int c = 0; c < 3; ++c) sum[c] += img_.at(x, y, c) * omega;
      sa += omega;
    }
  average_ = V3(float(sum[0] / sa), float(sum[1] / sa), float(sum[2] / sa));
}

void EnvironmentMap::checkTexels() const {
  if (gridTexels() && (img_.width < 2 || img_.height < 3))
    throw std::invalid_argument(img_.name + ": a mitsuba-latlong map needs at least 2 x 3 texels (Mitsuba's envmap), not " +
                                std::to_string(img_.width) + " x " + std::to_string(img_.height));
  for (int y = 0; y < img_.height; ++y)
    for (int x = 0; x < img_.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const float t = img_.at(x, y, c);
        if (!std::isfinite(t) || t < 0)
          throw std::invalid_argument(img_.name + ": texel (" + std::to_string(x) + ", " + std::to_string(y) +
                                      ") is negative or not finite (an environment's radiance must be >= 0)");
      }
}

// Density in (u, v) proportional to the radiance per unit of (u, v) area (see env.h).
std::vector<double> EnvironmentMap::cellDensity() const {
  const int w = img_.width, h = img_.height, rows = gridTexels() ? h - 1 : h;
  const auto mean = [&](int x, int y) { return img_.at(x, y, 0) / 3.0 + img_.at(x, y, 1) / 3.0 + img_.at(x, y, 2) / 3.0; };
  std::vector<double> f(size_t(w) * rows);
  for (int y = 0; y < rows; ++y) {
    const double jac = mapping_ == EnvMapping::EqualArea ? 1.0 : std::sin(kPi * (y + 0.5) / rows);
    for (int x = 0; x < w; ++x) {
      double m = mean(x, y);
      if (gridTexels()) m = std::max({m, mean((x + 1) % w, y), mean(x, y + 1), mean((x + 1) % w, y + 1)});
      f[size_t(y) * w + x] = m * jac;
    }
  }
  return f;
}

double EnvironmentMap::texelSolidAngle(int x, int y) const {
  (void)x;
  const int w = img_.width, h = img_.height;
  if (mapping_ == EnvMapping::EqualArea) return 4 * M_PI / (double(w) * h);
  if (mapping_ == EnvMapping::LatLong) return 2 * M_PI / w * (std::cos(M_PI * y / h) - std::cos(M_PI * (y + 1) / h));
  // A grid point's band: halfway to the neighbouring rows, the poles' rows half as wide.
  const double lo = std::max(0.0, y - 0.5) / (h - 1), hi = std::min(h - 1.0, y + 0.5) / (h - 1);
  return 2 * M_PI / w * (std::cos(M_PI * lo) - std::cos(M_PI * hi));
}

Uv EnvironmentMap::texelPosition(int x, int y) const {
  const float u = (x + 0.5f) / float(img_.width);
  return {u, gridTexels() ? float(y) / float(img_.height - 1) : (y + 0.5f) / float(img_.height)};
}

Uv EnvironmentMap::uvOf(V3 l) const { return mapping_ == EnvMapping::EqualArea ? equalAreaSphereToSquare(l) : sphereToLatLong(l); }
V3 EnvironmentMap::dirOf(Uv p) const { return mapping_ == EnvMapping::EqualArea ? equalAreaSquareToSphere(p) : latLongToSphere(p); }

V3 EnvironmentMap::texel(Uv p) const {
  const int x = std::clamp(int(p.u * float(img_.width)), 0, img_.width - 1);
  const int y = std::clamp(int(p.v * float(img_.height)), 0, img_.height - 1);
  return texelAt(x, y);
}

V3 EnvironmentMap::bilinear(Uv p) const {
  const int w = img_.width, h = img_.height;
  float u = p.u - halfTexelU();
  u -= std::floor(u);
  const float fx = u * float(w), fy = std::clamp(p.v, 0.0f, 1.0f) * float(h - 1);
  const int x = std::min(int(fx), w - 1), y = std::min(int(fy), h - 2);
  const float ax = fx - float(x), ay = fy - float(y);
  const int x1 = (x + 1) % w;  // the repeated first column
  const V3 top = texelAt(x, y) * (1 - ax) + texelAt(x1, y) * ax;
  const V3 bottom = texelAt(x, y + 1) * (1 - ax) + texelAt(x1, y + 1) * ax;
  return top * (1 - ay) + bottom * ay;
}

V3 EnvironmentMap::radiance(V3 d) const {
  const Uv p = uvOf(toWorld_.toLocal(d));
  return gridTexels() ? bilinear(p) : texel(p);
}

EnvironmentMap::Sample EnvironmentMap::sample(float u1, float u2) const {
  // The density and radiance are those of the direction as pdf() and radiance() find it (its
  // own cell after the round trip through the mapping), so next-event estimation and a BSDF ray
  // that escapes in the same direction weigh it identically in MIS.
  Sample s;
  float pdfUv = 0;
  Uv p = dist_.sample(u1, u2, pdfUv);
  if (gridTexels()) p.u = p.u + halfTexelU() - (p.u + halfTexelU() >= 1 ? 1.0f : 0.0f);
  s.wi = toWorld_.toWorld(dirOf(p));
  s.pdf = pdf(s.wi);
  s.texel = radiance(s.wi);
  return s;
}

float EnvironmentMap::pdf(V3 d) const {
  const V3 l = toWorld_.toLocal(d);
  Uv p = uvOf(l);
  if (gridTexels()) {
    p.u -= halfTexelU();
    p.u -= std::floor(p.u);
  }
  const float pdfUv = dist_.pdf(p);
  if (mapping_ == EnvMapping::EqualArea) return pdfUv * (0.25f * kInvPi);
  // sin(theta) from the components around the pole axis: accurate near the poles, where 1 - y^2
  // rounds to 0.
  const float sinTheta = std::sqrt(l.x * l.x + l.z * l.z);
  return sinTheta > 0 ? pdfUv / (2 * kPi * kPi * sinTheta) : 0;
}

double EnvironmentMap::upIlluminance() const {
  // Sum over texels of L cos(theta) d(omega), with cos at the texel centre (each texel's exact
  // solid angle); pbrt-v4 (lights.cpp) sums the same with 2 pi / (w h) as the texel's solid
  // angle, half the equal-area map's 4 pi / (w h). A grid point's band has cos(theta) d(omega)
  // integrated exactly: (2 pi / w) (sin^2 theta_hi - sin^2 theta_lo) / 2 over its upper part.
  double e = 0;
  const int w = img_.width, h = img_.height;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double lum = luminance(texelAt(x, y));
      if (gridTexels()) {
        const double lo = std::min(0.5, std::max(0.0, y - 0.5) / (h - 1)), hi = std::min(0.5, (y + 0.5) / (h - 1));
        const double slo = std::sin(M_PI * lo), shi = std::sin(M_PI * hi);
        e += lum * (M_PI / w * (shi * shi - slo * slo));
        continue;
      }
      const V3 l = dirOf(texelPosition(x, y));
      const float up = mapping_ == EnvMapping::EqualArea ? l.z : l.y;
      if (up <= 0) continue;
      e += lum * up * texelSolidAngle(x, y);
    }
  return e;
}

}  // namespace sph::render
