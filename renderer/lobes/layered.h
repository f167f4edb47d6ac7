// A layered BSDF: an interface `Top` over a base `Bottom` with a homogeneous slab between them
// (thickness in units of the mean free path, single-scattering albedo, Henyey-Greenstein phase
// function), evaluated and sampled stochastically by random walks through the slab, as pbrt-v4's
// LayeredBxDF (pbrt-v4 src/pbrt/bxdfs.h; PBR 4th ed., sec. 14.3), after Guo, Hasan, Zhao 2018,
// "Position-Free Monte Carlo Simulation for Arbitrary Layered BSDFs" (ACM TOG 37(6)).
//   f(wo, wi):   an unbiased estimate (nSamples walks, maxDepth events each): the entrance
//                reflection plus walks from wo with next-event estimation towards wi through the
//                exit interface, MIS-weighted (power heuristic) against a direction sampled from
//                wi; the MIS partner densities are those of the strategies actually used (one
//                deliberate difference from pbrt-v4, see walkInterface).
//   sample(wo):  one walk from wo; its weight f |cos| / pdf is exact for the walk, but the pdf is
//                not the BSDF's density (pbrt's pdfIsProportional): MIS takes pdf() instead.
//   pdf(wo, wi): an approximation of the density (0.9 of a stochastic estimate of the TRT / TT
//                terms plus 0.1 of the uniform sphere), only for MIS weights.
// The walks' random numbers come from a generator seeded by a hash of the directions (and of the
// caller's numbers for sample()), so f and pdf are deterministic functions of their arguments:
// MIS weights built from them still sum to one, which keeps the estimator unbiased.
// Two-sided (pbrt-v4's coated materials): wo below the surface is mirrored to the top.
//
// CoatedLobe (at the end): such a BSDF as a lobe of the lobe list, the part every coated material
// shares (renderer/lobes/coated_diffuse.h, coated_conductor.h).
#pragma once
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "renderer/lobes/bxdf.h"
#include "renderer/lobes/lobe.h"
#include "renderer/lobes/microfacet.h"
#include "samplers/hash.h"

namespace sph::render::bxdf {

// The walk's uniform numbers in [0, 1): a splitmix64 stream (Steele, Lea, Flood 2014) from a hash.
class WalkRng {
 public:
  explicit WalkRng(uint64_t seed) : state_(seed) {}
  float operator()() {
    state_ += 0x9e3779b97f4a7c15ull;
    return float(mix64(state_) >> 40) * 0x1.0p-24f;  // 24 bits: strictly below 1
  }

 private:
  uint64_t state_;
};

inline uint64_t hashDirection(V3 w) {
  return (uint64_t(std::bit_cast<uint32_t>(w.x)) << 32 | std::bit_cast<uint32_t>(w.y)) ^
         mix64(std::bit_cast<uint32_t>(w.z));
}

// Henyey & Greenstein 1941 phase function, pbrt's convention: both directions point away from the
// scattering point, so p(wo, wi) = HG(wo.wi, g) peaks at wi = -wo for g > 0 (forward scattering).
struct HenyeyGreenstein {
  float g = 0;
  static float value(float cosTheta, float g) {
    const float denom = 1.0f + g * g + 2.0f * g * cosTheta;
    return (1.0f - g * g) / (4.0f * kPi * denom * std::sqrt(std::max(0.0f, denom)));
  }
  float p(V3 wo, V3 wi) const { return value(dot(wo, wi), g); }
  // Exact inversion of the HG cdf in cos(theta) about wo (PBR 4th ed., sec. 11.3.1); pdf = p.
  V3 sample(V3 wo, float u0, float u1, float& pdf) const {
    float cosTheta;
    if (std::fabs(g) < 1e-3f) {
      cosTheta = 1.0f - 2.0f * u0;
    } else {
      const float t = (1.0f - g * g) / (1.0f + g - 2.0f * g * u0);
      cosTheta = -(1.0f + g * g - t * t) / (2.0f * g);
    }
    cosTheta = std::clamp(cosTheta, -1.0f, 1.0f);
    const float sinTheta = std::sqrt(std::max(0.0f, 1.0f - cosTheta * cosTheta)), phi = 2.0f * kPi * u1;
    const Frame fr(wo);
    pdf = value(cosTheta, g);
    return normalize(fr.toWorld(V3(sinTheta * std::cos(phi), sinTheta * std::sin(phi), cosTheta)));
  }
};

struct LayerParams {
  float thickness = 0.01f;  // optical thickness of the slab (sigma_t = 1)
  V3 albedo{0.f};           // single-scattering albedo of the slab (0: no medium)
  float g = 0;              // Henyey-Greenstein asymmetry
  int maxDepth = 10;        // scattering events per walk
  int nSamples = 1;         // walks per evaluation
};

template <class Top, class Bottom>
class Layered {
 public:
  Layered(const Top& top, const Bottom& bottom, const LayerParams& p)
      : top_(top), bottom_(bottom), p_(p), thickness_(std::max(p.thickness, std::numeric_limits<float>::min())) {}

  // Top specular and a reflection from it: the sample is a Dirac one.
  bool topSpecular() const { return top_.isSpecular(); }

  V3 f(V3 wo, V3 wi, Mode mode) const;
  Sample sample(V3 wo, float uc, float u0, float u1, Mode mode) const;
  float pdf(V3 wo, V3 wi, Mode mode) const;

 private:
  Top top_;
  Bottom bottom_;
  LayerParams p_;
  float thickness_;

  static float tr(float dz, V3 w) {
    if (std::fabs(dz) <= std::numeric_limits<float>::min()) return 1.0f;
    return std::exp(-std::fabs(dz / w.z));
  }
  static float powerHeuristic(float a, float b) {
    const float a2 = a * a, b2 = b * b;
    return (a2 + b2) > 0 ? a2 / (a2 + b2) : 0.0f;
  }
  static bool usable(const Sample& s) { return s.valid && !isBlack(s.f) && s.pdf > 0 && s.wi.z != 0; }

  // One interface of the slab, chosen at run time (the walk alternates between them).
  struct Side {
    const Layered* l;
    bool isTop;
    bool isSpecular() const { return isTop ? l->top_.isSpecular() : l->bottom_.isSpecular(); }
    V3 f(V3 a, V3 b, Mode m) const { return isTop ? l->top_.f(a, b, m) : l->bottom_.f(a, b, m); }
    float pdf(V3 a, V3 b, Mode m, ReflTrans rt = kAll) const { return isTop ? l->top_.pdf(a, b, m, rt) : l->bottom_.pdf(a, b, m, rt); }
    Sample sample(V3 a, float uc, float u0, float u1, Mode m, ReflTrans rt = kAll) const {
      return isTop ? l->top_.sample(a, uc, u0, u1, m, rt) : l->bottom_.sample(a, uc, u0, u1, m, rt);
    }
  };

  V3 evalWalk(V3 wo, V3 wi, Mode mode, bool enteredTop, WalkRng& r) const;
  bool walkMedium(V3& f, V3& beta, V3& w, float& z, float exitZ, const Side& exit, const Sample& wis, V3 wi, Mode mode,
                  WalkRng& r, bool& scattered) const;
  void walkInterface(V3& f, V3& beta, V3& w, const Side& nonExit, const Side& exit, const Sample& wis, V3 wi, Mode mode,
                     WalkRng& r, bool& stop) const;
  float pdfTerm(V3 wo, V3 wi, Mode mode, bool enteredTop, WalkRng& r) const;
};

// --- evaluation ----------------------------------------------------------------------------

template <class Top, class Bottom>
V3 Layered<Top, Bottom>::f(V3 wo, V3 wi, Mode mode) const {
  if (wo.z < 0) wo = -wo, wi = -wi;  // two-sided
  const bool enteredTop = true;
  const Side enter{this, true};
  V3 f(0.0f);
  if (sameHemisphere(wo, wi)) f = float(p_.nSamples) * enter.f(wo, wi, mode);
  WalkRng r(hashWords({hashDirection(wo), hashDirection(wi)}));
  for (int s = 0; s < p_.nSamples; ++s) f += evalWalk(wo, wi, mode, enteredTop, r);
  return f / float(p_.nSamples);
}

// One walk of f's estimate: into the slab through the entrance, then up to maxDepth events, each
// adding the next-event estimate through the exit interface (pbrt-v4 LayeredBxDF::f).
template <class Top, class Bottom>
V3 Layered<Top, Bottom>::evalWalk(V3 wo, V3 wi, Mode mode, bool enteredTop, WalkRng& r) const {
  const Side enter{this, enteredTop};
  const bool exitBottom = sameHemisphere(wo, wi) ^ enteredTop;
  const Side exit{this, !exitBottom}, nonExit{this, exitBottom};
  const float exitZ = exitBottom ? 0.0f : thickness_;
  V3 f(0.0f);
  float uc = r(), u0 = r(), u1 = r();
  const Sample wos = enter.sample(wo, uc, u0, u1, mode, kTransmission);
  if (!usable(wos)) return f;
  uc = r(), u0 = r(), u1 = r();
  const Sample wis = exit.sample(wi, uc, u0, u1, adjoint(mode), kTransmission);
  if (!usable(wis)) return f;
  V3 beta = wos.f * (std::fabs(wos.wi.z) / wos.pdf);
  float z = enteredTop ? thickness_ : 0.0f;
  V3 w = wos.wi;
  for (int depth = 0; depth < p_.maxDepth; ++depth) {
    if (depth > 3 && maxComp(beta) < 0.25f) {  // Russian roulette
      const float q = std::max(0.0f, 1.0f - maxComp(beta));
      if (r() < q) break;
      beta *= 1.0f / (1.0f - q);
    }
    if (isBlack(p_.albedo)) {
      z = (z == thickness_) ? 0.0f : thickness_;
      beta *= tr(thickness_, w);
    } else {
      bool scattered = false;
      if (!walkMedium(f, beta, w, z, exitZ, exit, wis, wi, mode, r, scattered)) continue;
      if (scattered) continue;
    }
    if (z == exitZ) {  // reflection back into the slab at the exit interface
      uc = r(), u0 = r(), u1 = r();
      const Sample bs = exit.sample(-w, uc, u0, u1, mode, kReflection);
      if (!usable(bs)) break;
      beta *= bs.f * (std::fabs(bs.wi.z) / bs.pdf);
      w = bs.wi;
    } else {
      bool stop = false;
      walkInterface(f, beta, w, nonExit, exit, wis, wi, mode, r, stop);
      if (stop) break;
    }
  }
  return f;
}

// A free flight in the slab: a scattering event inside (NEE through the exit, then a phase
// sample; scattered = true) or arrival at an interface (z set to it). False: a zero-length step.
template <class Top, class Bottom>
bool Layered<Top, Bottom>::walkMedium(V3& f, V3& beta, V3& w, float& z, float exitZ, const Side& exit, const Sample& wis,
                                      V3 wi, Mode mode, WalkRng& r, bool& scattered) const {
  const HenyeyGreenstein phase{p_.g};
  const float dz = -std::log(1.0f - r()) * std::fabs(w.z);  // exponential flight, sigma_t = 1, along z
  const float zp = w.z > 0 ? z + dz : z - dz;
  if (zp == z) return false;
  if (0 < zp && zp < thickness_) {
    const float wt = exit.isSpecular() ? 1.0f : powerHeuristic(wis.pdf, phase.p(-w, -wis.wi));
    f += beta * p_.albedo * phase.p(-w, -wis.wi) * wt * tr(zp - exitZ, wis.wi) * wis.f / wis.pdf;
    float psPdf;
    const float u0 = r(), u1 = r();
    const V3 psWi = phase.sample(-w, u0, u1, psPdf);
    scattered = true;
    if (!(psPdf > 0) || psWi.z == 0) return false;
    beta *= p_.albedo;  // p / pdf = 1 for the exactly sampled phase function
    w = psWi;
    z = zp;
    if (((z < exitZ && w.z > 0) || (z > exitZ && w.z < 0)) && !exit.isSpecular()) {
      const V3 fExit = exit.f(-w, wi, mode);
      if (!isBlack(fExit)) {
        // The other strategy's density of this direction: wis samples -w from wi (see walkInterface).
        const float exitPdf = exit.pdf(wi, -w, adjoint(mode), kTransmission);
        f += beta * tr(zp - exitZ, psWi) * fExit * powerHeuristic(psPdf, exitPdf);
      }
    }
    return true;
  }
  z = std::clamp(zp, 0.0f, thickness_);
  return true;
}

// Scattering at the interface that is not the exit: NEE along the pre-sampled exit direction and
// along the sampled one, MIS-weighted; the walk continues with the sampled reflection.
template <class Top, class Bottom>
void Layered<Top, Bottom>::walkInterface(V3& f, V3& beta, V3& w, const Side& nonExit, const Side& exit, const Sample& wis,
                                         V3 wi, Mode mode, WalkRng& r, bool& stop) const {
  if (!nonExit.isSpecular()) {
    const float wt = exit.isSpecular() ? 1.0f : powerHeuristic(wis.pdf, nonExit.pdf(-w, -wis.wi, mode));
    f += beta * nonExit.f(-w, -wis.wi, mode) * std::fabs(wis.wi.z) * wt * tr(thickness_, wis.wi) * wis.f / wis.pdf;
  }
  const float uc = r(), u0 = r(), u1 = r();
  const Sample bs = nonExit.sample(-w, uc, u0, u1, mode, kReflection);
  if (!usable(bs)) {
    stop = true;
    return;
  }
  beta *= bs.f * (std::fabs(bs.wi.z) / bs.pdf);
  w = bs.wi;
  if (!exit.isSpecular()) {
    const V3 fExit = exit.f(-w, wi, mode);
    if (!isBlack(fExit)) {
      // MIS partner of the wis strategy above, which samples the inside direction -w from wi in
      // the adjoint mode: its density is exit.pdf(wi, -w, adjoint). pbrt-v4 takes
      // exit.PDF(-w, wi, mode), the density of the reverse sampling; for a rough exit the two
      // strategies' weights then do not sum to one and f is biased (test_layered's
      // SamplingAgreesWithEvaluation measures 10-22% in some direction bins with that weight).
      const float wt = nonExit.isSpecular() ? 1.0f : powerHeuristic(bs.pdf, exit.pdf(wi, -w, adjoint(mode), kTransmission));
      f += beta * tr(thickness_, bs.wi) * fExit * wt;
    }
  }
}

// --- sampling ------------------------------------------------------------------------------

// The walk carries its throughput beta = (product of f |cos|) / (product of pdfs) rather than the
// two products, which underflow in float after some tens of events in a scattering slab; the
// sample is returned as f = beta / |cos(wi)| with pdf 1 (pbrt-v4's pdfIsProportional).
template <class Top, class Bottom>
Sample Layered<Top, Bottom>::sample(V3 wo, float uc, float u0, float u1, Mode mode) const {
  const bool flip = wo.z < 0;
  if (flip) wo = -wo;
  Sample bs = top_.sample(wo, uc, u0, u1, mode);
  if (!usable(bs)) return Sample{};
  if (bs.reflection) {
    if (flip) bs.wi = -bs.wi;
    return bs;
  }
  V3 w = bs.wi;
  bool specularPath = bs.specular;
  WalkRng r(hashWords({hashDirection(wo), std::bit_cast<uint32_t>(uc), std::bit_cast<uint32_t>(u0), std::bit_cast<uint32_t>(u1)}));
  V3 beta = bs.f * (std::fabs(bs.wi.z) / bs.pdf);
  float z = thickness_;
  const HenyeyGreenstein phase{p_.g};
  for (int depth = 0; depth < p_.maxDepth; ++depth) {
    if (depth > 3 && maxComp(beta) < 0.25f) {  // Russian roulette
      const float q = std::max(0.0f, 1.0f - maxComp(beta));
      if (r() < q) return Sample{};
      beta *= 1.0f / (1.0f - q);
    }
    if (w.z == 0) return Sample{};
    if (!isBlack(p_.albedo)) {
      const float dz = -std::log(1.0f - r()) * std::fabs(w.z);
      const float zp = w.z > 0 ? z + dz : z - dz;
      if (zp == z) return Sample{};
      if (0 < zp && zp < thickness_) {
        float psPdf;
        const float v0 = r(), v1 = r();
        const V3 psWi = phase.sample(-w, v0, v1, psPdf);
        if (!(psPdf > 0) || psWi.z == 0) return Sample{};
        beta *= p_.albedo;  // p / pdf = 1 for the exactly sampled phase function
        specularPath = false;
        w = psWi, z = zp;
        continue;
      }
      z = std::clamp(zp, 0.0f, thickness_);
    } else {
      z = (z == thickness_) ? 0.0f : thickness_;
      beta *= tr(thickness_, w);
    }
    const Side side{this, z != 0};
    const float vc = r(), v0 = r(), v1 = r();
    const Sample is = side.sample(-w, vc, v0, v1, mode);
    if (!usable(is)) return Sample{};
    beta *= is.f * (1.0f / is.pdf);
    specularPath &= is.specular;
    w = is.wi;
    if (!is.reflection) {  // left the slab
      Sample out;
      out.valid = true;
      out.f = beta, out.pdf = 1, out.wi = flip ? -w : w;
      out.specular = specularPath;
      out.reflection = sameHemisphere(wo, w);
      out.pdfIsProportional = true;
      return out;
    }
    beta *= std::fabs(is.wi.z);
  }
  return Sample{};
}

// --- density (for MIS weights) -------------------------------------------------------------

template <class Top, class Bottom>
float Layered<Top, Bottom>::pdf(V3 wo, V3 wi, Mode mode) const {
  if (wo.z < 0) wo = -wo, wi = -wi;
  WalkRng r(hashWords({hashDirection(wi), hashDirection(wo)}));
  const bool enteredTop = true;
  float pdfSum = 0;
  if (sameHemisphere(wo, wi)) pdfSum += float(p_.nSamples) * top_.pdf(wo, wi, mode, kReflection);
  for (int s = 0; s < p_.nSamples; ++s) pdfSum += pdfTerm(wo, wi, mode, enteredTop, r);
  return 0.1f * (1.0f / (4.0f * kPi)) + 0.9f * (pdfSum / float(p_.nSamples));
}

// One stochastic estimate of the TRT (reflection) or TT (transmission) density (pbrt-v4).
template <class Top, class Bottom>
float Layered<Top, Bottom>::pdfTerm(V3 wo, V3 wi, Mode mode, bool enteredTop, WalkRng& r) const {
  if (sameHemisphere(wo, wi)) {
    const Side rI{this, !enteredTop}, tI{this, enteredTop};
    float c = r(), a = r(), b = r();
    const Sample wos = tI.sample(wo, c, a, b, mode, kTransmission);
    c = r(), a = r(), b = r();
    const Sample wis = tI.sample(wi, c, a, b, adjoint(mode), kTransmission);
    if (!(wos.valid && !isBlack(wos.f) && wos.pdf > 0 && wis.valid && !isBlack(wis.f) && wis.pdf > 0)) return 0;
    if (tI.isSpecular()) return rI.pdf(-wos.wi, -wis.wi, mode);
    c = r(), a = r(), b = r();
    const Sample rs = rI.sample(-wos.wi, c, a, b, mode);
    if (!(rs.valid && !isBlack(rs.f) && rs.pdf > 0)) return 0;
    if (rI.isSpecular()) return tI.pdf(-rs.wi, wi, mode);
    const float rPdf = rI.pdf(-wos.wi, -wis.wi, mode), tPdf = tI.pdf(-rs.wi, wi, mode);
    return powerHeuristic(wis.pdf, rPdf) * rPdf + powerHeuristic(rs.pdf, tPdf) * tPdf;
  }
  const Side toI{this, enteredTop}, tiI{this, !enteredTop};
  float c = r(), a = r(), b = r();
  const Sample wos = toI.sample(wo, c, a, b, mode);
  if (!usable(wos) || wos.reflection) return 0;
  c = r(), a = r(), b = r();
  const Sample wis = tiI.sample(wi, c, a, b, adjoint(mode));
  if (!usable(wis) || wis.reflection) return 0;
  if (toI.isSpecular()) return tiI.pdf(-wos.wi, wi, mode);
  if (tiI.isSpecular()) return toI.pdf(wo, -wis.wi, mode);
  return 0.5f * (toI.pdf(wo, -wis.wi, mode) + tiI.pdf(-wos.wi, wi, mode));
}

}  // namespace sph::render::bxdf

namespace sph::render {

// A two-sided layered BSDF as a lobe (pbrt-v4's coated materials, LayeredBxDF<..., twoSided>):
// the traits, sample and evalPdf every coated lobe shares. A coated lobe derives from it and adds
// its parameter table, its three names and a constructor giving the interface, the base and its
// Params, whose slab members (thickness, albedo, g, maxDepth, nSamples) this reads.
// The sample is one random walk whose weight is exact for the walk; its pdf is not the BSDF's
// density, so the lobe sets its own weight (kOwnWeight) and gives the walk-independent pdf()
// estimate as the density for MIS. A walk that met only specular events (the reflection at a
// smooth coat) is a Dirac sample. The walks use their own generator, not the direction source.
template <class Top, class Bottom>
struct CoatedLobe {
  static constexpr bool kDelta = false, kAlone = true, kDirectionSource = false, kConservesEnergy = false;
  static constexpr bool kOwnWeight = true;
  static constexpr Domain kDomain = Domain::Hemisphere;
  static constexpr std::array<int, 0> kMtlIllum{};  // no MTL illumination model

  bxdf::Layered<Top, Bottom> l;
  template <class Params>
  CoatedLobe(const Top& top, const Bottom& bottom, const Params& p, const ShadingContext& at)
      : l(top, bottom, slab(p, at)) {}

  template <class Draw>
  bool sample(V3 wo, Draw& draw, LobeSample& s) const {
    const float uc = draw(LobeU::Fresnel), u0 = draw(LobeU::GlossyU), u1 = draw(LobeU::GlossyV);
    const bxdf::Sample bs = l.sample(wo, uc, u0, u1, bxdf::Mode::Radiance);
    if (!bs.valid || !(bs.wi.z > 0)) return false;  // reflection only: the bases do not transmit
    s.wi = bs.wi;
    s.weight = bs.f * (std::fabs(bs.wi.z) / bs.pdf);
    s.delta = bs.specular;
    s.pdf = bs.specular ? 0.0f : l.pdf(wo, bs.wi, bxdf::Mode::Radiance);
    return s.delta || s.pdf > 0;
  }
  template <bool kPdf>
  V3 evalPdf(V3 wo, V3 wi, float pSelect, float& pdf, const LobeSample*) const {
    if (!(wo.z > 0 && wi.z > 0)) return V3(0.0f);
    if constexpr (kPdf) pdf += pSelect * l.pdf(wo, wi, bxdf::Mode::Radiance);
    return l.f(wo, wi, bxdf::Mode::Radiance);
  }

 private:
  // Walk depth and count are parameters like the others (a texture may bind them), rounded here.
  template <class Params>
  static bxdf::LayerParams slab(const Params& p, const ShadingContext& at) {
    bxdf::LayerParams s;
    s.thickness = p.thickness.eval(at), s.albedo = p.albedo.eval(at), s.g = p.g.eval(at);
    s.maxDepth = int(std::lround(p.maxDepth.eval(at))), s.nSamples = int(std::lround(p.nSamples.eval(at)));
    return s;
  }
};

// A coat's microfacet distribution from its roughness pair: remapped (alpha = sqrt(roughness),
// pbrt-v4's remaproughness) unless `remap` is 0.
inline TrowbridgeReitz remappedDistribution(float u, float v, float remap) {
  if (remap != 0) u = TrowbridgeReitz::roughnessToAlpha(u), v = TrowbridgeReitz::roughnessToAlpha(v);
  return {u, v};
}

}  // namespace sph::render
