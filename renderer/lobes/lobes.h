// The lobe list. A lobe is its file in this folder plus its entry here: the material's
// parameters, the scene readers (keys, ranges, MTL mapping), the material rules, the effect bits,
// the lobe choice, evaluation, the effect summary, the trace, the compiled variants and the lobe
// tests (tests/verification) follow from the list.
#pragma once
#include <cstddef>
#include <cstdint>

#include "renderer/lobes/coated_conductor.h"
#include "renderer/lobes/coated_diffuse.h"
#include "renderer/lobes/conductor.h"
#include "renderer/lobes/diffuse_transmission.h"
#include "renderer/lobes/ggx.h"
#include "renderer/lobes/lambert.h"
#include "renderer/lobes/lobe.h"
#include "renderer/lobes/mirror.h"
#include "renderer/lobes/plastic.h"
#include "renderer/lobes/rough_dielectric.h"
#include "renderer/lobes/rough_plastic.h"
#include "renderer/lobes/smooth_dielectric.h"
#include "renderer/lobes/thin_dielectric.h"

namespace sph::render {

inline constexpr size_t kMaxLobes = 20;

template <Lobe... L>
struct LobeList {
  static constexpr size_t kCount = sizeof...(L);
  static_assert(kCount <= kMaxLobes, "raise kMaxLobes in renderer/lobes/lobes.h");
  // Index of X in the list (kCount if absent).
  template <class X>
  static constexpr size_t indexOf() {
    size_t i = 0, found = kCount;
    ((std::is_same_v<X, L> && found == kCount ? (void)(found = i) : (void)0, ++i), ...);
    return found;
  }
  // Effect bits of the lobes for which Pred<L>::value holds.
  template <template <class> class Pred>
  static constexpr uint32_t bitsWhere() {
    uint32_t b = 0;
    size_t i = 0;
    ((b |= Pred<L>::value ? 1u << i : 0u, ++i), ...);
    return b;
  }
};

// The lobes, in the order of the lobe choice (u < p0 -> lobe 0, u < p0 + p1 -> lobe 1, ...).
using BsdfLobes = LobeList<Lambert, DiffuseTransmission, Ggx, Mirror, SmoothDielectric, Conductor, RoughConductor,
                           RoughDielectric, CoatedDiffuse, CoatedConductor, PlasticSpecular, PlasticDiffuse, ThinDielectric,
                           RoughConductorBeckmann, RoughDielectricBeckmann, RoughPlasticSpecular, RoughPlasticDiffuse>;

// A lobe's effect bit: its position in the list (the low bits of the scene's effect set; scene.h
// puts the light and geometry bits above them).
template <class L>
inline constexpr uint32_t kLobeBit = [] {
  constexpr size_t i = BsdfLobes::indexOf<L>();
  static_assert(i < BsdfLobes::kCount, "not in BsdfLobes");
  return 1u << i;
}();
inline constexpr uint32_t kLobeBits = (1u << BsdfLobes::kCount) - 1;

// Names of the bits the renderer's variants and tests refer to.
inline constexpr uint32_t kDiffuseR = kLobeBit<Lambert>;
inline constexpr uint32_t kDiffuseT = kLobeBit<DiffuseTransmission>;
inline constexpr uint32_t kGlossyR = kLobeBit<Ggx>;
inline constexpr uint32_t kSpecularR = kLobeBit<Mirror>;
inline constexpr uint32_t kSpecularT = kLobeBit<SmoothDielectric>;

namespace lobe_traits {
template <class L>
struct Transmits : std::bool_constant<L::kDomain == Domain::Sphere> {};
template <class L>
struct TransmitsDensity : std::bool_constant<L::kDomain == Domain::Sphere && !L::kDelta> {};
template <class L>
struct DrawsSphere : std::bool_constant<L::kDomain == Domain::Sphere && L::kDirectionSource> {};
template <class L>
struct DrawsDirections : std::bool_constant<L::kDirectionSource> {};
}  // namespace lobe_traits

// Lobes that send light to the other side of the surface (the effect summary's "btdf").
inline constexpr uint32_t kTransmissionBits = BsdfLobes::bitsWhere<lobe_traits::Transmits>();
// Non-delta transmission: next-event estimation may reach lights behind the surface.
inline constexpr uint32_t kNonDeltaTransmissionBits = BsdfLobes::bitsWhere<lobe_traits::TransmitsDensity>();
// Lobes whose directions come from the direction source over the whole sphere (the direction
// source then deals sphere sets too).
inline constexpr uint32_t kSphereDirectionBits = BsdfLobes::bitsWhere<lobe_traits::DrawsSphere>();
// Lobes whose directions come from the direction source (the trace shows its point).
inline constexpr uint32_t kDirectionSourceBits = BsdfLobes::bitsWhere<lobe_traits::DrawsDirections>();

}  // namespace sph::render
