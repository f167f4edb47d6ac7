// BSDF lobes as types, and the Bsdf of a surface point built from its Material.
//
// Every lobe works in the local shading frame (z = shading normal on the side of wo, so wo.z > 0)
// and has
//   static constexpr uint32_t kFlag   its effect bit (the renderer compiles variants on these bits)
//   static constexpr bool kDelta      a Dirac lobe (no eval/pdf; sample() returns its weight)
//   static constexpr bool kAlone      used alone by a material (the smooth dielectric)
//   static bool present(const Material&), static float selectWeight(const Material&),
//   static uint32_t flags(const Material&)   whether the material has it, its weight in the lobe
//                                           choice, and the effect bits it sets
//   Lobe(const Material&, const BsdfContext&)
//   bool sample(V3 wo, LobeRandom&, LobeSample&)           a direction (false: no sample)
//   V3 eval(V3 wo, V3 wi)                                  f (non-delta lobes)
//   template <bool kPdf> V3 evalPdf(V3 wo, V3 wi, float pSelect, float& pdf, const LobeSample* own)
//       f, and pdf += pSelect * (density of sampling wi); `own` is the lobe's own sample when wi
//       came from it (its exact half vector or density are then used, not recomputed)
// A lobe is added by writing its type and adding it to `BsdfLobes` at the end of this file
// (docs/architecture.md shows an example); Material::finalize, the effect bits of the scene, the
// lobe choice, evaluation and the integrator's variants follow from that list.
#pragma once
#include <cmath>
#include <cstdint>
#include <tuple>

#include <bit>
#include <string>
#include <utility>

#include "samplers/method.h"
#include "samplers/pixel_sampler.h"
#include "renderer/vecmath.h"

namespace sph::render {

// Lobe bits: the low bits of the scene's effect set (scene.h adds the light and geometry bits).
inline constexpr uint32_t kDiffuseR = 1u << 0;   // Lambertian reflection
inline constexpr uint32_t kDiffuseT = 1u << 1;   // diffuse transmission (BTDF over the opposite hemisphere)
inline constexpr uint32_t kGlossyR = 1u << 2;    // GGX microfacet reflection
inline constexpr uint32_t kSpecularR = 1u << 3;  // perfect mirror
inline constexpr uint32_t kSpecularT = 1u << 4;  // smooth dielectric (Fresnel reflection + refraction)
inline constexpr uint32_t kLobeBits = (1u << 5) - 1;
constexpr size_t kMaxLobes = 8;

// A surface description as the scene gives it; finalize() derives which lobes it has.
struct Material {
  std::string name;
  V3 diffuse{0.f}, translucent{0.f}, glossy{0.f}, mirror{0.f}, tint{1.f}, emission{0.f};
  float alpha = 0;   // GGX roughness (alpha = roughness^2 is NOT applied: alpha is given directly)
  float ior = 1.5f;  // of the inside (the side the geometric normal points away from)
  bool dielectric = false;
  // Emission to both sides (JSON and OBJ emitters), or only to the side the geometric normal
  // points to (pbrt-v4 area lights without "twosided").
  bool twoSidedEmission = true;
  uint32_t lobes = 0;     // effect bits of its lobes
  uint32_t lobeSet = 0;   // bit i: lobe i of BsdfLobes is present
  float select[kMaxLobes] = {};  // probability of choosing lobe i (lobes that are used alone: 0)
  // Area pdf of NEE sampling a point of this emitter: pi avg(Le) / total light power (set by
  // Scene::build; the same for every emissive triangle and sphere of the material).
  float emitAreaPdf = 0;
  bool emissive() const { return !isBlack(emission); }
  void finalize();  // sets lobes, lobeSet and select from the colours (bsdf.cpp)
};

// Conversions between the renderer's float vectors and the sampler library's vectors.
inline V3 toV3(Vec3f v) { return {v.x, v.y, v.z}; }
inline Vec3 toVec3(V3 v) { return {v.x, v.y, v.z}; }

// What a lobe needs from outside the material: the side of the surface the viewer is on, the
// diffuse direction sampler (a registry Method; its directions come from the pixel's direction
// source through `draw`).
struct BsdfContext {
  const Method* method = nullptr;
  bool front = true;  // wo is on the side the geometric normal points to (outside)
};

// The random numbers of one scattering event: a lazy source, as the integrator's numbers are
// hashed on demand (Select chooses the lobe; the others belong to the lobes).
enum class LobeU { Select, GlossyU, GlossyV, Fresnel };

// The direction source of the diffuse lobes: the per-pixel sampler for (sample, depth).
// kKeep: keep the last direction drawn (for traces).
template <bool kKeep = false>
struct DiffuseDraw {
  PixelSampler* sampler;
  int sample, depth;
  DirectionSample last{};
  [[gnu::always_inline]] DirectionSample operator()(Domain d) {
    const DirectionSample s = sampler->direction(sample, depth, d);
    if constexpr (kKeep) last = s;
    return s;
  }
};

struct LobeSample {
  V3 wi{0.f};          // local frame
  V3 weight{0.f};      // f |cos| / pdf of the whole Bsdf (delta lobes: their weight)
  float pdf = 0;       // non-delta: density of the whole Bsdf at wi (the lobe's own before Bsdf::sample)
  V3 h{0.f};           // glossy: the half vector wi was made from
  bool haveH = false;
  bool delta = false;
  bool transmit = false;  // wi is meant to be on the other side of the surface
  float fresnel = -1;     // dielectric: the Fresnel reflectance that chose reflect/refract
  uint32_t flag = 0;      // the lobe that sampled wi
};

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
// Refraction through Rough Surfaces"): D, separable Smith G1, sampling of D(h) cos(theta_h).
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

inline float colourWeight(V3 c) { return (c.x + c.y + c.z) * (1.0f / 3.0f); }

// Lambertian reflection, f = R / pi on the upper hemisphere; directions from the sampler method
// over the hemisphere, density method.pdf().
struct Lambert {
  static constexpr const char* kName = "R.diffuse";  // in effect summaries
  static constexpr uint32_t kFlag = kDiffuseR;
  static constexpr bool kDelta = false, kAlone = false;
  static bool present(const Material& m) { return !m.dielectric && !isBlack(m.diffuse) && isBlack(m.translucent); }
  static float selectWeight(const Material& m) { return colourWeight(m.diffuse) + colourWeight(m.translucent); }
  static uint32_t flags(const Material&) { return kDiffuseR; }
  static constexpr Domain kDomain = Domain::Hemisphere;

  V3 r;
  const Method* method;
  Lambert(const Material& m, const BsdfContext& c) : r(m.diffuse), method(c.method) {}

  template <class Draw>
  [[gnu::always_inline]] bool sample(V3, Draw& draw, LobeSample& s) const {
    const DirectionSample d = draw(kDomain);
    s.wi = toV3(d.w), s.pdf = float(d.pdf), s.flag = kFlag;
    return true;
  }
  V3 eval(V3, V3 wi) const { return wi.z > 0 ? r * kInvPi : V3(0.0f); }
  template <bool kPdf>
  [[gnu::always_inline]] V3 evalPdf(V3 wo, V3 wi, float pSelect, float& pdf, const LobeSample* own) const {
    if constexpr (kPdf) pdf += pSelect * (own ? own->pdf : float(method->pdf(toVec3(wi), kDomain)));
    return eval(wo, wi);
  }
};

// Diffuse transmission with optional Lambertian reflection: f = R / pi above, T / pi below (the
// BTDF does not depend on which side is inside); directions from the sampler method over the
// whole sphere.
struct DiffuseTransmission {
  static constexpr const char* kName = "T.diffuse";  // in effect summaries
  static constexpr uint32_t kFlag = kDiffuseT;
  static constexpr bool kDelta = false, kAlone = false;
  static bool present(const Material& m) { return !m.dielectric && !isBlack(m.translucent); }
  static float selectWeight(const Material& m) { return colourWeight(m.diffuse) + colourWeight(m.translucent); }
  static uint32_t flags(const Material& m) { return kDiffuseT | (isBlack(m.diffuse) ? 0u : kDiffuseR); }
  static constexpr Domain kDomain = Domain::Sphere;

  V3 r, t;
  const Method* method;
  DiffuseTransmission(const Material& m, const BsdfContext& c) : r(m.diffuse), t(m.translucent), method(c.method) {}

  template <class Draw>
  [[gnu::always_inline]] bool sample(V3, Draw& draw, LobeSample& s) const {
    const DirectionSample d = draw(kDomain);
    s.wi = toV3(d.w), s.pdf = float(d.pdf), s.flag = kFlag;
    return true;
  }
  V3 eval(V3, V3 wi) const { return wi.z > 0 ? r * kInvPi : t * kInvPi; }
  template <bool kPdf>
  [[gnu::always_inline]] V3 evalPdf(V3 wo, V3 wi, float pSelect, float& pdf, const LobeSample* own) const {
    if constexpr (kPdf) pdf += pSelect * (own ? own->pdf : float(method->pdf(toVec3(wi), kDomain)));
    return eval(wo, wi);
  }
};

// GGX microfacet reflection without a Fresnel term: f = glossy D G1(wo) G1(wi) / (4 cos_o cos_i),
// alpha as given (no roughness^2 remapping); sampled by D(h) cos(theta_h) and reflection about h.
struct Ggx {
  static constexpr const char* kName = "R.glossy";  // in effect summaries
  static constexpr uint32_t kFlag = kGlossyR;
  static constexpr bool kDelta = false, kAlone = false;
  static bool present(const Material& m) { return !m.dielectric && !isBlack(m.glossy); }
  static float selectWeight(const Material& m) { return colourWeight(m.glossy); }
  static uint32_t flags(const Material&) { return kGlossyR; }

  V3 rho;
  float a2;
  Ggx(const Material& m, const BsdfContext&) : rho(m.glossy), a2(m.alpha * m.alpha) {}

  template <class U>
  bool sample(V3 wo, U& u, LobeSample& s) const {
    const float u1 = u(LobeU::GlossyU), u2 = u(LobeU::GlossyV);
    const float tan2 = a2 * u1 / (1.0f - u1);
    const float cosH = 1.0f / std::sqrt(1.0f + tan2), sinH = std::sqrt(std::max(0.0f, 1.0f - cosH * cosH));
    const float phi = 2 * kPi * u2;
    s.h = {sinH * std::cos(phi), sinH * std::sin(phi), cosH};
    s.haveH = true;
    s.wi = 2.0f * dot(wo, s.h) * s.h - wo;
    s.flag = kFlag;
    return true;
  }
  V3 eval(V3 wo, V3 wi) const {
    float unused = 0;
    return evalPdf<false>(wo, wi, 0, unused, nullptr);
  }
  // The sampled half vector is used when wi came from this lobe: normalize(wo + wi) cancels when
  // wi is close to -wo (back-scattering at grazing incidence) and gives pdfs up to 49% off there.
  template <bool kPdf>
  [[gnu::always_inline]] V3 evalPdf(V3 wo, V3 wi, float pSelect, float& pdf, const LobeSample* own) const {
    if (!(wi.z > 0 && wo.z > 0)) return V3(0.0f);
    const V3 h = own ? own->h : normalize(wo + wi);
    const float D = ggxD(h.z, a2);
    const float G = ggxG1(wo.z, a2) * ggxG1(wi.z, a2);
    if constexpr (kPdf) pdf += pSelect * D * h.z / (4.0f * std::fabs(dot(wo, h)));
    return rho * (D * G / (4.0f * wo.z * wi.z));
  }
};

// Perfect mirror, weight = mirror colour / (probability of choosing the lobe).
struct Mirror {
  static constexpr const char* kName = "R.specular";  // in effect summaries
  static constexpr uint32_t kFlag = kSpecularR;
  static constexpr bool kDelta = true, kAlone = false;
  static bool present(const Material& m) { return !m.dielectric && !isBlack(m.mirror); }
  static float selectWeight(const Material& m) { return colourWeight(m.mirror); }
  static uint32_t flags(const Material&) { return kSpecularR; }

  V3 rho;
  Mirror(const Material& m, const BsdfContext&) : rho(m.mirror) {}

  template <class U>
  bool sample(V3 wo, U&, LobeSample& s, float pSelect) const {
    s.wi = {-wo.x, -wo.y, wo.z};
    s.weight = rho * (1.0f / pSelect);
    s.delta = true, s.flag = kFlag;
    return true;
  }
};

// Smooth dielectric: reflection chosen with probability F (Fresnel), so the weight is 1 for
// reflection and tint (etaI/etaT)^2 for refraction (radiance scaling on crossing the interface).
struct SmoothDielectric {
  static constexpr const char* kName = "RT.specular";  // in effect summaries
  static constexpr uint32_t kFlag = kSpecularT;
  static constexpr bool kDelta = true, kAlone = true;
  static bool present(const Material& m) { return m.dielectric; }
  static float selectWeight(const Material&) { return 0; }
  static uint32_t flags(const Material&) { return kSpecularT; }

  V3 tint;
  float eta;  // etaI / etaT
  SmoothDielectric(const Material& m, const BsdfContext& c) : tint(m.tint), eta(c.front ? 1.0f / m.ior : m.ior) {}

  template <class U>
  bool sample(V3 wo, U& u, LobeSample& s, float = 1) const {
    float cosT;
    s.fresnel = fresnelDielectric(wo.z, eta, cosT);
    s.delta = true, s.flag = kFlag;
    if (u(LobeU::Fresnel) < s.fresnel) {
      s.wi = {-wo.x, -wo.y, wo.z};
      s.weight = V3(1.0f);
    } else {
      s.wi = {-eta * wo.x, -eta * wo.y, -cosT};
      s.weight = (eta * eta) * tint;
      s.transmit = true;
    }
    return true;
  }
};

template <class... L>
struct LobeList {
  static constexpr size_t kCount = sizeof...(L);
  static_assert(kCount <= kMaxLobes, "raise kMaxLobes in scene.h");
};

// The lobes, in the order of the lobe choice (u < p0 -> lobe 0, u < p0 + p1 -> lobe 1, ...).
using BsdfLobes = LobeList<Lambert, DiffuseTransmission, Ggx, Mirror, SmoothDielectric>;

// "R.diffuse+R.glossy": the names of the lobe bits set in `bits`, in list order ("" if none).
std::string lobeNames(uint32_t bits);

// The BSDF at a surface point. F: the effect bits the integrator variant is compiled for; lobes
// outside F are compiled out (the scene's materials have none of them).
template <uint32_t F, class Lobes = BsdfLobes>
class Bsdf;

template <uint32_t F, class... L>
class Bsdf<F, LobeList<L...>> {
  template <class X>
  static constexpr bool kCompiled = (F & X::kFlag) != 0;
  static constexpr uint32_t kNonDeltaBits = ((L::kDelta ? 0u : L::kFlag) | ...);

 public:
  Bsdf(const Material& m, const BsdfContext& c) : m_(m), c_(c) {}

  // Has a non-delta lobe: next-event estimation applies.
  bool hasNonDelta() const { return (m_.lobeSet & nonDeltaSet()) != 0; }
  // f of the non-delta lobes summed, and (kPdf) the density of sampling wi with this lobe choice.
  template <bool kPdf = true>
  [[gnu::always_inline]] V3 evalPdf(V3 wo, V3 wi, float& pdf, const LobeSample* own = nullptr) const {
    V3 f(0.0f);
    pdf = 0;
    forEach([&]<size_t I, class X>() __attribute__((always_inline)) {
      if constexpr (!X::kDelta) {
        if (has<I>()) f += X(m_, c_).template evalPdf<kPdf>(wo, wi, m_.select[I], pdf, own && own->flag == X::kFlag ? own : nullptr);
      }
    });
    return f;
  }

  // Chooses a lobe (a material with several: by their weights) and samples it. `draw` gives the
  // diffuse lobes' directions, `u` the other random numbers. On success the weight (f |cos| / pdf
  // for the non-delta lobes, evaluated over all of them) and pdf are set. False: absorbed.
  template <class Draw, class U>
  [[gnu::always_inline]] bool sample(V3 wo, Draw& draw, U& u, LobeSample& s) const {
    const uint32_t set = m_.lobeSet;
    if (set == 0) return false;
    int chosen = -1;
    if (set & (set - 1)) {  // several lobes: choose by weight; falls back to the last present one
      const float x = u(LobeU::Select);
      float c = 0;
      forEach([&]<size_t I, class X>() __attribute__((always_inline)) {
        if constexpr (!X::kAlone) {
          c += m_.select[I];
          if (chosen < 0 && has<I>() && x < c) chosen = int(I);
        }
      });
      if (chosen < 0) chosen = lastPresent();
    } else {
      chosen = std::countr_zero(set);
    }
    bool ok = false;
    forEach([&]<size_t I, class X>() __attribute__((always_inline)) {
      if (int(I) != chosen) return;
      const X lobe(m_, c_);
      if constexpr (X::kDelta) {
        ok = lobe.sample(wo, u, s, m_.select[I]);
      } else {
        if constexpr (requires { X::kDomain; }) ok = lobe.sample(wo, draw, s);
        else ok = lobe.sample(wo, u, s);
        if (ok) {
          float pdf;
          const V3 f = evalPdf(wo, s.wi, pdf, &s);
          s.pdf = pdf;
          ok = pdf > 0;
          s.weight = f * (std::fabs(s.wi.z) / pdf);
        }
      }
    });
    return ok;
  }

 private:
  const Material& m_;
  BsdfContext c_;

  template <size_t I>
  bool has() const {
    return (m_.lobeSet >> I) & 1u;
  }
  static constexpr uint32_t nonDeltaSet() {
    uint32_t s = 0;
    size_t i = 0;
    ((s |= (!L::kDelta && (F & L::kFlag) ? 1u << i : 0u), ++i), ...);
    return s;
  }
  int lastPresent() const {
    int last = -1;
    forEach([&]<size_t I, class X>() __attribute__((always_inline)) {
      if (has<I>()) last = int(I);
    });
    return last;
  }
  // Calls fn.template operator()<I, Lobe>() for every lobe compiled into F, in list order.
  template <class Fn>
  [[gnu::always_inline]] static void forEach(Fn&& fn) {
    [&]<size_t... I>(std::index_sequence<I...>) __attribute__((always_inline)) {
      (call<I, L>(fn), ...);
    }(std::index_sequence_for<L...>{});
  }
  template <size_t I, class X, class Fn>
  [[gnu::always_inline]] static void call(Fn& fn) {
    if constexpr (kCompiled<X>) fn.template operator()<I, X>();
  }
};

}  // namespace sph::render
