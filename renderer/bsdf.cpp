// Material -> lobes: which lobes a material has and the probabilities of choosing them.
#include "renderer/bsdf.h"

namespace sph::render {

namespace {

template <class... L>
void finalizeImpl(Material& m, LobeList<L...>) {
  m.lobes = 0, m.lobeSet = 0;
  for (float& p : m.select) p = 0;
  float w[sizeof...(L)] = {};
  float total = 0;
  size_t i = 0;
  bool alone = false;
  (([&] {
     if (L::present(m)) {
       if (L::kAlone) alone = true;
       m.lobes |= L::flags(m);
       m.lobeSet |= 1u << i;
       w[i] = L::kAlone ? 0.0f : L::selectWeight(m);
       total += w[i];
     }
     ++i;
   }()),
   ...);
  // A lobe that is used alone (validated by the loader) leaves nothing to choose.
  if (alone || !(total > 0)) return;
  for (size_t k = 0; k < sizeof...(L); ++k) m.select[k] = w[k] / total;
}

template <class... L>
std::string namesImpl(uint32_t bits, LobeList<L...>) {
  std::string out;
  ((bits & L::kFlag ? (void)(out.append(out.empty() ? "" : "+").append(L::kName)) : void()), ...);
  return out;
}

}  // namespace

void Material::finalize() { finalizeImpl(*this, BsdfLobes{}); }

std::string lobeNames(uint32_t bits) { return namesImpl(bits, BsdfLobes{}); }

}  // namespace sph::render
