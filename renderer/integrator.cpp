// Path tracer (bsdf and mis estimators), specialised at compile time on the scene's effect set.
//
// Random numbers (design documented in docs/renderer.md, "Sampling streams"):
//  * diffuse-lobe directions at bounce depth d of pixel p come from the sampler method's spp-point
//    set for (p, d) (generated the first time a sample of the pixel reaches depth d; stream per
//    (p, d) for quasi-random generators, one stream per pixel for pseudo-random ones, see
//    PixelSets); sample i uses set index pi_d(i), a random permutation per (p, d), through
//    method.setSample(pi_d(i), spp, domain, points_d, offset_d) with a hashed uniform slot offset
//    per (p, d), and the estimate divides by method.pdf(). Exception ("stream mode"): with a
//    pseudo-random generator and a method that has one slot in every domain the scene uses, each
//    sample takes the next point of the pixel's stream when it needs one (see PixelSets).
//  * every other decision (pixel jitter, lobe choice, glossy directions, light choice and
//    position, dielectric reflect/refract, Russian roulette) uses a counter-based hash of
//    (seed, pixel, sample, depth, dimension).
// Work per pixel is fixed and no state is shared between pixels, so the image is bit-identical
// for any thread count and tile schedule.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdarg>
#include <chrono>
#include <span>
#include <tuple>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <time.h>

#include "samplers/hash.h"
#include "samplers/registry.h"
#include "scene.h"

namespace sph::render {

namespace {

// Hash-RNG dimensions within one bounce.
enum Dim : uint32_t {
  kDimLobe = 0, kDimGlossyU, kDimGlossyV, kDimLight, kDimLightU, kDimLightV, kDimRR, kDimFresnel,
  kDimCameraU, kDimCameraV,
};

// The hashed numbers of one bounce: the bounce key is mixed once per bounce, then each dimension
// is one more splitmix64 step (two mixes per number were a measurable share of a bounce).
struct BounceRng {
  uint64_t key;
  float get(uint32_t dim) const {
    return float(mix64(key + uint64_t(dim) * 0x9e3779b97f4a7c15ull) >> 40) * 0x1.0p-24f;  // [0, 1), 24 bits
  }
};
struct SampleRng {
  uint64_t key;  // hash of (seed, pixel, sample)
  // Sample i of the pixel whose key is hashWords({seed, pixel}): one splitmix64 step per sample.
  static SampleRng of(uint64_t pixelKey, int i) { return {mix64(pixelKey + uint64_t(i) * 0x9e3779b97f4a7c15ull)}; }
  BounceRng bounce(int depth) const { return {mix64(key ^ (uint64_t(depth) * 0xd1b54a32d192ed03ull))}; }
};

// The per-pixel point sets of the direction sampler, one per bounce depth, made lazily. The slot
// offset of each set is reduced modulo the slot counts of both domains once, when the set is made
// (a 64-bit modulo per vertex was measurable on the hot path).
// Streams: a quasi-random generator gets an independent stream per (pixel, depth) — consecutive
// chunks of one Sobol'/Halton stream are strongly dependent (indices i and i + spp differ in one
// digit), which would correlate the bounces of a path. A pseudo-random generator gets one stream
// per pixel whose consecutive chunks are the depths' sets, in the order the depths are first
// reached (deterministic: one thread renders a pixel's samples in order); seeding an mt19937 or
// lagged-Fibonacci engine per (pixel, depth) cost as much as the rendering itself.
// Stream mode: when the points are iid (pseudo-random generator) and the method has a single slot
// in every domain in use, a set carries no structure — sample i's direction depends on its own
// point only — so sets are not made at all: each diffuse bounce takes the next point of the
// pixel's stream, as a one-point set. Nothing is drawn that is not used (a depth-d set of spp
// points was made as soon as one sample reached depth d). The order of use is deterministic
// because a pixel's samples run in order on one thread; replaying sample s alone first runs
// samples 0..s-1 untraced (see runVariant).
class PixelSets {
 public:
  // sphereUsed: whether any surface of the scene samples the sphere (has a diffuse BTDF). It is
  // taken from the scene, not from the compiled variant, so --effects=auto and all agree.
  // Stream mode needs none of the per-depth buffers.
  PixelSets(const GeneratorInfo& gen, uint64_t seed, int spp, int maxDepth, int slotsH, int slotsS, bool sphereUsed)
      : gen_(gen), seed_(seed), spp_(spp), slotsH_(uint64_t(slotsH)), slotsS_(uint64_t(slotsS)),
        stream_(!gen.quasiRandom && slotsH == 1 && (!sphereUsed || slotsS == 1)),
        pts_(stream_ ? 0 : size_t(spp) * std::max(maxDepth, 1)), perm_(pts_.size()),
        ready_(stream_ ? 0 : std::max(maxDepth, 1)), offH_(ready_.size()), offS_(ready_.size()) {}
  void reset(uint64_t pixel) {
    pixel_ = pixel;
    pixelGen_.reset();
    std::fill(ready_.begin(), ready_.end(), 0);
  }
  bool streaming() const { return stream_; }
  // Stream mode: the next point of the pixel's stream.
  Point2 next() { return pixelGen().next(); }
  std::span<const Point2> points(int d) {
    if (!ready_[d]) {
      std::unique_ptr<Generator> depthGen;  // quasi-random generators: a stream per (pixel, depth)
      if (gen_.quasiRandom) depthGen = gen_.make(seed_, hashWords({pixel_, uint64_t(d)}));
      Generator* g = gen_.quasiRandom ? depthGen.get() : &pixelGen();
      g->fill(std::span<Point2>(pts_.data() + size_t(d) * spp_, size_t(spp_)));
      const uint64_t offset = hashWords({seed_, pixel_, uint64_t(d), 0x510770ffull});
      offH_[d] = int(offset % slotsH_);
      offS_[d] = int(offset % slotsS_);
      // Which set index each sample takes at this depth: a uniformly random permutation
      // (Fisher-Yates on a hash). With the identity, sample i would sit in the same slot, shifted,
      // at every bounce, so a pixel would converge to its value given the offsets, not to E[L].
      // (Where the assignment cannot matter — iid points, one slot — stream mode makes no sets.)
      int* perm = perm_.data() + size_t(d) * spp_;
      for (int k = 0; k < spp_; ++k) perm[k] = k;
      for (int k = spp_ - 1; k > 0; --k) {
        // One splitmix64 step per swap, reduced to [0, k] by Lemire's multiply-shift.
        const uint64_t r = mix64(offset + uint64_t(k) * 0x9e3779b97f4a7c15ull) >> 32;
        std::swap(perm[k], perm[(r * uint64_t(k + 1)) >> 32]);
      }
      ready_[d] = 1;
    }
    return {pts_.data() + size_t(d) * spp_, size_t(spp_)};
  }
  // The set index of sample i at depth d; valid after points(d).
  int index(int d, int i) const { return perm_[size_t(d) * spp_ + size_t(i)]; }
  // The set's slot offset (uniform over the slots of `domain`); valid after points(d).
  int offset(int d, Domain domain) const { return domain == Domain::Sphere ? offS_[d] : offH_[d]; }

 private:
  const GeneratorInfo& gen_;
  uint64_t seed_;
  int spp_;
  uint64_t slotsH_, slotsS_;
  bool stream_;
  uint64_t pixel_ = 0;
  // The pixel's one stream (pseudo-random generators), made on first use.
  Generator& pixelGen() {
    if (!pixelGen_) pixelGen_ = gen_.make(seed_, hashWords({pixel_, 0x9e3779b9ull}));
    return *pixelGen_;
  }
  std::unique_ptr<Generator> pixelGen_;
  std::vector<Point2> pts_;
  std::vector<int> perm_;
  std::vector<uint8_t> ready_;
  std::vector<int> offH_, offS_;
};

struct Hit {
  V3 p, ng, ns;  // ng: unit geometric normal (as stored); ns: unit shading normal (same side as ng)
  float t;
  float scale;  // magnitude of the data p was computed from: the ray-offset scale (vecmath.h)
  uint32_t material;
};

// The offset ray origins of a hit point on either side of its surface, each computed on first use
// (next-event estimation and the continuation ray usually leave on the same side).
class HitOrigins {
 public:
  HitOrigins(const Hit& h, V3 nGeo) : h_(h), n_(nGeo) {}
  [[gnu::always_inline]] V3 get(bool up) {
    if (!have_[up]) o_[up] = offsetRayOrigin(h_.p, up ? n_ : -n_, h_.scale), have_[up] = true;
    return o_[up];
  }

 private:
  const Hit& h_;
  V3 n_;
  V3 o_[2];
  bool have_[2] = {false, false};
};

// Out of line on purpose: when inlined, GCC 12 (-O3) was seen to keep the double value of a
// sampler direction in place of its float rounding in some variants, which made the specialised
// and general integrators differ in the last bit.
[[gnu::noinline]] V3 toV3(const Vec3& v) { return {float(v.x), float(v.y), float(v.z)}; }
inline Vec3 toVec3(V3 v) { return {v.x, v.y, v.z}; }
inline float powerHeuristic(float a, float b) {
  const float a2 = a * a, b2 = b * b;
  return a2 / (a2 + b2);
}

// Exact Fresnel reflectance of a smooth dielectric for unpolarised light; cosT is the cosine of
// the refracted direction (0 on total internal reflection, where the result is 1).
inline float fresnelDielectric(float cosI, float eta, float& cosT) {
  const float sin2T = eta * eta * std::max(0.0f, 1.0f - cosI * cosI);
  if (sin2T >= 1.0f) {
    cosT = 0;
    return 1.0f;
  }
  cosT = std::sqrt(1.0f - sin2T);
  // eta = etaI / etaT; rs, rp from the Fresnel equations with etaT normalised to 1.
  const float rs = (eta * cosI - cosT) / (eta * cosI + cosT);
  const float rp = (cosI - eta * cosT) / (cosI + eta * cosT);
  return 0.5f * (rs * rs + rp * rp);
}

// GGX / Trowbridge-Reitz (Walter, Marschner, Li, Torrance 2007, "Microfacet Models for
// Refraction through Rough Surfaces"): D, separable Smith G, sampling of D(h) cos(theta_h).
inline float ggxD(float cosH, float a2) {
  const float c2 = cosH * cosH;
  const float d = c2 * (a2 - 1.0f) + 1.0f;
  return a2 / (kPi * d * d);
}
inline float ggxG1(float cosV, float a2) {
  const float c2 = cosV * cosV;
  const float tan2 = std::max(0.0f, 1.0f - c2) / c2;
  return 2.0f / (1.0f + std::sqrt(1.0f + a2 * tan2));
}

struct Trace {
  std::string text;
  void line(const char* fmt, ...) __attribute__((format(printf, 2, 3)));
};
void Trace::line(const char* fmt, ...) {
  char buf[512];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  text += buf;
  text += '\n';
}

template <uint32_t F, bool MIS>
class PathTracer {
  static constexpr bool kOpaqueMulti = (F & kGlossyR) || (F & kSpecularR);
  static constexpr bool kNee = MIS && (F & (kAreaLight | kEnvLight | kPointLight));

 public:
  PathTracer(const Scene& s, const Method& m, int spp, int maxDepth)
      : s_(s), m_(m), spp_(spp), maxDepth_(maxDepth),
        slotsH_(m.slots(Domain::Hemisphere, spp)), slotsS_(m.slots(Domain::Sphere, spp)) {
    const float fov = s.camera.fovDeg * kPi / 180.0f;
    fwd_ = normalize(s.camera.lookAt - s.camera.position);
    right_ = normalize(cross(fwd_, s.camera.up));
    up_ = cross(right_, fwd_);
    tanHalf_ = std::tan(0.5f * fov);
  }

  int slots(Domain d) const { return d == Domain::Sphere ? slotsS_ : slotsH_; }

  // Radiance of sample i of pixel (x, y) of a w x h image. kTrace: compiled with the debug trace
  // (tr may be non-null); the render loop uses the variant without it.
  template <bool kTrace>
  V3 sample(PixelSets& sets, SampleRng rng, int x, int y, int w, int h, int i, uint64_t& rays, Trace* tr) const {
    const float aspect = float(w) / float(h);
    const BounceRng cam = rng.bounce(-1);
    const float px = (2.0f * (float(x) + cam.get(kDimCameraU)) / float(w) - 1.0f) * tanHalf_ * aspect;
    const float py = (1.0f - 2.0f * (float(y) + cam.get(kDimCameraV)) / float(h)) * tanHalf_;
    V3 org = s_.camera.position;
    V3 dir = normalize(fwd_ + px * right_ + py * up_);
    V3 beta(1.0f), L(0.0f);
    bool specular = true;  // previous bounce was a delta lobe (or the camera)
    float prevPdf = 0;     // solid-angle pdf of the previous BSDF sample (for MIS)

    for (int depth = 0;; ++depth) {
      const BounceRng br = rng.bounce(depth);
      Hit hit;
      ++rays;
      if (!intersect(org, dir, hit)) {
        if constexpr ((F & kEnvLight) != 0) {
          if (s_.hasEnv) {
            float wgt = 1.0f;
            if constexpr (kNee)
              if (!specular) wgt = powerHeuristic(prevPdf, envPdfSel() * (1.0f / (4 * kPi)));
            L += wgt * beta * s_.envRadiance;
            if (kTrace && tr) tr->line("  depth %d: miss -> environment, weight %.9g, L = (%.9g %.9g %.9g)", depth, wgt, L.x, L.y, L.z);
          }
        }
        if (kTrace && tr && !(F & kEnvLight)) tr->line("  depth %d: miss", depth);
        break;
      }
      const Material& mat = s_.materials[hit.material];
      const V3 wo = -dir;
      const bool front = dot(wo, hit.ng) > 0;
      const V3 nGeo = front ? hit.ng : -hit.ng;  // geometric normal on the side of wo
      V3 nSh = nGeo;
      if constexpr ((F & kShadingNormals) != 0) {
        nSh = front ? hit.ns : -hit.ns;
        if (dot(wo, nSh) <= 1e-6f) nSh = nGeo;  // shading normal faces away from the viewer
      }
      if (kTrace && tr)
        tr->line("  depth %d: hit '%s' at (%g %g %g) t=%g, %s face, beta=(%g %g %g)", depth, mat.name.c_str(),
                 hit.p.x, hit.p.y, hit.p.z, hit.t, front ? "front" : "back", beta.x, beta.y, beta.z);

      if constexpr ((F & kAreaLight) != 0) {
        if (mat.emissive()) {
          float wgt = 1.0f;
          if constexpr (kNee) {
            if (!specular) {
              const float cosL = std::fabs(dot(hit.ng, dir));
              const float pdfL = mat.emitAreaPdf * hit.t * hit.t / cosL;
              wgt = powerHeuristic(prevPdf, pdfL);
            }
          }
          L += wgt * beta * mat.emission;
          if (kTrace && tr) tr->line("    emitter, MIS weight %.6g, L = (%g %g %g)", wgt, L.x, L.y, L.z);
        }
      }
      if (depth >= maxDepth_) break;

      HitOrigins origins(hit, nGeo);
      const Frame frame(nSh);
      const V3 woL = frame.toLocal(wo);
      V3 wi, weight;

      if (F & kSpecularT ? (mat.lobes & kSpecularT) != 0 : false) {
        // Smooth dielectric: choose reflection with probability F (Fresnel), so the weight is 1
        // for reflection and tint * (etaI/etaT)^2 for refraction (radiance scaling on crossing).
        const float eta = front ? 1.0f / mat.ior : mat.ior;  // etaI / etaT
        float cosT;
        const float Fr = fresnelDielectric(woL.z, eta, cosT);
        if (br.get(kDimFresnel) < Fr) {
          wi = frame.toWorld({-woL.x, -woL.y, woL.z});
          weight = V3(1.0f);
          if (dot(wi, nGeo) <= 0) break;
        } else {
          wi = frame.toWorld({-eta * woL.x, -eta * woL.y, -cosT});
          weight = (eta * eta) * mat.tint;
          if (dot(wi, nGeo) >= 0) break;
        }
        if (kTrace && tr) tr->line("    dielectric: F=%.6g, %s", Fr, dot(wi, nGeo) > 0 ? "reflect" : "refract");
        specular = true;
      } else {
        // Next-event estimation (one light, chosen by power), MIS with the BSDF pdf.
        if constexpr (kNee) {
          if (!s_.lights.empty() && (mat.lobes & (kDiffuseR | kDiffuseT | kGlossyR)))
            L += beta * nee<kTrace>(hit, origins, mat, frame, woL, nGeo, br, rays, tr);
        }
        // BSDF sampling.
        const Domain domain = (F & kDiffuseT) && (mat.lobes & kDiffuseT) ? Domain::Sphere : Domain::Hemisphere;
        int lobe = 0;  // 0 diffuse, 1 glossy, 2 mirror
        if constexpr (kOpaqueMulti) {
          const float u = br.get(kDimLobe);
          lobe = u < mat.pDiffuse ? 0 : (u < mat.pDiffuse + mat.pGlossy ? 1 : 2);
          if (lobe == 2 && !(mat.lobes & kSpecularR)) lobe = (mat.lobes & kGlossyR) ? 1 : 0;
          if (lobe == 1 && !(mat.lobes & kGlossyR)) lobe = 0;
        }
        if (!(mat.lobes & (kDiffuseR | kDiffuseT | kGlossyR | kSpecularR))) break;  // black surface
        V3 wiL, hL;
        bool haveH = false;
        if (lobe == 0) {
          if (!(mat.lobes & (kDiffuseR | kDiffuseT))) break;
          if (sets.streaming()) {
            const Point2 p = sets.next();
            const Vec3 w = m_.setSample(0, 1, domain, std::span<const Point2>(&p, 1), 0);
            wiL = toV3(w);
            if (kTrace && tr) tr->line("    method sample (stream, %s): uv=(%.17g %.17g), w=(%.17g %.17g %.17g)",
                             domain == Domain::Sphere ? "sphere" : "hemisphere", p.u, p.v, w.x, w.y, w.z);
          } else {
            // points() first: it makes the set and its slot offset on first use at this depth.
            const std::span<const Point2> pts = sets.points(depth);
            const int offset = sets.offset(depth, domain);
            const int k = sets.index(depth, i);
            const Vec3 w = m_.setSample(k, spp_, domain, pts, offset);
            wiL = toV3(w);
            if (kTrace && tr) tr->line("    method sample %d of %d (%s): slot %d, uv=(%.17g %.17g), w=(%.17g %.17g %.17g)", k, spp_,
                             domain == Domain::Sphere ? "sphere" : "hemisphere",
                             m_.slotOf(k, spp_, domain, offset, Fill::Independent), pts[k].u, pts[k].v, w.x, w.y, w.z);
          }
        } else if constexpr ((F & kGlossyR) != 0) {
          if (lobe == 1) {
            const float a2 = mat.alpha * mat.alpha;
            const float u = br.get(kDimGlossyU), v = br.get(kDimGlossyV);
            const float tan2 = a2 * u / (1.0f - u);
            const float cosH = 1.0f / std::sqrt(1.0f + tan2), sinH = std::sqrt(std::max(0.0f, 1.0f - cosH * cosH));
            const float phi = 2 * kPi * v;
            hL = {sinH * std::cos(phi), sinH * std::sin(phi), cosH};
            haveH = true;
            wiL = 2.0f * dot(woL, hL) * hL - woL;
          }
        }
        if constexpr ((F & kSpecularR) != 0) {
          if (lobe == 2) {
            wiL = {-woL.x, -woL.y, woL.z};
            wi = frame.toWorld(wiL);
            if (dot(wi, nGeo) <= 0) break;
            weight = mat.mirror * (1.0f / mat.pMirror);
            specular = true;
            if (kTrace && tr) tr->line("    mirror lobe");
          }
        }
        if (lobe != 2) {
          wi = frame.toWorld(wiL);
          // The sampled side must agree with the geometric normal (else light would leak).
          if ((wiL.z > 0) != (dot(wi, nGeo) > 0) || wiL.z == 0) break;
          float pdf;
          const V3 f = evalBsdf(mat, domain, woL, wiL, pdf, haveH ? &hL : nullptr);
          if (!(pdf > 0)) break;
          weight = f * (std::fabs(wiL.z) / pdf);
          prevPdf = pdf;
          specular = false;
          if (kTrace && tr) {
            tr->line("    %s lobe: wi_local=(%.9g %.9g %.9g) pdf=%.9g weight=(%.9g %.9g %.9g)", lobe == 0 ? "diffuse" : "glossy",
                     wiL.x, wiL.y, wiL.z, pdf, weight.x, weight.y, weight.z);
            if (haveH) tr->line("    sampled half vector h_local=(%.9g %.9g %.9g)", hL.x, hL.y, hL.z);
          }
        }
      }
      beta *= weight;
      if (isBlack(beta)) break;
      // Russian roulette after three bounces, survival probability from the throughput.
      if (depth >= 3) {
        const float q = std::min(maxComp(beta), 0.95f);
        if (br.get(kDimRR) >= q) break;
        beta *= 1.0f / q;
      }
      // Without emitters a ray can hit (area lights, environment), the ray after the last
      // scattering event could only find emission that is not there: not traced.
      if constexpr ((F & (kAreaLight | kEnvLight)) == 0)
        if (depth + 1 >= maxDepth_) break;
      org = origins.get(dot(wi, nGeo) > 0);
      dir = wi;
    }
    return L;
  }

 private:
  const Scene& s_;
  const Method& m_;
  int spp_, maxDepth_, slotsH_, slotsS_;
  V3 fwd_, right_, up_;
  float tanHalf_;

  float envPdfSel() const { return s_.lightSel.back(); }  // env is last

  bool intersect(V3 o, V3 d, Hit& hit) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    rh.ray.org_x = o.x, rh.ray.org_y = o.y, rh.ray.org_z = o.z;
    rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
    rh.ray.tnear = 0, rh.ray.tfar = INFINITY, rh.ray.time = 0, rh.ray.mask = ~0u, rh.ray.id = 0, rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(s_.rtc, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
    hit.t = rh.ray.tfar;
    if constexpr ((F & kSpheres) != 0) {
      if (rh.hit.geomID == s_.sphereGeomId) {
        const Sphere& sp = s_.spheres[rh.hit.primID];
        // Reproject onto the surface: removes the error of o + t d along the ray.
        const V3 n = normalize(V3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z));
        hit.p = sp.center + sp.radius * n;
        hit.scale = sp.offsetScale();
        hit.ng = hit.ns = n;
        hit.material = sp.material;
        return true;
      }
    }
    const Mesh& m = s_.meshes[rh.hit.geomID];
    const uint32_t prim = rh.hit.primID;
    const Mesh::Face& face = m.faces[prim];
    const float u = rh.hit.u, v = rh.hit.v, w = 1.0f - u - v;
    const V3 p0 = face.p0, p1 = face.p1, p2 = face.p2;
    // Barycentric point: accurate to a few ulps of the vertices, unlike o + t d.
    hit.p = w * p0 + u * p1 + v * p2;
    hit.scale = face.scale;
    hit.ng = face.n;
    hit.ns = hit.ng;
    if ((F & kShadingNormals) && !m.normals.empty()) {
      const uint32_t i0 = m.indices[3 * prim], i1 = m.indices[3 * prim + 1], i2 = m.indices[3 * prim + 2];
      const V3 n = w * m.normals[i0] + u * m.normals[i1] + v * m.normals[i2];
      const float len = length(n);
      if (len > 0) {
        hit.ns = n * (1.0f / len);
        if (dot(hit.ns, hit.ng) < 0) hit.ns = -hit.ns;  // shading normal on the side of ng
      }
    }
    hit.material = m.materials[prim];
    return true;
  }

  bool occluded(V3 o, V3 d, float tfar) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay r;
    r.org_x = o.x, r.org_y = o.y, r.org_z = o.z;
    r.dir_x = d.x, r.dir_y = d.y, r.dir_z = d.z;
    r.tnear = 0, r.tfar = tfar, r.time = 0, r.mask = ~0u, r.id = 0, r.flags = 0;
    rtcOccluded1(s_.rtc, &ctx, &r);
    return r.tfar < 0;
  }

  // f (non-delta lobes summed) and the pdf of sampling wi with this material's lobe selection.
  // kPdf = false skips the pdf (the sampler's virtual, double-precision pdf() among it): NEE towards
  // a delta light needs no MIS weight.
  template <bool kPdf = true>
  // hSampled: the half vector the glossy lobe sampled wiL from, if it did. Recomputing it as
  // normalize(wo + wi) cancels when wi is close to -wo (back-scattering at grazing incidence) and
  // gave pdfs up to 49% off there; the sampled one is exact.
  V3 evalBsdf(const Material& mat, Domain domain, V3 woL, V3 wiL, float& pdf, const V3* hSampled = nullptr) const {
    V3 f(0.0f);
    pdf = 0;
    if (wiL.z > 0) {
      if (mat.lobes & kDiffuseR) f = mat.diffuse * kInvPi;
    } else if constexpr ((F & kDiffuseT) != 0) {
      if (mat.lobes & kDiffuseT) f = mat.translucent * kInvPi;
    }
    if (kPdf && (mat.lobes & (kDiffuseR | kDiffuseT))) {
      const float pd = float(m_.pdf(toVec3(wiL), domain));
      if constexpr (kOpaqueMulti) pdf = mat.pDiffuse * pd;
      else pdf = pd;
    }
    if constexpr ((F & kGlossyR) != 0) {
      if ((mat.lobes & kGlossyR) && wiL.z > 0 && woL.z > 0) {
        const V3 hL = hSampled ? *hSampled : normalize(woL + wiL);
        const float a2 = mat.alpha * mat.alpha;
        const float D = ggxD(hL.z, a2);
        const float G = ggxG1(woL.z, a2) * ggxG1(wiL.z, a2);
        f += mat.glossy * (D * G / (4.0f * woL.z * wiL.z));
        if (kPdf) pdf += mat.pGlossy * D * hL.z / (4.0f * std::fabs(dot(woL, hL)));
      }
    }
    return f;
  }

  template <bool kTrace>
  V3 nee(const Hit& hit, HitOrigins& origins, const Material& mat, const Frame& frame, V3 woL, V3 nGeo, BounceRng br,
         uint64_t& rays, Trace* tr) const {
    const float ul = br.get(kDimLight);
    const size_t li = std::min<size_t>(size_t(std::lower_bound(s_.lightCdf.begin(), s_.lightCdf.end(), ul) - s_.lightCdf.begin()),
                                       s_.lights.size() - 1);
    const LightRef& lr = s_.lights[li];
    const float pSel = s_.lightSel[li];
    const float u1 = br.get(kDimLightU), u2 = br.get(kDimLightV);
    V3 wi, Le, q, nL;  // q, nL: point and normal on the light (area lights)
    float qScale = 0;  // offset scale of q (see Hit::scale)
    float dist = INFINITY, pdfL = 0;
    bool delta = false;
    switch (lr.kind) {
      case LightRef::Triangle: {
        if constexpr ((F & kAreaLight) != 0) {
          const Mesh& m = s_.meshes[lr.a];
          const Mesh::Face& face = m.faces[lr.b];
          const V3 p0 = face.p0, p1 = face.p1, p2 = face.p2;
          const float su = std::sqrt(u1);  // uniform triangle point (Shirley's square-root map)
          q = (1.0f - su) * p0 + (u2 * su) * p1 + ((1.0f - u2) * su) * p2;
          qScale = face.scale;
          nL = face.n;
          const V3 d = q - hit.p;
          const float d2 = dot(d, d);
          dist = std::sqrt(d2);
          wi = d * (1.0f / dist);
          const float cosL = std::fabs(dot(nL, wi));
          pdfL = pSel / face.area * d2 / cosL;
          Le = s_.materials[m.materials[lr.b]].emission;
        }
        break;
      }
      case LightRef::SphereL: {
        if constexpr ((F & kAreaLight) != 0 && (F & kSpheres) != 0) {
          const Sphere& sp = s_.spheres[lr.a];
          const float z = 1.0f - 2.0f * u1, r = std::sqrt(std::max(0.0f, 1.0f - z * z)), phi = 2 * kPi * u2;
          const V3 n{r * std::cos(phi), r * std::sin(phi), z};
          q = sp.center + sp.radius * n;
          qScale = sp.offsetScale();
          nL = n;
          const V3 d = q - hit.p;
          const float d2 = dot(d, d);
          dist = std::sqrt(d2);
          wi = d * (1.0f / dist);
          const float cosL = std::fabs(dot(n, wi));
          pdfL = pSel / (4 * kPi * sp.radius * sp.radius) * d2 / cosL;
          Le = s_.materials[sp.material].emission;
        }
        break;
      }
      case LightRef::Point: {
        if constexpr ((F & kPointLight) != 0) {
          const PointLight& pl = s_.pointLights[lr.a];
          q = pl.position;
          const V3 d = pl.position - hit.p;
          const float d2 = dot(d, d);
          dist = std::sqrt(d2);
          wi = d * (1.0f / dist);
          Le = pl.intensity * (1.0f / d2);
          pdfL = pSel;
          delta = true;
        }
        break;
      }
      case LightRef::Env: {
        if constexpr ((F & kEnvLight) != 0) {
          const float z = 1.0f - 2.0f * u1, r = std::sqrt(std::max(0.0f, 1.0f - z * z)), phi = 2 * kPi * u2;
          wi = {r * std::cos(phi), r * std::sin(phi), z};
          Le = s_.envRadiance;
          pdfL = pSel * (1.0f / (4 * kPi));
        }
        break;
      }
    }
    if (!(pdfL > 0) || !std::isfinite(pdfL)) {
      if (kTrace && tr) tr->line("    NEE light %zu: zero pdf", li);
      return V3(0.0f);
    }
    const V3 wiL = frame.toLocal(wi);
    const bool up = dot(wi, nGeo) > 0;
    if ((wiL.z > 0) != up || wiL.z == 0 || (!(F & kDiffuseT) && !up)) {
      if (kTrace && tr) tr->line("    NEE light %zu: direction below the surface", li);
      return V3(0.0f);
    }
    const Domain domain = (F & kDiffuseT) && (mat.lobes & kDiffuseT) ? Domain::Sphere : Domain::Hemisphere;
    float pdfB = 0;
    const V3 f = delta ? evalBsdf<false>(mat, domain, woL, wiL, pdfB) : evalBsdf(mat, domain, woL, wiL, pdfB);
    if (isBlack(f)) {
      if (kTrace && tr) tr->line("    NEE light %zu: BSDF is zero for the light direction", li);
      return V3(0.0f);
    }
    ++rays;
    const V3 o = origins.get(up);
    // The shadow ray runs between the two offset end points (both ends moved off their surfaces
    // with the same robust offset), so it neither stops short nor reaches the emitter itself.
    // A point light is in free space: the ray keeps wi and the distance from the hit point (the
    // origin's offset is a few ulps), which saves a second normalisation.
    V3 sdir = wi;
    float tfar = delta ? dist : INFINITY;
    if (!delta && !std::isinf(dist)) {
      const V3 qo = offsetRayOrigin(q, dot(nL, wi) < 0 ? nL : -nL, qScale);
      const V3 d = qo - o;
      tfar = length(d);
      sdir = d * (1.0f / tfar);
    }
    if (occluded(o, sdir, tfar)) {
      if (kTrace && tr) {
        Hit blocker;
        if (intersect(o, sdir, blocker))
          tr->line("    NEE light %zu: occluded by '%s' at t=%g of %g (origin (%.9g %.9g %.9g))", li,
                   s_.materials[blocker.material].name.c_str(), blocker.t, tfar, o.x, o.y, o.z);
        else
          tr->line("    NEE light %zu: occluded", li);
      }
      return V3(0.0f);
    }
    const float wgt = delta ? 1.0f : powerHeuristic(pdfL, pdfB);
    const V3 c = f * Le * (std::fabs(wiL.z) * wgt / pdfL);
    if (kTrace && tr) tr->line("    NEE light %zu: pdfL=%.6g pdfB=%.6g weight=%.6g contribution=(%.9g %.9g %.9g)", li, pdfL, pdfB, wgt, c.x, c.y, c.z);
    return c;
  }
};

// Compiled variants, cheapest first; a scene uses the first whose bits cover its effect set.
constexpr uint32_t kLights = kAreaLight | kEnvLight | kPointLight;
constexpr uint32_t kVariants[] = {
    kDiffuseR | kAreaLight,
    kDiffuseR | kPointLight,
    kDiffuseR | kEnvLight,
    kDiffuseR | kLights,
    kDiffuseR | kLights | kSpheres | kShadingNormals,
    kDiffuseR | kGlossyR | kSpecularR | kLights | kSpheres | kShadingNormals,
    kDiffuseR | kDiffuseT | kLights | kSpheres | kShadingNormals,
    kDiffuseR | kSpecularT | kLights | kSpheres | kShadingNormals,
    kAllEffects,
};

struct Job {
  const Scene& scene;
  const RenderSettings& st;
  const Method& method;
  const GeneratorInfo& gen;
  int w, h;
  RenderOutput& out;
  std::vector<double>* sum;  // 6 doubles per pixel: sum rgb, sum of squares rgb
  std::vector<uint32_t>* count;
  const std::atomic<bool>* cancel;
  std::function<void(double)> progress;
  int row0 = 0, rows = 0;  // rendered rows [row0, row0 + rows); sum/count hold only these
};

struct TileStats {
  uint64_t rays = 0, paths = 0, nonFinite = 0;
  std::vector<NonFiniteSample> bad;
};

template <uint32_t F, bool MIS>
void runVariant(Job& job) {
  const PathTracer<F, MIS> pt(job.scene, job.method, job.st.spp, job.st.maxDepth);
  const int w = job.w, h = job.h, spp = job.st.spp;
  const uint64_t seed = job.st.seed;
  std::atomic<bool> stop{false};
  std::mutex mu;
  uint64_t rays = 0, paths = 0, nonFinite = 0;
  auto makeSets = [&] {
    return PixelSets(job.gen, seed, spp, job.st.maxDepth, pt.slots(Domain::Hemisphere), pt.slots(Domain::Sphere),
                     (job.scene.effects & kDiffuseT) != 0);
  };

  if (job.st.debugX >= 0) {  // one pixel (and optionally one sample), traced
    Trace tr;
    PixelSets sets = makeSets();
    const int x = job.st.debugX, y = job.st.debugY;
    const uint64_t pix = uint64_t(y) * uint64_t(w) + uint64_t(x);
    sets.reset(pix);
    const uint64_t pixKey = hashWords({seed, pix});
    double* acc = job.sum->data() + 6 * pix;
    for (int i = 0; i < spp; ++i) {
      if (job.st.debugSample >= 0 && i != job.st.debugSample) {
        // In stream mode the samples before s advance the pixel's stream: run them untraced.
        uint64_t ignored = 0;
        if (sets.streaming() && i < job.st.debugSample)
          (void)pt.template sample<false>(sets, SampleRng::of(pixKey, i), x, y, w, h, i, ignored, nullptr);
        continue;
      }
      tr.line("pixel (%d, %d) sample %d:", x, y, i);
      const V3 L = pt.template sample<true>(sets, SampleRng::of(pixKey, i), x, y, w, h, i, rays, &tr);
      tr.line("  => L = (%.9g %.9g %.9g)%s", L.x, L.y, L.z, isFinite(L) ? "" : "  NON-FINITE");
      ++paths;
      if (!isFinite(L)) {
        ++nonFinite;
        job.out.nonFiniteSamples.push_back({x, y, i});
        continue;
      }
      for (int c = 0; c < 3; ++c) acc[c] += L[c], acc[3 + c] += double(L[c]) * L[c];
      ++(*job.count)[pix];
    }
    job.out.debugTrace = tr.text;
    job.out.stats.rays = rays, job.out.stats.paths = paths, job.out.stats.nonFinite = nonFinite;
    return;
  }

  constexpr int kTile = 8;  // 8x8: a short tail when the last tiles run (2 cores, 128x128 = 256 tiles)
  const int row0 = job.row0, rows = job.rows;  // the rows rendered (RenderSettings::rowBegin/rowEnd)
  const int tx = (w + kTile - 1) / kTile, ty = (rows + kTile - 1) / kTile, nTiles = tx * ty;
  std::atomic<int> done{0};
  const int threads = job.st.threads > 0 ? job.st.threads : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, nTiles, 1), [&](const tbb::blocked_range<int>& r) {
      PixelSets sets = makeSets();
      for (int t = r.begin(); t < r.end(); ++t) {
        TileStats ts;
        const int x0 = (t % tx) * kTile, y0 = row0 + (t / tx) * kTile;
        for (int y = y0; y < std::min(y0 + kTile, row0 + rows); ++y)
          for (int x = x0; x < std::min(x0 + kTile, w); ++x) {
            if (stop.load(std::memory_order_relaxed) || (job.cancel && job.cancel->load(std::memory_order_relaxed))) {
              stop = true;
              break;
            }
            const uint64_t pix = uint64_t(y) * uint64_t(w) + uint64_t(x);
            sets.reset(pix);
            const uint64_t pixKey = hashWords({seed, pix});
            const uint64_t local = pix - uint64_t(row0) * uint64_t(w);  // index in the rendered rows
            double* acc = job.sum->data() + 6 * local;
            uint32_t n = 0;
            for (int i = 0; i < spp; ++i) {
              const V3 L = pt.template sample<false>(sets, SampleRng::of(pixKey, i), x, y, w, h, i, ts.rays, nullptr);
              if (!isFinite(L)) {  // counted and reported, excluded from the pixel
                ++ts.nonFinite;
                if (ts.bad.size() < 32) ts.bad.push_back({x, y, i});
                continue;
              }
              for (int c = 0; c < 3; ++c) acc[c] += L[c], acc[3 + c] += double(L[c]) * L[c];
              ++n;
            }
            ts.paths += spp;
            (*job.count)[local] = n;
          }
        {
          std::lock_guard<std::mutex> lock(mu);
          rays += ts.rays, paths += ts.paths, nonFinite += ts.nonFinite;
          for (const auto& b : ts.bad)
            if (job.out.nonFiniteSamples.size() < 32) job.out.nonFiniteSamples.push_back(b);
          const int d = ++done;
          if (job.progress) job.progress(double(d) / nTiles);
        }
      }
    }, tbb::simple_partitioner());
  });
  job.out.stats.rays = rays, job.out.stats.paths = paths, job.out.stats.nonFinite = nonFinite;
  job.out.stats.partial = stop.load();
  // Deterministic order of the reported non-finite samples.
  std::sort(job.out.nonFiniteSamples.begin(), job.out.nonFiniteSamples.end(), [](const auto& a, const auto& b) {
    return std::tie(a.y, a.x, a.sample) < std::tie(b.y, b.x, b.sample);
  });
}

template <size_t I = 0>
void dispatch(uint32_t variant, bool mis, Job& job) {
  if constexpr (I < std::size(kVariants)) {
    if (variant == kVariants[I]) {
      if (mis) runVariant<kVariants[I], true>(job);
      else runVariant<kVariants[I], false>(job);
      return;
    }
    dispatch<I + 1>(variant, mis, job);
  } else {
    throw std::logic_error("no integrator variant for effect set");
  }
}

double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

std::string fmtDouble(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

RenderOutput render(const Scene& scene, const RenderSettings& st, const std::atomic<bool>* cancel,
                    std::function<void(double)> progress) {
  const Method& method = findMethod(st.sampler);       // throw listing valid names
  const GeneratorInfo& gen = findGenerator(st.rng);
  if (st.spp < 1) throw std::invalid_argument("--spp must be >= 1");
  if (st.maxDepth < 0 || st.maxDepth > 1024) throw std::invalid_argument("--max-depth must be in [0, 1024]");
  if (st.integrator != "bsdf" && st.integrator != "mis")
    throw std::invalid_argument("unknown integrator '" + st.integrator + "' (valid: bsdf, mis)");
  if (st.effects != "auto" && st.effects != "all")
    throw std::invalid_argument("unknown effects mode '" + st.effects + "' (valid: auto, all)");
  if (st.threads < 0) throw std::invalid_argument("--threads must be >= 0");
  const int w = st.width > 0 ? st.width : scene.width, h = st.height > 0 ? st.height : scene.height;
  if (w > 1 << 15 || h > 1 << 15) throw std::invalid_argument("image size too large");
  if (st.debugX >= 0 && (st.debugX >= w || st.debugY < 0 || st.debugY >= h))
    throw std::invalid_argument("--debug-pixel outside the " + std::to_string(w) + "x" + std::to_string(h) + " image");
  if (st.debugSample >= st.spp) throw std::invalid_argument("--debug-sample must be < spp");
  const int row0 = st.rowEnd > 0 ? st.rowBegin : 0, rows = st.rowEnd > 0 ? st.rowEnd - st.rowBegin : h;
  if (st.rowEnd > 0 && (st.rowBegin < 0 || st.rowEnd > h || rows < 1))
    throw std::invalid_argument("row range [" + std::to_string(st.rowBegin) + ", " + std::to_string(st.rowEnd) +
                                ") is not inside the " + std::to_string(h) + " rows of the image");
  if (st.rowEnd > 0 && st.debugX >= 0) throw std::invalid_argument("a row range and --debug-pixel do not combine");

  uint32_t variant = kAllEffects;
  if (st.effects == "auto")
    for (uint32_t v : kVariants)
      if ((v & scene.effects) == scene.effects) {
        variant = v;
        break;
      }

  RenderOutput out;
  std::vector<double> sum(size_t(w) * rows * 6, 0.0);
  std::vector<uint32_t> count(size_t(w) * rows, 0);
  Job job{scene, st, method, gen, w, h, out, &sum, &count, cancel, std::move(progress), row0, rows};
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = processCpuSeconds();
  dispatch(variant, st.integrator == "mis", job);
  out.stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.stats.cpuSeconds = processCpuSeconds() - c0;

  out.image.width = out.variance.width = w;
  out.image.height = out.variance.height = rows;
  out.image.rgb.assign(size_t(w) * rows * 3, 0.0f);
  out.variance.rgb.assign(size_t(w) * rows * 3, 0.0f);
  for (size_t p = 0; p < size_t(w) * rows; ++p) {
    const double n = count[p];
    if (n == 0) continue;
    for (int c = 0; c < 3; ++c) {
      const double mean = sum[6 * p + c] / n;
      out.image.rgb[3 * p + c] = float(mean);
      if (n > 1) {
        const double var = std::max(0.0, (sum[6 * p + 3 + c] - n * mean * mean) / (n - 1));
        out.variance.rgb[3 * p + c] = float(var / n);
      }
    }
  }
  out.sceneHash = scene.hash;
  out.effectsSummary = effectsToString(scene.effects);
  out.variant = effectsToString(variant);
  auto& md = out.metadata;
  md["sampler"] = st.sampler;
  md["rng"] = st.rng;
  md["spp"] = std::to_string(st.spp);
  md["seed"] = std::to_string(st.seed);
  md["maxDepth"] = std::to_string(st.maxDepth);
  md["integrator"] = st.integrator;
  md["effects"] = out.effectsSummary;
  md["effectsMode"] = st.effects;
  md["variant"] = out.variant;
  md["renderSeconds"] = fmtDouble(out.stats.seconds);
  md["renderCpuSeconds"] = fmtDouble(out.stats.cpuSeconds);
  md["sceneHash"] = scene.hash;
  md["scene"] = scene.path;
  md["partial"] = out.stats.partial ? "true" : "false";
  md["paths"] = std::to_string(out.stats.paths);
  md["rays"] = std::to_string(out.stats.rays);
  md["nonFinite"] = std::to_string(out.stats.nonFinite);
  return out;
}

}  // namespace sph::render
