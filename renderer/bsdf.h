// The Material of a surface (each lobe's parameters, from the lobe list) and the Bsdf of a
// surface point built from it. The lobes themselves are in renderer/lobes/ (the concept in
// lobe.h, the list in lobes.h).
#pragma once
#include <algorithm>
#include <bit>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "renderer/lobes/lobe.h"
#include "renderer/lobes/lobes.h"
#include "renderer/textures/texture.h"
#include "renderer/vecmath.h"

namespace sph::render {

template <class List>
struct LobeParamTuple;
template <class... L>
struct LobeParamTuple<LobeList<L...>> {
  using type = std::tuple<typename L::Params...>;
};

// A surface description as the scene gives it: the parameters of every lobe of the list (at
// their table defaults unless set) and the lobes the scene asked for; finalize() derives which
// lobes it has and the probabilities of choosing them.
struct Material {
  std::string name;
  V3 emission{0.f};
  // Emission to both sides (JSON and OBJ emitters), or only to the side the geometric normal
  // points to (pbrt-v4 area lights without "twosided").
  bool twoSidedEmission = true;
  LobeParamTuple<BsdfLobes>::type params;
  uint32_t requested = 0;  // bit i: the scene gave a presence key of lobe i
  uint32_t textured = 0;   // bit i: a parameter of lobe i is bound to a texture
  std::vector<std::shared_ptr<const void>> textures;  // owners of the bound textures (Param::texture)
  uint32_t lobes = 0;      // effect bits of its lobes (with the bits of the lobes they replace)
  uint32_t lobeSet = 0;    // bit i: lobe i of BsdfLobes is present
  float select[kMaxLobes] = {};  // probability of choosing lobe i (a lobe used alone: 1)
  // Area pdf of NEE sampling a point of this emitter: pi avg(Le) / total light power (set by
  // Scene::build; the same for every emissive triangle and sphere of the material).
  float emitAreaPdf = 0;

  Material();  // every parameter at its table default (bsdf.cpp)
  bool emissive() const { return !isBlack(emission); }
  void finalize();  // sets lobes, lobeSet and select from `requested` and the parameters (bsdf.cpp)

  template <class L>
  typename L::Params& paramsOf() {
    return std::get<BsdfLobes::indexOf<L>()>(params);
  }
  template <class L>
  const typename L::Params& paramsOf() const {
    return std::get<BsdfLobes::indexOf<L>()>(params);
  }
  // Sets parameter `key` of every lobe that has it (a shared key is one value for all) and
  // requests the lobes it is a presence key of. False: no lobe has that key (or not that type).
  bool set(std::string_view key, V3 value);
  bool set(std::string_view key, float value);
  // Binds a texture to parameter `key` of every lobe that has it (as set() does a value); the
  // parameter's value becomes the texture's mean over [0, 1]^2 (textureMean). False: no lobe has
  // that key (or not that type).
  bool bind(std::string_view key, const tex::TexturePtr<V3>& texture);
  bool bind(std::string_view key, const tex::TexturePtr<float>& texture);
  bool hasTextures() const { return textured != 0; }
};

// The mean of a texture over the unit square of its (u, v), from 32 x 32 cell centres: the value
// that stands for a bound parameter where one value is needed (presence, lobe choice).
template <class T>
T textureMean(const tex::Texture<T>& t) {
  constexpr int n = 32;
  T sum(0.0f);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) sum += t.eval({(float(i) + 0.5f) / n, (float(j) + 0.5f) / n});
  return sum * (1.0f / (n * n));
}

// The effect bit of textured materials (its place among the effect bits is in scene.h); the Bsdf
// evaluates textures only in the variants compiled with it.
inline constexpr uint32_t kTextures = 1u << (BsdfLobes::kCount + 7);

// A lobe of the list at run time (for readers, messages, traces and docs).
struct LobeInfo {
  const char* name;         // "R.glossy"
  const char* traceName;    // "glossy"
  const char* description;  // "a glossy lobe"
  bool delta, alone, directionSource, conservesEnergy;
  Domain domain;
  uint32_t bit;
  uint32_t replaces;  // bit of the lobe it replaces (0: none)
  std::span<const int> mtlIllum;
};
std::span<const LobeInfo> lobeInfos();

// One parameter of one lobe at run time.
struct ParamInfo {
  const char* key;
  const char* what;
  bool colour;
  float lo, hi, def;
  ParamRole role;
  bool energy, perMaterial;
  const char* mtlKey;
  float (*fromMtl)(float);
  const char* doc;
  size_t lobe;  // index in BsdfLobes
};

namespace detail {
template <class M, class Fn, class... L>
void forEachParam(M& m, Fn& fn, LobeList<L...>) {
  [&]<size_t... I>(std::index_sequence<I...>) {
    (
        [&] {
          using X = std::tuple_element_t<I, std::tuple<L...>>;
          auto& p = std::get<I>(m.params);
          for (const auto& s : X::kParams) {
            const ParamInfo info{s.key, s.what, s.colour != nullptr, s.lo, s.hi, s.def, s.role, s.energy,
                                 s.perMaterial, s.mtlKey, s.fromMtl, s.doc, I};
            fn(info, s.colour ? &(p.*s.colour) : nullptr, s.scalar ? &(p.*s.scalar) : nullptr);
          }
        }(),
        ...);
  }(std::index_sequence_for<L...>{});
}
}  // namespace detail

// Calls fn(const ParamInfo&, Param<V3>* colour, Param<float>* scalar) (const pointers for a const
// Material; the other one null) for every parameter of every lobe, in list and table order.
template <class M, class Fn>
void forEachParam(M& m, Fn&& fn) {
  detail::forEachParam(m, fn, BsdfLobes{});
}

// "R.diffuse+R.glossy": the names of the lobe bits set in `bits`, in list order ("" if none).
std::string lobeNames(uint32_t bits);
// The trace name of the lobe whose bit is `flag` ("glossy").
const char* lobeTraceName(uint32_t flag);

// The BSDF at a surface point. F: the effect bits the integrator variant is compiled for; lobes
// outside F are compiled out (the scene's materials have none of them).
// A lobe that sets its own sample weight (a stochastic BSDF, whose pdf is not the density of its
// samples): optional `static constexpr bool kOwnWeight = true`, for a lobe used alone.
template <class L>
inline constexpr bool kOwnWeight = [] {
  if constexpr (requires { L::kOwnWeight; }) return L::kOwnWeight;
  else return false;
}();

template <uint32_t F, class Lobes = BsdfLobes>
class Bsdf;

template <uint32_t F, class... L>
class Bsdf<F, LobeList<L...>> {
  static constexpr bool kTex = (F & kTextures) != 0;
  using ParamTuple = std::tuple<typename L::Params...>;
  struct NoParams {};

 public:
  Bsdf(const Material& m, const BsdfContext& c) : m_(m), c_(c) {
    if constexpr (kTex)
      if (m.textured) resolve();
  }
  Bsdf(const Bsdf&) = delete;
  Bsdf& operator=(const Bsdf&) = delete;

  // Has a non-delta lobe: next-event estimation applies.
  bool hasNonDelta() const { return (m_.lobeSet & nonDeltaSet()) != 0; }
  // f of the non-delta lobes summed, and (kPdf) the density of sampling wi with this lobe choice.
  template <bool kPdf = true>
  [[gnu::always_inline]] V3 evalPdf(V3 wo, V3 wi, float& pdf, const LobeSample* own = nullptr) const {
    V3 f(0.0f);
    pdf = 0;
    forEach([&]<size_t I, class X>() __attribute__((always_inline)) {
      if constexpr (!X::kDelta) {
        if (has<I>())
          f += lobe<I, X>().template evalPdf<kPdf>(wo, wi, m_.select[I], pdf, own && own->flag == (1u << I) ? own : nullptr);
      }
    });
    return f;
  }

  // Chooses a lobe (a material with several: by their weights) and samples it. `dirs` gives the
  // diffuse lobes' directions, `u` the other random numbers. On success the weight (f |cos| / pdf
  // for the non-delta lobes, evaluated over all of them) and pdf are set. False: absorbed.
  template <class Dirs, class U>
  [[gnu::always_inline]] bool sample(V3 wo, Dirs& dirs, U& u, LobeSample& s) const {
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
    LobeDraw<Dirs, U> draw{dirs, u};
    bool ok = false;
    forEach([&]<size_t I, class X>() __attribute__((always_inline)) {
      if (int(I) != chosen) return;
      ok = lobe<I, X>().sample(wo, draw, s);
      s.flag = 1u << I;
      if constexpr (X::kDelta) {
        if constexpr (!X::kAlone) s.weight = s.weight * (1.0f / m_.select[I]);
      } else if constexpr (kOwnWeight<X>) {
        // A stochastic lobe used alone (the layered ones) sets its weight, delta and MIS density.
      } else {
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
  // Textured variants: the parameters of the textured lobes with every bound parameter replaced
  // by its texture's value at the hit, clamped to the parameter's range (pbrt-v4 clamps a
  // reflectance texture to [0, 1] too); evaluated once per hit, however often a lobe is built.
  [[no_unique_address]] std::conditional_t<kTex, ParamTuple, NoParams> resolved_;

  void resolve() {
    forEach([&]<size_t I, class X>() {
      if (!((m_.textured >> I) & 1u)) return;
      auto& p = std::get<I>(resolved_) = std::get<I>(m_.params);
      for (const auto& spec : X::kParams) {
        if (spec.colour && (p.*spec.colour).texture) {
          auto& q = p.*spec.colour;
          q = {vmin(vmax(q.evalTexture(c_.at), V3(spec.lo)), V3(spec.hi)), nullptr};
        }
        if (spec.scalar && (p.*spec.scalar).texture) {
          auto& q = p.*spec.scalar;
          q = {std::clamp(q.evalTexture(c_.at), spec.lo, spec.hi), nullptr};
        }
      }
    });
  }
  template <size_t I, class X>
  [[gnu::always_inline]] X lobe() const {
    if constexpr (kTex)
      if ((m_.textured >> I) & 1u) return X(std::get<I>(resolved_), c_);
    return X(std::get<I>(m_.params), c_);
  }
  template <size_t I>
  bool has() const {
    return (m_.lobeSet >> I) & 1u;
  }
  static constexpr uint32_t nonDeltaSet() {
    uint32_t s = 0;
    size_t i = 0;
    ((s |= (!L::kDelta && ((F >> i) & 1u) ? 1u << i : 0u), ++i), ...);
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
    if constexpr (((F >> I) & 1u) != 0) fn.template operator()<I, X>();
  }
};

}  // namespace sph::render
