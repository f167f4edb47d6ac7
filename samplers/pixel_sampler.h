// The per-pixel direction source of the renderer: "the direction of sample i at bounce depth d
// in this domain" for one pixel, with its density. How the directions are dealt is decided here,
// not by the integrator.
//
// Set mode: the directions at depth d of pixel p are one spp-point set of the method, dealt from
// generator points made the first time a sample of the pixel reaches depth d. Sample i takes set
// index pi_d(i) (a random permutation per (p, d)) with a hashed uniform slot offset per (p, d):
// method.setSample(pi_d(i), spp, domain, points_d, offset_d). With the identity permutation
// sample i would sit in the same slot, shifted, at every bounce, and a pixel would converge to its
// value given the offsets, not to the expectation.
//
// Streams: a quasi-random generator gets an independent stream per (pixel, depth) — consecutive
// chunks of one Sobol'/Halton stream are strongly dependent (indices i and i + spp differ in one
// digit), which would correlate the bounces of a path. A pseudo-random generator gets one stream
// per pixel whose consecutive chunks are the depths' sets, in the order the depths are first
// reached (deterministic: one thread renders a pixel's samples in order); seeding an mt19937 or
// lagged-Fibonacci engine per (pixel, depth) costs as much as rendering.
//
// Stream mode: when the points are iid (pseudo-random generator) and the method has a single slot
// in every domain in use, a set carries no structure, so no sets are made: each request takes the
// next point of the pixel's stream as a one-point set. Requests must then come in the order of the
// samples (a replay of sample s alone first runs samples 0..s-1).
//
// Path-sampler points (usePathSampler): the set of depth d holds the path sampler's 2-D points
// of dimension BsdfDirection at bounce d for the pixel's samples 0..spp-1 instead of generator
// points; dealing (permutation, slot offset) is unchanged. Never stream mode.
//
// The slot offset of each set is reduced modulo the slot counts of both domains once, when the set
// is made (a 64-bit modulo per request is measurable on the renderer's hot path).
//
// Environment sets (environment()): next-event estimation towards an environment draws its
// direction over the whole sphere from sets of its own, one per (pixel, depth), dealt as above
// but from points, slot offsets and permutations independent of the diffuse sets (an environment
// direction equal to a BSDF direction of the same sample would correlate the two estimators of
// MIS). Their points: a generator stream per (pixel, depth) tagged apart from the diffuse one
// (quasi-random), a second pixel stream (pseudo-random; stream mode when the sphere has a single
// slot), or the path sampler's LightPoint numbers (usePathSampler). The diffuse sets and streams
// are the same whether or not environment sets are drawn.
#pragma once
#include <algorithm>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "samplers/generator.h"
#include "samplers/hash.h"
#include "samplers/method.h"
#include "samplers/path_sampler.h"

namespace sph {

// A unit direction in float precision (the renderer's precision).
struct Vec3f {
  float x = 0, y = 0, z = 0;
};

// One direction of the source, rounded to float, with the method's density at the rounded
// direction, and where it came from (for debug traces).
struct DirectionSample {
  Vec3f w;      // unit vector in the domain
  double pdf;   // method.pdf(w, domain): density w.r.t. solid angle
  Point2 uv;    // the generator point
  int index;    // set index (0 in stream mode)
};

// Rounds each component to float. The result is returned in float fields: GCC 12 (-O3) was seen
// to drop the rounding of a double(float(x)) pair in some places (the value then stayed the
// unrounded double), which made the renderer's variants differ in the last bit.
[[gnu::noinline]] inline Vec3f roundToFloat(const Vec3& v) { return {float(v.x), float(v.y), float(v.z)}; }
inline Vec3 toVec3(Vec3f v) { return {v.x, v.y, v.z}; }

class PixelSampler {
 public:
  // sphereUsed: whether the sphere domain will be requested at all (some surface has a diffuse
  // BTDF); stream mode needs one slot only in the domains in use.
  // envUsed: whether environment() will be called (the scene has an environment sampled by the
  // method); it changes nothing of the diffuse directions.
  PixelSampler(const Method& method, const GeneratorInfo& gen, uint64_t seed, int spp, int maxDepth, bool sphereUsed,
               bool envUsed = false)
      : m_(method), gen_(gen), seed_(seed), spp_(spp),
        slotsH_(uint64_t(method.slots(Domain::Hemisphere, spp))), slotsS_(uint64_t(method.slots(Domain::Sphere, spp))),
        stream_(!gen.quasiRandom && slotsH_ == 1 && (!sphereUsed || slotsS_ == 1)),
        pts_(stream_ ? 0 : size_t(spp) * std::max(maxDepth, 1)), perm_(pts_.size()),
        ready_(stream_ ? 0 : std::max(maxDepth, 1)), offH_(ready_.size()), offS_(ready_.size()),
        depths_(std::max(maxDepth, 1)) {
    envUsed_ = envUsed;
    envStream_ = !gen.quasiRandom && slotsS_ == 1;
    if (envUsed && !envStream_) env_.resize(size_t(depths_), size_t(spp));
  }

  // Takes the set points from `ps` (made for the image and spp being rendered) from now on.
  void usePathSampler(const PathSampler& ps) {
    path_.emplace(ps);
    stream_ = false;
    pts_.assign(size_t(spp_) * depths_, Point2{});
    perm_.assign(pts_.size(), 0);
    ready_.assign(size_t(depths_), 0);
    offH_.assign(size_t(depths_), 0);
    offS_.assign(size_t(depths_), 0);
    envStream_ = false;
    if (envUsed_) env_.resize(size_t(depths_), size_t(spp_));
  }

  const Method& method() const { return m_; }
  bool streaming() const { return stream_; }
  int spp() const { return spp_; }

  void startPixel(uint64_t pixel) {
    pixel_ = pixel;
    pixelGen_.reset();
    envGen_.reset();
    std::fill(ready_.begin(), ready_.end(), 0);
    std::fill(env_.ready.begin(), env_.ready.end(), 0);
  }

  // The direction of sample i (0 <= i < spp) at depth d (0 <= d < maxDepth) in `domain`.
  // Inlined into the renderer's path loop (its own call was measurable there).
  [[gnu::always_inline]] DirectionSample direction(int i, int d, Domain domain) {
    DirectionSample s;
    if (stream_) {
      s.uv = pixelGen().next();
      s.index = 0;
      s.w = roundToFloat(m_.setSample(0, 1, domain, std::span<const Point2>(&s.uv, 1), 0));
    } else {
      const std::span<const Point2> pts = points(d);
      s.index = perm_[size_t(d) * spp_ + size_t(i)];
      s.uv = pts[s.index];
      s.w = roundToFloat(m_.setSample(s.index, spp_, domain, pts, offset(d, domain)));
    }
    s.pdf = m_.pdf(toVec3(s.w), domain);
    return s;
  }
  // The environment direction of sample i at depth d: a direction over the whole sphere from the
  // (pixel, depth)'s environment set, with the method's density.
  [[gnu::always_inline]] DirectionSample environment(int i, int d) {
    DirectionSample s;
    if (envStream_) {
      s.uv = envGen().next();
      s.index = 0;
      s.w = roundToFloat(m_.setSample(0, 1, Domain::Sphere, std::span<const Point2>(&s.uv, 1), 0));
    } else {
      if (!env_.ready[size_t(d)]) makeEnvSet(d);
      const Point2* pts = env_.pts.data() + size_t(d) * spp_;
      s.index = env_.perm[size_t(d) * spp_ + size_t(i)];
      s.uv = pts[s.index];
      s.w = roundToFloat(
          m_.setSample(s.index, spp_, Domain::Sphere, std::span<const Point2>(pts, size_t(spp_)), env_.offset[size_t(d)]));
    }
    s.pdf = m_.pdf(toVec3(s.w), Domain::Sphere);
    return s;
  }
  // The slot a set-mode sample took (for traces; valid after direction(i, d, domain)).
  int slot(int i, int d, Domain domain) const {
    return m_.slotOf(perm_[size_t(d) * spp_ + size_t(i)], spp_, domain, offset(d, domain), Fill::Independent);
  }

 private:
  int offset(int d, Domain domain) const { return domain == Domain::Sphere ? offS_[d] : offH_[d]; }

  [[gnu::always_inline]] std::span<const Point2> points(int d) {
    if (!ready_[d]) makeSet(d);
    return {pts_.data() + size_t(d) * spp_, size_t(spp_)};
  }
  // Once per (pixel, depth): the points, slot offsets and permutation of the set.
  [[gnu::noinline]] void makeSet(int d) {
    if (path_) {
      const int x = int(pixel_ % uint64_t(path_->width())), y = int(pixel_ / uint64_t(path_->width()));
      for (int j = 0; j < spp_; ++j) {
        path_->startPixelSample(x, y, uint32_t(j));
        pts_[size_t(d) * spp_ + size_t(j)] = path_->get2DPrecise(d, PathDim2::BsdfDirection);
      }
    } else {
      std::unique_ptr<Generator> depthGen;  // quasi-random generators: a stream per (pixel, depth)
      if (gen_.quasiRandom) depthGen = gen_.make(seed_, hashWords({pixel_, uint64_t(d)}));
      Generator* g = gen_.quasiRandom ? depthGen.get() : &pixelGen();
      g->fill(std::span<Point2>(pts_.data() + size_t(d) * spp_, size_t(spp_)));
    }
    const uint64_t offset = hashWords({seed_, pixel_, uint64_t(d), 0x510770ffull});
    offH_[d] = int(offset % slotsH_);
    offS_[d] = int(offset % slotsS_);
    deal(perm_.data() + size_t(d) * spp_, offset);
    ready_[d] = 1;
  }
  // Once per (pixel, depth): the environment set, from streams and hashes tagged apart.
  [[gnu::noinline]] void makeEnvSet(int d) {
    Point2* pts = env_.pts.data() + size_t(d) * spp_;
    if (path_) {
      const int x = int(pixel_ % uint64_t(path_->width())), y = int(pixel_ / uint64_t(path_->width()));
      for (int j = 0; j < spp_; ++j) {
        path_->startPixelSample(x, y, uint32_t(j));
        pts[j] = path_->get2DPrecise(d, PathDim2::LightPoint);
      }
    } else if (gen_.quasiRandom) {
      gen_.make(seed_, hashWords({pixel_, uint64_t(d), kEnvTag}))->fill(std::span<Point2>(pts, size_t(spp_)));
    } else {
      envGen().fill(std::span<Point2>(pts, size_t(spp_)));
    }
    const uint64_t offset = hashWords({seed_, pixel_, uint64_t(d), kEnvTag});
    env_.offset[size_t(d)] = int(offset % slotsS_);
    deal(env_.perm.data() + size_t(d) * spp_, offset);
    env_.ready[size_t(d)] = 1;
  }
  // A permutation of 0..spp-1 by Fisher-Yates on a hash: one splitmix64 step per swap, reduced to
  // [0, k] by Lemire's multiply-shift.
  void deal(int* perm, uint64_t offset) const {
    for (int k = 0; k < spp_; ++k) perm[k] = k;
    for (int k = spp_ - 1; k > 0; --k) {
      const uint64_t r = mix64(offset + uint64_t(k) * 0x9e3779b97f4a7c15ull) >> 32;
      std::swap(perm[k], perm[(r * uint64_t(k + 1)) >> 32]);
    }
  }
  // The pixel's one stream (pseudo-random generators), made on first use.
  [[gnu::always_inline]] Generator& pixelGen() {
    if (!pixelGen_) makePixelGen();
    return *pixelGen_;
  }
  [[gnu::noinline]] void makePixelGen() { pixelGen_ = gen_.make(seed_, hashWords({pixel_, 0x9e3779b9ull})); }
  // The pixel's environment stream (pseudo-random generators), made on first use.
  [[gnu::always_inline]] Generator& envGen() {
    if (!envGen_) makeEnvGen();
    return *envGen_;
  }
  [[gnu::noinline]] void makeEnvGen() { envGen_ = gen_.make(seed_, hashWords({pixel_, kEnvTag})); }

  static constexpr uint64_t kEnvTag = 0xe4f1a0e5ull;  // the environment sets' streams and hashes
  // Points, permutation, slot offset (sphere) and readiness of the environment sets per depth.
  struct EnvSets {
    std::vector<Point2> pts;
    std::vector<int> perm;
    std::vector<int> offset;
    std::vector<uint8_t> ready;
    void resize(size_t depths, size_t spp) {
      pts.assign(depths * spp, Point2{});
      perm.assign(depths * spp, 0);
      offset.assign(depths, 0);
      ready.assign(depths, 0);
    }
  };

  const Method& m_;
  const GeneratorInfo& gen_;
  uint64_t seed_;
  int spp_;
  uint64_t slotsH_, slotsS_;
  bool stream_;
  uint64_t pixel_ = 0;
  std::unique_ptr<Generator> pixelGen_;
  std::vector<Point2> pts_;
  std::vector<int> perm_;
  std::vector<uint8_t> ready_;
  std::vector<int> offH_, offS_;
  int depths_;
  std::optional<PathSampler> path_;
  bool envUsed_ = false, envStream_ = false;
  std::unique_ptr<Generator> envGen_;
  EnvSets env_;
};

}  // namespace sph
