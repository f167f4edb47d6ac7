// The Lobe concept: what one BSDF lobe offers the renderer, checked by the compiler for every
// entry of the lobe list (renderer/lobes/lobes.h). A lobe works in the local shading frame
// (z = shading normal on the side of wo, so wo.z > 0) and is built at a hit point from its
// parameters evaluated there.
//
// A lobe L has
//   struct Params                   its parameters, each a Param<V3> or Param<float>
//   static constexpr ParamSpec<Params> kParams[]
//                                   their table: scene key, range, default, MTL key, role
//   kName, kTraceName, kDescription effect summaries ("R.glossy"), --debug-pixel ("glossy"),
//                                   messages ("a glossy lobe")
//   kDelta                          a Dirac lobe: no density; sample() gives its weight
//   kAlone                          a material with it has no other lobe (the smooth dielectric)
//   kDomain                         where wi may lie: Hemisphere (reflection) or Sphere (both sides)
//   kDirectionSource                its directions come from the pixel's direction source (the
//                                   paper's sampler methods), not from hashed numbers
//   kConservesEnergy                a white lobe's albedo, its mean sample weight seen from outside,
//                                   is 1 (tested); false for lossy lobes and for radiance scaling
//   kMtlIllum[]                     the MTL illumination models that mean this lobe
//   L(const Params&, const BsdfContext&)
//   bool sample(V3 wo, Draw& draw, LobeSample& s) const
//       a direction (false: none); draw.direction(domain) is the direction source,
//       draw(LobeU::...) a hashed number; delta lobes set s.weight (f |cos| / pdf of the lobe)
//   template <bool kPdf> V3 evalPdf(V3 wo, V3 wi, float pSelect, float& pdf, const LobeSample* own) const
//       non-delta lobes: f, and (kPdf) pdf += pSelect * (density of sampling wi); `own` is the
//       lobe's own sample when wi came from it (its exact half vector or density are then used)
// and optionally
//   static bool present(const Params&)  whether requested parameters make a lobe (e.g. non-black)
//   static float selectWeight(const Params&)  its weight in the lobe choice (default 1)
//   static void prepare(Params&)    derives data from the parameters when a material that requests
//                                   the lobe is finalized, before present() and selectWeight() (the
//                                   rough plastic's interface tables)
//   using Replaces = OtherLobe;     when present, OtherLobe is not (its effect bit is reported)
//
// The lobe's effect bit is its position in the list; the Bsdf sets LobeSample::flag.
#pragma once
#include <cmath>
#include <concepts>
#include <cstdint>
#include <span>

#include "samplers/method.h"
#include "samplers/pixel_sampler.h"
#include "renderer/textures/texture.h"
#include "renderer/vecmath.h"

namespace sph::render {

// Conversions between the renderer's float vectors and the sampler library's vectors.
inline V3 toV3(Vec3f v) { return {v.x, v.y, v.z}; }
inline Vec3 toVec3(V3 v) { return {v.x, v.y, v.z}; }

inline float colourWeight(V3 c) { return (c.x + c.y + c.z) * (1.0f / 3.0f); }

// What a lobe parameter may depend on at the hit: the hit's texture coordinates (a mesh's
// interpolated vertex uv, pbrt-v4's default triangle or sphere parameterisation otherwise; see
// RayQuery) and the side of the viewer.
struct ShadingContext {
  tex::TexCoord uv{};
  bool front = true;
};

// A lobe parameter: a constant, or a texture bound to it (then `value` is the texture's mean over
// [0, 1]^2, which decides the lobe's presence and its weight in the lobe choice).
// evalTexture() is the parameter at the hit. A lobe reads its parameters with eval(), the value:
// the Bsdf of an integrator variant compiled with textures (kTextures) first replaces each bound
// parameter by its evalTexture() (Bsdf::resolve), so the variants without textures never look at
// a texture pointer.
template <class T>
struct Param {
  T value{};
  const tex::Texture<T>* texture = nullptr;  // owned by the Material (Material::textures)
  [[gnu::always_inline]] T eval(const ShadingContext&) const { return value; }
  T evalTexture(const ShadingContext& c) const { return texture ? texture->eval(c.uv) : value; }
};

// Presence: giving it (and, for colours, non-black: see the lobe's present()) requests the lobe.
// Required: must be given when the lobe is requested. Optional: has a default; applies only when
// the lobe is requested (a value given without the lobe is an error).
enum class ParamRole : uint8_t { Presence, Required, Optional };

// One row of a lobe's parameter table. Exactly one of `colour`, `scalar` is set.
template <class P>
struct ParamSpec {
  const char* key;   // in scene files ("glossy"); several lobes may share a key (one value for all)
  const char* what;  // in messages and docs ("GGX roughness")
  Param<V3> P::*colour = nullptr;
  Param<float> P::*scalar = nullptr;
  float lo = 0, hi = 1, def = 0;  // range of each component, default (grey for colours)
  ParamRole role = ParamRole::Optional;
  bool energy = false;              // part of the material's reflected + transmitted sum (<= 1)
  bool perMaterial = false;         // one value per material: a texture is refused (prepare() uses it)
  const char* mtlKey = nullptr;     // the MTL statement it comes from, if any
  float (*fromMtl)(float) = nullptr;  // MTL value -> parameter (scalars; null: as is)
  const char* doc = "";
};

// What a lobe needs from outside its parameters: the diffuse direction sampler (a registry
// Method; its directions come from the pixel's direction source through the draw object), the
// side of the surface the viewer is on and the shading context of the hit.
struct BsdfContext {
  const Method* method = nullptr;
  bool front = true;  // wo is on the side the geometric normal points to (outside)
  ShadingContext at{};
};

// The hashed numbers of one scattering event: a lazy source, as the integrator's numbers are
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

// The draw object a lobe samples with: the direction source and the hashed numbers together.
template <class Dirs, class U>
struct LobeDraw {
  Dirs& dirs;
  U& u;
  [[gnu::always_inline]] DirectionSample direction(Domain d) { return dirs(d); }
  [[gnu::always_inline]] float operator()(LobeU k) { return u(k); }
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
  uint32_t flag = 0;      // the effect bit of the lobe that sampled wi (set by the Bsdf)
};

// The lobes whose directions the sphere method draws (the diffuse bases): the method's point and
// its pdf are the sample, and a direction that another lobe sampled gets the method's exact pdf.
template <Domain D, class Draw>
[[gnu::always_inline]] inline bool drawByMethod(Draw& draw, LobeSample& s) {
  const DirectionSample d = draw.direction(D);
  s.wi = toV3(d.w), s.pdf = float(d.pdf);
  return true;
}
template <Domain D>
[[gnu::always_inline]] inline float methodPdf(const Method* method, V3 wi, const LobeSample* own) {
  return own ? own->pdf : float(method->pdf(toVec3(wi), D));
}

// The interface the concept checks sample() against: any draw object offers these two.
struct LobeDrawArchetype {
  DirectionSample direction(Domain);
  float operator()(LobeU);
};

template <class L>
concept Lobe = requires(const L& lobe, const typename L::Params& p, const BsdfContext& c, V3 w,
                        LobeDrawArchetype& draw, LobeSample& s, float& pdf, const LobeSample* own) {
  { L::kName } -> std::convertible_to<const char*>;
  { L::kTraceName } -> std::convertible_to<const char*>;
  { L::kDescription } -> std::convertible_to<const char*>;
  { L::kDelta } -> std::convertible_to<bool>;
  { L::kAlone } -> std::convertible_to<bool>;
  { L::kDomain } -> std::convertible_to<Domain>;
  { L::kDirectionSource } -> std::convertible_to<bool>;
  { L::kConservesEnergy } -> std::convertible_to<bool>;
  { std::span(L::kParams) } -> std::convertible_to<std::span<const ParamSpec<typename L::Params>>>;
  { std::span(L::kMtlIllum) } -> std::convertible_to<std::span<const int>>;
  L(p, c);
  { lobe.sample(w, draw, s) } -> std::same_as<bool>;
  requires L::kDelta || requires {
    { lobe.template evalPdf<true>(w, w, 1.0f, pdf, own) } -> std::same_as<V3>;
    { lobe.template evalPdf<false>(w, w, 1.0f, pdf, own) } -> std::same_as<V3>;
  };
};

// The optional members, with their defaults.
template <class L>
bool lobePresent(const typename L::Params& p) {
  if constexpr (requires { L::present(p); }) return L::present(p);
  else return true;
}
template <class L>
void lobePrepare(typename L::Params& p) {
  if constexpr (requires { L::prepare(p); }) L::prepare(p);
}
template <class L>
float lobeSelectWeight(const typename L::Params& p) {
  if constexpr (requires { L::selectWeight(p); }) return L::selectWeight(p);
  else return 1.0f;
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

}  // namespace sph::render
