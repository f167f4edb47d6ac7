// One set of rules for every material, whatever file it came from (JSON, MTL, and the readers to
// come): checked on the float values the renderer uses, with the ranges of the lobes' parameter
// tables (renderer/lobes/).
#pragma once
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "renderer/bsdf.h"

namespace sph::render::readers {

// Largest radiance, emission or intensity component accepted. The renderer works in float
// (FLT_MAX ~ 3.4e38) and multiplies an emitted value by throughput, geometry terms and inverse
// pdfs, and sums components for light selection; at 1e12 those products keep more than 20 orders
// of magnitude of headroom for scenes within the supported scale (coordinates up to 1e5). Larger
// values overflowed to inf and rendered black.
inline constexpr float kMaxEmitted = 1e12f;

// fail(key, message) reports at the source of the value of scene key `key` (a parameter key of
// the lobe tables, "emission", or "" for the material as a whole).
using FieldFail = std::function<void(std::string_view key, const std::string&)>;

// Every colour in range; the scalars of the lobes the material has in range; emission bounded;
// the lobes' reflected + transmitted colours sum to at most 1 per channel.
void checkMaterial(const Material& m, const FieldFail& fail);

// "diffuse+translucent+glossy+mirror": the keys of the parameters in that sum.
std::string energyKeys();

// For readers whose files name the lobe tables' keys (the JSON scene), after Material::set of
// every given key: a lobe used alone is not combined with others, the required parameters of
// each requested lobe are given, and an optional parameter is given only with its lobe.
// given(key): whether the file gave that key.
void checkRequests(const Material& m, const std::function<bool(std::string_view)>& given, const FieldFail& fail);

// The parameter keys of the lobe tables, each once, in list order (a shared key: its first lobe).
struct ParamKey {
  const char* key;
  const char* what;
  bool colour;
  float lo, hi;
};
const std::vector<ParamKey>& paramKeys();

// The material parameters of every lobe as a Markdown table (docs/renderer.md holds it; a test
// compares the two, so the docs follow the lobe list).
std::string parameterTable();

}  // namespace sph::render::readers
