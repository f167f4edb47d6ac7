// Material -> lobes: parameter defaults, which lobes a material has and the probabilities of
// choosing them; the lobe list at run time.
#include "renderer/bsdf.h"

#include <array>

namespace sph::render {

namespace {

template <class L>
constexpr uint32_t replacedBit() {
  if constexpr (requires { typename L::Replaces; }) return kLobeBit<typename L::Replaces>;
  else return 0;
}

template <class... L>
constexpr auto makeInfos(LobeList<L...>) {
  return std::array<LobeInfo, sizeof...(L)>{LobeInfo{L::kName, L::kTraceName, L::kDescription, L::kDelta, L::kAlone,
                                                     L::kDirectionSource, L::kConservesEnergy, L::kDomain,
                                                     kLobeBit<L>, replacedBit<L>(), std::span<const int>(L::kMtlIllum)}...};
}
const auto kInfos = makeInfos(BsdfLobes{});

// The derived data of the requested lobes (prepare), then presence of each lobe: requested and made a lobe by its parameters; a lobe used alone excludes
// the others (the readers refuse such combinations); a lobe that replaces another removes it.
template <class... L>
void finalizeImpl(Material& m, LobeList<L...>) {
  m.lobes = 0, m.lobeSet = 0;
  for (float& p : m.select) p = 0;
  [&]<size_t... I>(std::index_sequence<I...>) {
    ((((m.requested >> I) & 1u) ? lobePrepare<L>(std::get<I>(m.params)) : void()), ...);
  }(std::index_sequence_for<L...>{});
  uint32_t wanted = 0;
  [&]<size_t... I>(std::index_sequence<I...>) {
    ((wanted |= ((m.requested >> I) & 1u) && lobePresent<L>(std::get<I>(m.params)) ? 1u << I : 0u), ...);
  }(std::index_sequence_for<L...>{});
  uint32_t alone = 0, replaced = 0;
  ((replaced |= (wanted & kLobeBit<L>) ? replacedBit<L>() : 0u), ...);
  ((alone |= (wanted & ~replaced & kLobeBit<L>) && L::kAlone ? kLobeBit<L> : 0u), ...);
  m.lobeSet = alone ? alone : wanted & ~replaced;
  // The bit of a replaced lobe is reported: the replacing lobe includes its effect.
  m.lobes = m.lobeSet | (alone ? 0u : wanted & replaced);
  float w[sizeof...(L)] = {};
  float total = 0;
  [&]<size_t... I>(std::index_sequence<I...>) {
    (([&] {
       if ((m.lobeSet >> I) & 1u) {
         w[I] = L::kAlone ? 0.0f : lobeSelectWeight<L>(std::get<I>(m.params));
         total += w[I];
       }
     }()),
     ...);
  }(std::index_sequence_for<L...>{});
  // A lobe that is used alone leaves nothing to choose: it is chosen with probability 1 (a
  // non-delta one scales its density by it).
  if (alone) {
    for (size_t k = 0; k < sizeof...(L); ++k) m.select[k] = (alone >> k) & 1u ? 1.0f : 0.0f;
    return;
  }
  if (!(total > 0)) return;
  for (size_t k = 0; k < sizeof...(L); ++k) m.select[k] = w[k] / total;
}

template <class T>
bool setParam(Material& m, std::string_view key, T value) {
  bool found = false;
  forEachParam(m, [&](const ParamInfo& info, Param<V3>* colour, Param<float>* scalar) {
    if (key != info.key) return;
    if constexpr (std::is_same_v<T, V3>) {
      if (!colour) return;
      colour->value = value, colour->texture = nullptr;
    } else {
      if (!scalar) return;
      scalar->value = value, scalar->texture = nullptr;
    }
    found = true;
    if (info.role == ParamRole::Presence) m.requested |= 1u << info.lobe;
  });
  return found;
}

template <class T>
bool bindParam(Material& m, std::string_view key, const tex::TexturePtr<T>& texture) {
  if (!texture) return false;
  const T mean = textureMean(*texture);
  bool found = false;
  forEachParam(m, [&](const ParamInfo& info, Param<V3>* colour, Param<float>* scalar) {
    if (key != info.key) return;
    Param<T>* p = nullptr;
    if constexpr (std::is_same_v<T, V3>) p = colour;
    else p = scalar;
    if (!p) return;
    p->value = mean, p->texture = texture.get();
    found = true;
    m.textured |= 1u << info.lobe;
    if (info.role == ParamRole::Presence) m.requested |= 1u << info.lobe;
  });
  if (found) m.textures.push_back(texture);
  return found;
}

}  // namespace

Material::Material() {
  forEachParam(*this, [](const ParamInfo& info, Param<V3>* colour, Param<float>* scalar) {
    if (colour) colour->value = V3(info.def);
    if (scalar) scalar->value = info.def;
  });
}

bool Material::set(std::string_view key, V3 value) { return setParam(*this, key, value); }
bool Material::set(std::string_view key, float value) { return setParam(*this, key, value); }
bool Material::bind(std::string_view key, const tex::TexturePtr<V3>& t) { return bindParam(*this, key, t); }
bool Material::bind(std::string_view key, const tex::TexturePtr<float>& t) { return bindParam(*this, key, t); }

void Material::finalize() { finalizeImpl(*this, BsdfLobes{}); }

std::span<const LobeInfo> lobeInfos() { return kInfos; }

std::string lobeNames(uint32_t bits) {
  std::string out;
  for (const LobeInfo& l : kInfos)
    if (bits & l.bit) out.append(out.empty() ? "" : "+").append(l.name);
  return out;
}

const char* lobeTraceName(uint32_t flag) {
  for (const LobeInfo& l : kInfos)
    if (flag == l.bit) return l.traceName;
  return "none";
}

}  // namespace sph::render
