// The path loop: camera ray, emission found by rays, next-event estimation, BSDF sampling,
// Russian roulette. Compiled per effect set F and estimator (MIS = next-event estimation with
// multiple importance sampling; otherwise directions only from the BSDF) and per trace policy.
//
// Random numbers: diffuse-lobe directions come from the pixel's direction source
// (samplers/pixel_sampler.h); every other decision (pixel jitter, lobe choice, glossy
// directions, light choice and position, dielectric reflect/refract, Russian roulette) comes
// from the path sampler (samplers/path_sampler.h: the historical counter-based hashes of
// (seed, pixel, sample, depth, dimension), or padded Owen-scrambled Sobol'), whose numbers are a
// pure function of (pixel, sample, depth, dimension), so a path's numbers do not depend on the
// order the work is done in.
#pragma once
#include <cmath>
#include <cstdint>

#include "renderer/bsdf.h"
#include "renderer/lights.h"
#include "renderer/rays.h"
#include "samplers/path_sampler.h"
#include "samplers/pixel_sampler.h"
#include "renderer/scene.h"
#include "renderer/trace.h"

namespace sph::render {

// The path sampler's numbers of one bounce (the lobes ask for theirs through operator()).
struct BounceRng {
  PathSampler* ps;
  int depth;
  float get(PathDim1 d) const { return ps->get1D(depth, d); }
  Float2 get(PathDim2 d) const { return ps->get2D(depth, d); }
  float operator()(LobeU u) const {
    switch (u) {
      case LobeU::Select: return get(PathDim1::LobeChoice);
      case LobeU::GlossyU: return get(PathDim2::BsdfDirection).u;
      case LobeU::GlossyV: return get(PathDim2::BsdfDirection).v;
      case LobeU::Fresnel: break;
    }
    return get(PathDim1::Fresnel);
  }
};

// The effect tests of the path loop, each named once. The lobes' and lights' own tests live in
// Bsdf<F> and LightSampler<F>, the geometry's in RayQuery<F>.
template <uint32_t F, bool MIS>
struct PathEffects {
  static constexpr bool kEnvironment = (F & kEnvLight) != 0;  // missed rays can find emission
  static constexpr bool kEmissiveSurfaces = (F & kAreaLight) != 0;
  static constexpr bool kNee = MIS && (F & (kAreaLight | kEnvLight | kPointLight | kSpotLight | kDistantLight)) != 0;
  static constexpr bool kSmoothShading = (F & kShadingNormals) != 0;
  static constexpr bool kTransmissionNee = (F & kNonDeltaTransmissionBits) != 0;  // NEE may reach lights behind the surface
  // Without emitters a ray can hit, the ray after the last scattering event is not traced.
  static constexpr bool kLastRayFindsLight = kEnvironment || kEmissiveSurfaces;
};

// a^2 / (a^2 + b^2). The solid-angle pdf of a tiny emitter (a sphere of radius 1e-10 seen from
// 1) exceeds 1.8e19, whose square overflows float (inf / inf = NaN): such weights are computed in
// double. Below that the float form is kept, so every image rendered before stays bit for bit.
inline float powerHeuristic(float a, float b) {
  const float a2 = a * a, b2 = b * b;
  if (!std::isfinite(a2 + b2)) {
    const double da = a, db = b;
    return float(da * da / (da * da + db * db));
  }
  return a2 / (a2 + b2);
}

template <uint32_t F, bool MIS>
class PathTracer {
  using E = PathEffects<F, MIS>;

 public:
  PathTracer(const Scene& s, const Method& m, int maxDepth, LightSampling lightSampling, LightSelection lightSelection,
             bool pixelCentre = false)
      : s_(s), m_(m), maxDepth_(maxDepth), centre_(pixelCentre), rays_(s), lights_(s, m, lightSampling, lightSelection) {
    const float fov = s.camera.fovDeg * kPi / 180.0f;
    if (s.camera.explicitAxes) {
      fwd_ = s.camera.axisZ, right_ = s.camera.axisX, up_ = s.camera.axisY;
    } else {
      fwd_ = normalize(s.camera.lookAt - s.camera.position);
      right_ = normalize(cross(fwd_, s.camera.up));
      up_ = cross(right_, fwd_);
    }
    tanHalf_ = std::tan(0.5f * fov);
  }

  // Whether samplePacket() may trace packets: Embree calls the user geometry's functions (spheres,
  // disks) with single rays only.
  bool packets() const { return packets_; }

  // Radiance of sample i of pixel (x, y) of a w x h image (ps: made for that image size and spp).
  template <class Tr>
  V3 sample(PixelSampler& dirs, PathSampler& ps, int x, int y, int w, int h, int i, uint64_t& rays, Tr& tr) const {
    Path path = cameraPath(ps, x, y, w, h, i);
    Hit hit;
    ++rays;
    const bool found = rays_.intersect(path.org, path.dir, hit);
    return follow(dirs, ps, i, path, hit, found, rays, tr);
  }

  static constexpr int kPacket = RayQuery<F>::kPacket;
  // The radiances L[0, n) of samples [i0, i0 + n) of pixel (x, y), n <= kPacket, as sample()
  // gives them: the camera rays are traced as one packet, then each path is followed alone, in
  // sample order (the order the pixel's direction stream is drawn in).
  void samplePacket(PixelSampler& dirs, PathSampler& ps, int x, int y, int w, int h, int i0, int n, V3* L,
                    uint64_t& rays) const {
    Path path[kPacket];
    V3 org[kPacket], dir[kPacket];
    Hit hit[kPacket];
    bool found[kPacket];
    for (int j = 0; j < n; ++j) {
      path[j] = cameraPath(ps, x, y, w, h, i0 + j);
      org[j] = path[j].org, dir[j] = path[j].dir;
    }
    rays_.intersectPacket(org, dir, n, hit, found);
    rays += uint64_t(n);
    NoTrace quiet;
    for (int j = 0; j < n; ++j) {
      ps.startPixelSample(x, y, uint32_t(i0 + j));
      L[j] = follow(dirs, ps, i0 + j, path[j], hit[j], found[j], rays, quiet);
    }
  }

 private:
  struct Path {
    V3 org, dir;
    V3 beta{1.0f}, L{0.0f};
    bool specular = true;  // previous bounce was a delta lobe (or the camera)
    float prevPdf = 0;     // solid-angle pdf of the previous BSDF sample (for MIS)
    V3 prevP{0.f};         // the previous vertex (where NEE ran; for solid-angle light pdfs)
    V3 prevN{0.f};         // its shading normal (the light BVH's importance depends on it)
  };

  // The camera ray of sample i of pixel (x, y); starts the path sampler's sample.
  Path cameraPath(PathSampler& ps, int x, int y, int w, int h, int i) const {
    ps.startPixelSample(x, y, uint32_t(i));
    const Float2 jitter = ps.getPixel2D();
    const PixelFilter& filter = s_.camera.filter;
    float ju = centre_ ? 0.5f : jitter.u, jv = centre_ ? 0.5f : jitter.v;
    if (!centre_ && !filter.isDefault()) ju = 0.5f + filter.offsetX(jitter.u), jv = 0.5f + filter.offsetY(jitter.v);
    // The fov spans the vertical axis, or (pbrt-v4) the shorter one.
    const bool portrait = s_.camera.fovShorterAxis && w < h;
    const float sx = portrait ? 1.0f : float(w) / float(h), sy = portrait ? float(h) / float(w) : 1.0f;
    const float px = (2.0f * (float(x) + ju) / float(w) - 1.0f) * tanHalf_ * sx;
    const float py = (1.0f - 2.0f * (float(y) + jv) / float(h)) * tanHalf_ * sy;
    return Path{s_.camera.position, normalize(fwd_ + px * right_ + py * up_)};
  }

  // The path from its first hit (found: the camera ray hit something) to its end; its radiance.
  template <class Tr>
  V3 follow(PixelSampler& dirs, PathSampler& ps, int i, Path& path, Hit& hit, bool found, uint64_t& rays, Tr& tr) const {
    for (int depth = 0;; ++depth) {
      const BounceRng br{&ps, depth};
      if (depth > 0) {
        ++rays;
        found = rays_.intersect(path.org, path.dir, hit);
      }
      if (!found) {
        addEnvironment(path, depth, tr);
        break;
      }
      const Material& mat = s_.materials[hit.material];
      const V3 wo = -path.dir;
      const bool front = dot(wo, hit.ng) > 0;
      const V3 nGeo = front ? hit.ng : -hit.ng;  // geometric normal on the side of wo
      tr.emit([&] {
        TraceEvent e(TraceEvent::Hit);
        e.depth = depth, e.name = mat.name, e.p = hit.p, e.t = hit.t, e.front = front, e.beta = path.beta;
        return e;
      });
      addEmission(path, mat, hit, tr);
      if (depth >= maxDepth_) break;

      HitOrigins origins(hit, nGeo);
      const Frame frame(shadingNormal(hit, wo, front, nGeo));
      const V3 woL = frame.toLocal(wo);
      const Bsdf<F> bsdf(mat, {&m_, front, {hit.uv, front}});
      if constexpr (E::kNee)
        if (bsdf.hasNonDelta() && !lights_.empty())
          path.L += path.beta * nee(bsdf, hit, origins, frame, woL, nGeo, br, DiffuseDraw<>{&dirs, i, depth}, rays, tr);
      V3 wi;
      if (!scatter(path, bsdf, frame, woL, nGeo, DiffuseDraw<Tr::kOn>{&dirs, i, depth}, br, wi, tr)) break;
      if (isBlack(path.beta)) break;
      // Russian roulette after three bounces, survival probability from the throughput.
      if (depth >= 3) {
        const float q = std::min(maxComp(path.beta), 0.95f);
        if (br.get(PathDim1::RussianRoulette) >= q) break;
        path.beta *= 1.0f / q;
      }
      if constexpr (!E::kLastRayFindsLight)
        if (depth + 1 >= maxDepth_) break;
      path.org = origins.get(dot(wi, nGeo) > 0);
      path.dir = wi;
      path.prevP = hit.p;
      path.prevN = frame.n;
    }
    return path.L;
  }

  const Scene& s_;
  const Method& m_;
  int maxDepth_;
  bool centre_;  // every camera ray through the pixel centre (no jitter)
  RayQuery<F> rays_;
  LightSampler<F> lights_;
  V3 fwd_, right_, up_;
  float tanHalf_;
  bool packets_ = s_.spheres.empty() && s_.disks.empty();

  V3 shadingNormal(const Hit& hit, V3 wo, bool front, V3 nGeo) const {
    if constexpr (E::kSmoothShading) {
      const V3 nSh = front ? hit.ns : -hit.ns;
      if (dot(wo, nSh) > 1e-6f) return nSh;  // else the shading normal faces away from the viewer
    }
    return nGeo;
  }

  template <class Tr>
  void addEnvironment(Path& path, int depth, Tr& tr) const {
    bool added = false;
    float wgt = 1.0f;
    if constexpr (E::kEnvironment) {
      if (s_.hasEnv) {
        if constexpr (E::kNee)
          if (!path.specular) wgt = powerHeuristic(path.prevPdf, lights_.envPdf(path.dir, path.prevP, path.prevN));
        path.L += wgt * path.beta * lights_.envRadiance(path.dir);
        added = true;
      }
    }
    tr.emit([&] {
      TraceEvent e(TraceEvent::Miss);
      e.depth = depth, e.env = added, e.mis = wgt, e.L = path.L;
      return e;
    });
  }

  template <class Tr>
  void addEmission(Path& path, const Material& mat, const Hit& hit, Tr& tr) const {
    if constexpr (E::kEmissiveSurfaces) {
      // One-sided emitters (pbrt-v4 area lights) emit only to the side their normal points to.
      if (mat.emissive() && (mat.twoSidedEmission || dot(hit.ng, path.dir) < 0)) {
        float wgt = 1.0f;
        if constexpr (E::kNee)
          if (!path.specular) wgt = powerHeuristic(path.prevPdf, lights_.emitterPdf(mat, hit, path.dir, path.prevP, path.prevN));
        path.L += wgt * path.beta * mat.emission;
        tr.emit([&] {
          TraceEvent e(TraceEvent::Emitter);
          e.mis = wgt, e.L = path.L;
          return e;
        });
      }
    }
  }

  // Samples the BSDF: the new direction wi (world) and the path's throughput and MIS state.
  // False: the path ends (absorbed, or the sampled side disagrees with the geometric normal,
  // which would let light leak).
  template <class Tr, class Draw>
  bool scatter(Path& path, const Bsdf<F>& bsdf, const Frame& frame, V3 woL, V3 nGeo, Draw draw, BounceRng br,
               V3& wi, Tr& tr) const {
    LobeSample s;
    if (!bsdf.sample(woL, draw, br, s)) return false;
    wi = frame.toWorld(s.wi);
    const float side = dot(wi, nGeo);
    if (s.delta ? (s.transmit ? side >= 0 : side <= 0) : ((s.wi.z > 0) != (side > 0) || s.wi.z == 0)) return false;
    if constexpr (Tr::kOn) traceScatter(s, draw, frame, tr);
    path.specular = s.delta;
    if (!s.delta) path.prevPdf = s.pdf;
    path.beta *= s.weight;
    return true;
  }

  template <class Tr>
  void traceScatter(const LobeSample& s, const DiffuseDraw<true>& draw, const Frame& frame, Tr& tr) const {
    if (s.flag & kDirectionSourceBits) {
      tr.emit([&] {
        TraceEvent e(TraceEvent::Direction);
        const Domain d = (s.flag & kSphereDirectionBits) ? Domain::Sphere : Domain::Hemisphere;
        e.stream = draw.sampler->streaming(), e.index = draw.last.index, e.count = draw.sampler->spp();
        e.sphere = d == Domain::Sphere;
        e.slot = e.stream ? 0 : draw.sampler->slot(draw.sample, draw.depth, d);
        e.uv[0] = draw.last.uv.u, e.uv[1] = draw.last.uv.v;
        e.w[0] = draw.last.w.x, e.w[1] = draw.last.w.y, e.w[2] = draw.last.w.z;
        e.frame[0] = frame.t, e.frame[1] = frame.b, e.frame[2] = frame.n;
        return e;
      });
    }
    tr.emit([&] {
      TraceEvent e(s.delta ? TraceEvent::Delta : TraceEvent::Lobe);
      e.name = lobeTraceName(s.flag);
      e.wi = s.wi, e.pdf = s.pdf, e.weight = s.weight, e.haveH = s.haveH, e.h = s.h;
      e.fresnel = s.fresnel, e.transmit = s.transmit;
      return e;
    });
  }

  // Next-event estimation: one light (chosen by power, uniformly or by the light BVH),
  // MIS-weighted against the BSDF's pdf. A constant environment's direction comes from the
  // environment sets of `dirs`.
  template <class Tr>
  V3 nee(const Bsdf<F>& bsdf, const Hit& hit, HitOrigins& origins, const Frame& frame, V3 woL, V3 nGeo, BounceRng br,
         DiffuseDraw<> dirs, uint64_t& rays, Tr& tr) const {
    // Point lights need no point on the light; every dimension is its own stream, so skipping it
    // leaves all other numbers unchanged.
    constexpr bool kLightPoint = (F & (kAreaLight | kEnvLight)) != 0;
    const Float2 lu = kLightPoint ? br.get(PathDim2::LightPoint) : Float2{};
    const LightSample ls = lights_.sample(hit.p, frame.n, br.get(PathDim1::LightChoice), lu.u, lu.v,
                                          [&] { return dirs.sampler->environment(dirs.sample, dirs.depth); });
    auto fail = [&](TraceEvent::NeeOutcome why) {
      tr.emit([&] {
        TraceEvent e(TraceEvent::Nee);
        e.light = ls.index, e.outcome = why;
        return e;
      });
      return V3(0.0f);
    };
    if (!(ls.pdf > 0) || !std::isfinite(ls.pdf)) return fail(TraceEvent::ZeroPdf);
    const V3 wiL = frame.toLocal(ls.wi);
    const bool up = dot(ls.wi, nGeo) > 0;
    if ((wiL.z > 0) != up || wiL.z == 0 || (!E::kTransmissionNee && !up)) return fail(TraceEvent::BelowSurface);
    float pdfB = 0;
    // A delta light needs no MIS weight, so no BSDF pdf (the sampler's virtual pdf() among it).
    const V3 f = ls.delta ? bsdf.template evalPdf<false>(woL, wiL, pdfB) : bsdf.evalPdf(woL, wiL, pdfB);
    if (isBlack(f)) return fail(TraceEvent::BlackBsdf);
    ++rays;
    const V3 o = origins.get(up);
    // The shadow ray runs between the two offset end points (both ends moved off their surfaces
    // with the same robust offset), so it neither stops short nor reaches the emitter itself.
    // A point light is in free space: the ray keeps wi and the distance from the hit point (the
    // origin's offset is a few ulps), which saves a second normalisation.
    V3 sdir = ls.wi;
    float tfar = ls.delta ? ls.dist : INFINITY;
    if (!ls.delta && !std::isinf(ls.dist)) {
      const V3 qo = offsetRayOrigin(ls.q, dot(ls.nL, ls.wi) < 0 ? ls.nL : -ls.nL, ls.qScale);
      const V3 d = qo - o;
      tfar = length(d);
      sdir = d * (1.0f / tfar);
    }
    if (rays_.occluded(o, sdir, tfar)) {
      if constexpr (Tr::kOn) {
        Hit blocker;
        const bool found = rays_.intersect(o, sdir, blocker);
        tr.emit([&] {
          TraceEvent e(TraceEvent::Nee);
          e.light = ls.index, e.outcome = TraceEvent::Occluded, e.blocked = found, e.tfar = tfar, e.p = o;
          if (found) e.name = s_.materials[blocker.material].name, e.t = blocker.t;
          return e;
        });
      }
      return V3(0.0f);
    }
    const float wgt = ls.delta ? 1.0f : powerHeuristic(ls.pdf, pdfB);
    const V3 c = f * ls.Le * (std::fabs(wiL.z) * wgt / ls.pdf);
    tr.emit([&] {
      TraceEvent e(TraceEvent::Nee);
      e.light = ls.index, e.outcome = TraceEvent::Contributes, e.pdf = ls.pdf, e.pdfB = pdfB, e.mis = wgt, e.L = c;
      return e;
    });
    return c;
  }
};

}  // namespace sph::render
