// Light sampling for next-event estimation: the choice of one light by power (Scene::lights,
// lightCdf), a point or direction on it (emissive triangles, spheres and disks, point, spot and distant
// lights, the environment), and the solid-angle pdfs the MIS weights need, both for a
// sampled light and for an emitter that a BSDF-sampled ray hits. F: the effect bits of the
// integrator variant; the light kinds outside F are compiled out. A constant environment is
// sampled over the whole sphere by the sphere method (its sets come from the pixel's direction
// source, samplers/pixel_sampler.h), an image-based one by its map (renderer/env.h).
#pragma once
#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <unordered_map>
#include <vector>

#include "renderer/light_bvh.h"
#include "renderer/rays.h"
#include "renderer/render.h"
#include "samplers/spherical_light.h"
#include "renderer/scene.h"
#include "renderer/vecmath.h"

namespace sph::render {

// The fields other than index, dist, pdf and delta are set only where they apply (pdf = 0: none).
struct LightSample {
  size_t index = 0;  // into Scene::lights
  V3 wi;             // unit direction from the shading point towards the light
  V3 Le;             // radiance arriving along -wi (point lights: intensity / distance^2)
  V3 q, nL;          // point and normal on the light (area lights)
  float qScale;      // ray-offset scale of q (see Hit::scale)
  float dist = INFINITY;  // distance to q (INFINITY: environment)
  float dist2;       // its square as computed (the pdfs use it, not dist * dist)
  float pdf = 0;     // solid-angle density including the light choice (point light: the choice only)
  bool delta = false;  // point light: no MIS
};

template <uint32_t F>
class LightSampler {
 public:
  LightSampler(const Scene& s, const Method& m, LightSampling mode, LightSelection sel = LightSelection::Power)
      : s_(s), method_(m), solidAngle_(mode == LightSampling::SolidAngle), sel_(sel) {
    if (solidAngle_) findRectangles();
    sphereLight_.assign(s.spheres.size(), 0);
    diskLight_.assign(s.disks.size(), 0);
    for (size_t i = 0; i < s.lights.size(); ++i) {
      const LightRef& l = s.lights[i];
      if (l.kind == LightRef::SphereL) sphereLight_[l.a] = uint32_t(i);
      if (l.kind == LightRef::DiskL) diskLight_[l.a] = uint32_t(i);
      if (l.kind == LightRef::Triangle && sel != LightSelection::Power) faceLight_[&s.meshes[l.a].faces[l.b]] = uint32_t(i);
    }
    if (sel == LightSelection::Bvh) bvh_.emplace(s);
  }

  bool empty() const { return s_.lights.empty(); }

  // One light chosen with uSel (by power, uniformly, or by the light BVH from p with shading
  // normal n), and a point of it from (u1, u2), seen from p. pdf = 0: no light was chosen.
  // envDir() is the sphere method's direction for a constant environment (a DirectionSample).
  template <class EnvDir>
  [[gnu::always_inline]] LightSample sample(V3 p, V3 n, float uSel, float u1, float u2, EnvDir&& envDir) const {
    LightSample ls;
    const Pick pick = choose(p, n, uSel);
    ls.index = pick.index;
    if (!(pick.pmf > 0)) return ls;
    const LightRef& lr = s_.lights[ls.index];
    const float pSel = pick.pmf;
    switch (lr.kind) {
      case LightRef::Triangle:
        if constexpr ((F & kAreaLight) != 0) sampleTriangle(lr, p, n, pSel, u1, u2, ls);
        break;
      case LightRef::SphereL:
        if constexpr ((F & kAreaLight) != 0 && (F & kSpheres) != 0) {
          const Sphere& sp = s_.spheres[lr.a];
          ls.Le = s_.materials[sp.material].emission;
          ls.qScale = sp.offsetScale();
          if (solidAngle_) {
            if (const SphereCone c = SphereCone::of(sp, p); c.valid) {
              ls.nL = c.sampleNormal(u1, u2);
              ls.q = sp.center + sp.radius * ls.nL;
              towards(p, ls);
              ls.pdf = float(double(pSel) * c.pdf());
              break;
            }
          }
          ls.nL = uniformSphere(u1, u2);
          ls.q = sp.center + sp.radius * ls.nL;
          towards(p, ls);
          ls.pdf = pSel / (4 * kPi * sp.radius * sp.radius) * ls.dist2 / std::fabs(dot(ls.nL, ls.wi));
        }
        break;
      case LightRef::DiskL:
        if constexpr ((F & kAreaLight) != 0 && (F & kDisks) != 0) {
          // By area (both sampling modes): pbrt-v4's Disk::Sample, the area pdf as solid angle.
          const Disk& dk = s_.disks[lr.a];
          ls.Le = s_.materials[dk.material].emission;
          ls.qScale = dk.scale;
          ls.q = dk.sampleArea(u1, u2);
          ls.nL = dk.n;
          towards(p, ls);
          ls.pdf = pSel / dk.area * ls.dist2 / std::fabs(dot(ls.nL, ls.wi));
        }
        break;
      case LightRef::Point:
        if constexpr ((F & kPointLight) != 0) {
          const PointLight& pl = s_.pointLights[lr.a];
          ls.q = pl.position;
          towards(p, ls);
          ls.Le = pl.intensity * (1.0f / ls.dist2);
          ls.pdf = pSel;
          ls.delta = true;
        }
        break;
      case LightRef::Spot:
        if constexpr ((F & kSpotLight) != 0) {
          const SpotLight& sl = s_.spotLights[lr.a];
          ls.q = sl.position;
          towards(p, ls);
          const float falloff = sl.falloff(-ls.wi);
          ls.Le = sl.intensity * (falloff / ls.dist2);
          ls.pdf = falloff > 0 ? pSel : 0.0f;  // outside the cone: nothing to trace
          ls.delta = true;
        }
        break;
      case LightRef::Distant:
        if constexpr ((F & kDistantLight) != 0) {
          const DistantLight& dl = s_.distantLights[lr.a];
          ls.wi = dl.toLight;
          ls.Le = dl.radiance;
          ls.pdf = pSel;
          ls.delta = true;
        }
        break;
      case LightRef::Env:
        if constexpr ((F & kEnvLight) != 0) {
          if (s_.envMap) {
            const EnvironmentMap::Sample e = s_.envMap->sample(u1, u2);
            ls.wi = e.wi, ls.Le = s_.envRadiance * e.texel, ls.pdf = pSel * e.pdf;
          } else {
            const DirectionSample d = envDir();
            ls.wi = toV3(d.w), ls.Le = s_.envRadiance, ls.pdf = pSel * float(d.pdf);
          }
        }
        break;
    }
    if constexpr ((F & kAreaLight) != 0) {
      // A one-sided emitter seen from behind gives nothing (pdf 0: no shadow ray).
      if (lr.kind == LightRef::Triangle || lr.kind == LightRef::SphereL || lr.kind == LightRef::DiskL) {
        const uint32_t mi = lr.kind == LightRef::Triangle ? s_.meshes[lr.a].materials[lr.b]
                            : lr.kind == LightRef::SphereL ? s_.spheres[lr.a].material
                                                           : s_.disks[lr.a].material;
        if (!s_.materials[mi].twoSidedEmission && dot(ls.nL, ls.wi) >= 0) ls.pdf = 0;
      }
    }
    return ls;
  }

  // Solid-angle pdf with which NEE at prevP (shading normal prevN) would have chosen the
  // environment in the direction dir.
  float envPdf(V3 dir, V3 prevP, V3 prevN) const {
    const float pSel = selectionPmf(s_.lights.size() - 1, prevP, prevN);  // the environment is the last light
    return s_.envMap ? pSel * s_.envMap->pdf(dir) : pSel * float(method_.pdf(toVec3(dir), Domain::Sphere));
  }
  // The environment's radiance along dir.
  V3 envRadiance(V3 dir) const { return s_.envMap ? s_.envRadiance * s_.envMap->radiance(dir) : s_.envRadiance; }
  // Solid-angle pdf with which NEE at the previous vertex prevP (shading normal prevN) would have
  // sampled the emitter point `hit`, reached at distance hit.t along the unit direction dir.
  float emitterPdf(const Material& m, const Hit& hit, V3 dir, V3 prevP, V3 prevN) const {
    // The area density perArea as a solid-angle one (in the historical order of operations).
    const auto toSolidAngle = [&](float perArea) { return perArea * hit.t * hit.t / std::fabs(dot(hit.ng, dir)); };
    if constexpr ((F & kSpheres) != 0) {
      if (hit.sphere) {
        const size_t light = sphereLight_[size_t(hit.sphere - s_.spheres.data())];
        if (solidAngle_)
          if (const SphereCone c = SphereCone::of(*hit.sphere, prevP); c.valid)
            return float(double(selectionPmf(light, prevP, prevN)) * c.pdf());
        if (sel_ != LightSelection::Power)
          return toSolidAngle(selectionPmf(light, prevP, prevN) / (4 * kPi * hit.sphere->radius * hit.sphere->radius));
      }
    }
    if constexpr ((F & kDisks) != 0) {
      if (hit.disk && sel_ != LightSelection::Power)
        return toSolidAngle(selectionPmf(diskLight_[size_t(hit.disk - s_.disks.data())], prevP, prevN) / hit.disk->area);
    }
    // Power selection: the material's selection probability per unit area (the same for every
    // emitter of the material); otherwise the light's own, from prevP.
    const auto perArea = [&](const Mesh::Face& f) {
      if (sel_ == LightSelection::Power) return m.emitAreaPdf;
      return selectionPmf(faceLight_.at(&f), prevP, prevN) / f.area;
    };
    if (solidAngle_ && hit.face) {
      if (const auto it = faceRect_.find(hit.face); it != faceRect_.end()) {
        const Rect& r = rects_[size_t(it->second)];
        if (!r.bound.near(prevP)) return toSolidAngle(perArea(*hit.face));
        const double pdf = rectangleLightPdf(toVec3(prevP), r.s, r.ex, r.ey, toVec3(hit.p), sph::LightSampling::Auto);
        if (sel_ == LightSelection::Power) return float(double(m.emitAreaPdf) * r.area * pdf);
        return float(double(selectionPmf(r.first, prevP, prevN) + selectionPmf(r.first + 1, prevP, prevN)) * pdf);
      }
      const Mesh::Face& f = *hit.face;
      if (!Bound::of(f).near(prevP)) return toSolidAngle(perArea(f));
      const double pdf = triangleLightPdf(toVec3(prevP), toVec3(f.p0), toVec3(f.p1), toVec3(f.p2), toVec3(hit.p),
                                          sph::LightSampling::Auto);
      if (sel_ == LightSelection::Power) return float(double(m.emitAreaPdf) * double(f.area) * pdf);
      return float(double(selectionPmf(faceLight_.at(&f), prevP, prevN)) * pdf);
    }
    if (sel_ == LightSelection::Power || !hit.face) return toSolidAngle(m.emitAreaPdf);
    return toSolidAngle(perArea(*hit.face));
  }

  // The probability with which sample(p, n, .) chooses Scene::lights[i].
  float selectionPmf(size_t i, V3 p, V3 n) const {
    switch (sel_) {
      case LightSelection::Power: return s_.lightSel[i];
      case LightSelection::Uniform: return 1.0f / float(s_.lights.size());
      case LightSelection::Bvh: return bvh_->pmf(uint32_t(i), p, n);
    }
    return 0;
  }

 private:
  const Scene& s_;
  const Method& method_;
  bool solidAngle_;
  LightSelection sel_;
  std::optional<LightBvh> bvh_;  // with LightSelection::Bvh
  std::unordered_map<const Mesh::Face*, uint32_t> faceLight_;  // emissive face -> Scene::lights (not with power)

  struct Pick {
    size_t index;
    float pmf;
  };
  [[gnu::always_inline]] Pick choose(V3 p, V3 n, float u) const {
    const size_t count = s_.lights.size();
    switch (sel_) {
      case LightSelection::Power: {
        const size_t i = std::min<size_t>(
            size_t(std::lower_bound(s_.lightCdf.begin(), s_.lightCdf.end(), u) - s_.lightCdf.begin()), count - 1);
        return {i, s_.lightSel[i]};
      }
      case LightSelection::Uniform: return {std::min(size_t(u * float(count)), count - 1), 1.0f / float(count)};
      case LightSelection::Bvh: {
        const LightBvh::Choice c = bvh_->sample(p, n, u);
        return {c.light, c.pmf};
      }
    }
    return {0, 0};
  }
  // Solid-angle mode samples a light by solid angle only from shading points near it. Building the
  // spherical polygon costs four atan2 (rectangle) per estimate, and it pays only where the area
  // pdf's d^2 / cos varies strongly over the light. Beyond kFarRadii radii of the light's bounding
  // sphere the largest d^2 over the light is below ((k + 1) / (k - 1))^2 = 9 times the smallest,
  // and area sampling is used. The choice is a function of the shading point and the light only,
  // computed in float from the same numbers on both sides (sample and emitterPdf), so the MIS
  // weights stay consistent and the estimator unbiased.
  static constexpr float kFarRadii = 2.0f;
  struct Bound {
    V3 c;           // centre of a bounding sphere
    float farR2;    // (kFarRadii * its radius)^2
    bool near(V3 p) const {
      const V3 d = p - c;
      return dot(d, d) < farR2;
    }
    static Bound of(const Mesh::Face& f) {
      const V3 c = (f.p0 + f.p1 + f.p2) * (1.0f / 3.0f);
      const float r2 = std::max({dot(f.p0 - c, f.p0 - c), dot(f.p1 - c, f.p1 - c), dot(f.p2 - c, f.p2 - c)});
      return {c, kFarRadii * kFarRadii * r2};
    }
  };
  // Solid-angle mode: pairs of consecutive emissive triangles of one mesh and material that form a
  // rectangle (as a quad face is split) are sampled as one spherical rectangle.
  struct Rect {
    Vec3 s, ex, ey;  // corner and orthogonal edges
    double area;
    float scale;     // ray-offset scale (the larger of the two faces')
    size_t first;    // index of the first triangle in Scene::lights (the second follows)
    Bound bound;     // centre and half diagonal
  };
  std::vector<Rect> rects_;
  std::vector<int> rectOf_;  // per Scene::lights entry: its rectangle or -1
  std::unordered_map<const Mesh::Face*, int> faceRect_;
  std::vector<uint32_t> sphereLight_;  // per sphere: its Scene::lights entry (emissive ones)
  std::vector<uint32_t> diskLight_;    // per disk: its Scene::lights entry (emissive ones)

  // The cone of directions from a point outside a sphere that reach it, sampled as pbrt-v4's
  // Sphere::Sample(ctx, u) (shapes.h: uniform in the cone's solid angle, a Taylor expansion of
  // 1 - cos theta_max below sin^2 theta_max = sin^2(1.5 deg)). In double: the cone of a sphere
  // 1e5 radii away is still resolved. Inside the sphere, on it (a shading point of the emitter
  // itself, where the cone's nearest points collapse onto p) or for a degenerate cone, valid =
  // false and the point is sampled by area instead; both sides (sample and emitterPdf) decide
  // from the same numbers.
  struct SphereCone {
    bool valid = false;
    Vec3 axis, t, b;  // unit: p -> centre, and two vectors completing the frame
    double sinThetaMax = 0, sin2ThetaMax = 0, cosThetaMax = 1, oneMinusCosThetaMax = 0;
    static SphereCone of(const Sphere& sp, V3 p) {
      SphereCone c;
      const Vec3 d = toVec3(sp.center) - toVec3(p);
      const double dc2 = sph::dot(d, d), r = sp.radius;
      if (!(dc2 > r * r * (1 + kOnSurface)) || !std::isfinite(dc2)) return c;
      c.sin2ThetaMax = r * r / dc2;
      c.sinThetaMax = std::sqrt(c.sin2ThetaMax);
      c.cosThetaMax = std::sqrt(std::max(0.0, 1 - c.sin2ThetaMax));
      c.oneMinusCosThetaMax = c.sin2ThetaMax < kSmallSin2 ? c.sin2ThetaMax / 2 : 1 - c.cosThetaMax;
      if (!(c.oneMinusCosThetaMax > 0)) return c;
      c.axis = (1 / std::sqrt(dc2)) * d;
      // Duff et al. 2017's orthonormal basis, in double.
      const double sign = std::copysign(1.0, c.axis.z), a = -1 / (sign + c.axis.z), bb = c.axis.x * c.axis.y * a;
      c.t = {1 + sign * c.axis.x * c.axis.x * a, sign * bb, -sign * c.axis.x};
      c.b = {bb, sign + c.axis.y * c.axis.y * a, -c.axis.y};
      c.valid = true;
      return c;
    }
    double pdf() const { return 1 / (2 * std::numbers::pi * oneMinusCosThetaMax); }
    // The unit normal of the sphere point seen along a direction uniform in the cone.
    V3 sampleNormal(float u1, float u2) const {
      double cosTheta = (cosThetaMax - 1) * u1 + 1, sin2Theta = 1 - cosTheta * cosTheta;
      if (sin2ThetaMax < kSmallSin2) sin2Theta = sin2ThetaMax * u1, cosTheta = std::sqrt(1 - sin2Theta);
      // The angle at the centre between -axis and the point hit by the direction at theta.
      const double cosAlpha =
          sin2Theta / sinThetaMax + cosTheta * std::sqrt(std::max(0.0, 1 - sin2Theta / sin2ThetaMax));
      const double sinAlpha = std::sqrt(std::max(0.0, 1 - cosAlpha * cosAlpha)), phi = 2 * std::numbers::pi * double(u2);
      const double x = sinAlpha * std::cos(phi), y = sinAlpha * std::sin(phi);
      const Vec3 n = -(x * t + y * b + cosAlpha * axis);
      return {float(n.x), float(n.y), float(n.z)};
    }
    static constexpr double kSmallSin2 = 0.00068523;  // sin^2(1.5 degrees), pbrt-v4's threshold
    static constexpr double kOnSurface = 1e-4;  // relative d^2 - r^2 below which p counts as on the sphere
  };

  void findRectangles() {
    rectOf_.assign(s_.lights.size(), -1);
    for (size_t i = 0; i + 1 < s_.lights.size(); ++i) {
      const LightRef &a = s_.lights[i], &b = s_.lights[i + 1];
      if (a.kind != LightRef::Triangle || b.kind != LightRef::Triangle || a.a != b.a || b.b != a.b + 1) continue;
      const Mesh& m = s_.meshes[a.a];
      if (m.materials[a.b] != m.materials[b.b]) continue;
      const Mesh::Face &f0 = m.faces[a.b], &f1 = m.faces[b.b];
      const V3 p[3] = {f0.p0, f0.p1, f0.p2}, q[3] = {f1.p0, f1.p1, f1.p2};
      // The two shared vertices (the diagonal) and the two others, X of f0 and Y of f1.
      auto same = [](V3 u, V3 v) { return u.x == v.x && u.y == v.y && u.z == v.z; };
      int shared = 0, x = -1, y = -1;
      for (int k = 0; k < 3; ++k) {
        bool inQ = false, inP = false;
        for (int l = 0; l < 3; ++l) inQ = inQ || same(p[k], q[l]), inP = inP || same(q[k], p[l]);
        shared += inQ;
        if (!inQ) x = k;
        if (!inP) y = k;
      }
      if (shared != 2 || x < 0 || y < 0) continue;
      const Vec3 X = toVec3(p[x]), Y = toVec3(q[y]), S1 = toVec3(p[(x + 1) % 3]), S2 = toVec3(p[(x + 2) % 3]);
      const Vec3 ex = S1 - X, ey = S2 - X;
      const double lx = sph::length(ex), ly = sph::length(ey);
      if (std::fabs(sph::dot(ex, ey)) > 1e-6 * lx * ly || sph::length(Y - (S1 + S2 - X)) > 1e-6 * (lx + ly)) continue;
      rectOf_[i] = rectOf_[i + 1] = int(rects_.size());
      faceRect_[&f0] = faceRect_[&f1] = int(rects_.size());
      const V3 centre = 0.5f * (q[y] + p[x]), half = 0.5f * (q[y] - p[x]);
      rects_.push_back({X, ex, ey, lx * ly, std::max(f0.scale, f1.scale), i,
                        Bound{centre, kFarRadii * kFarRadii * dot(half, half)}});
      ++i;
    }
  }

  // An emissive triangle chosen with probability pSel: a point by area, or by solid angle near it
  // (one spherical rectangle over the two triangles of a quad).
  [[gnu::always_inline]] void sampleTriangle(const LightRef& lr, V3 p, V3 n, float pSel, float u1, float u2,
                                             LightSample& ls) const {
    const Mesh& m = s_.meshes[lr.a];
    const Mesh::Face& face = m.faces[lr.b];
    ls.Le = s_.materials[m.materials[lr.b]].emission;
    const int rect = solidAngle_ ? rectOf_[ls.index] : -1;
    if (rect >= 0 && rects_[size_t(rect)].bound.near(p)) {
      // One spherical rectangle over both triangles, chosen with their summed probability.
      const Rect& r = rects_[size_t(rect)];
      const TriangleLightSample t = sampleRectangleLight(toVec3(p), r.s, r.ex, r.ey, {u1, u2}, sph::LightSampling::Auto);
      ls.q = {float(t.point.x), float(t.point.y), float(t.point.z)};
      ls.qScale = r.scale;
      ls.nL = face.n;
      towards(p, ls);
      const float pRect = ls.index == r.first ? pSel + selectionPmf(r.first + 1, p, n)
                                              : selectionPmf(r.first, p, n) + pSel;
      ls.pdf = float(double(pRect) * t.pdf);
      return;
    }
    if (solidAngle_ && rect < 0 && Bound::of(face).near(p)) {
      // Solid angle (or area where that is degenerate), in double on the float geometry;
      // the hit side (emitterPdf) repeats the decision from the same numbers.
      const TriangleLightSample t = sampleTriangleLight(toVec3(p), toVec3(face.p0), toVec3(face.p1),
                                                        toVec3(face.p2), {u1, u2}, sph::LightSampling::Auto);
      ls.q = {float(t.point.x), float(t.point.y), float(t.point.z)};
      ls.qScale = face.scale;
      ls.nL = face.n;
      towards(p, ls);
      ls.pdf = float(double(pSel) * t.pdf);
      return;
    }
    const float su = std::sqrt(u1);  // uniform triangle point (Shirley's square-root map)
    ls.q = (1.0f - su) * face.p0 + (u2 * su) * face.p1 + ((1.0f - u2) * su) * face.p2;
    ls.qScale = face.scale;
    ls.nL = face.n;
    towards(p, ls);
    ls.pdf = pSel / face.area * ls.dist2 / std::fabs(dot(ls.nL, ls.wi));
  }

  static V3 uniformSphere(float u1, float u2) {
    const float z = 1.0f - 2.0f * u1, r = std::sqrt(std::max(0.0f, 1.0f - z * z)), phi = 2 * kPi * u2;
    return {r * std::cos(phi), r * std::sin(phi), z};
  }
  // Sets wi, dist and dist2 from p to ls.q.
  static void towards(V3 p, LightSample& ls) {
    const V3 d = ls.q - p;
    ls.dist2 = dot(d, d);
    ls.dist = std::sqrt(ls.dist2);
    ls.wi = d * (1.0f / ls.dist);
  }
};

}  // namespace sph::render
