// One set of rules for every material, whatever file it came from (JSON, MTL, and the readers to
// come): checked on the float values the renderer uses.
#pragma once
#include <functional>
#include <string>

#include "renderer/bsdf.h"

namespace sph::render::readers {

// Largest radiance, emission or intensity component accepted. The renderer works in float
// (FLT_MAX ~ 3.4e38) and multiplies an emitted value by throughput, geometry terms and inverse
// pdfs, and sums components for light selection; at 1e12 those products keep more than 20 orders
// of magnitude of headroom for scenes within the supported scale (coordinates up to 1e5). Larger
// values overflowed to inf and rendered black.
inline constexpr float kMaxEmitted = 1e12f;

// The material field a rule is about; fail(field, message) reports at the field's source (a JSON
// key or an MTL line). Whole: the material as a whole (its lobes' sum).
enum class Field { Diffuse, Translucent, Glossy, Roughness, Mirror, Ior, Tint, Emission, Whole };
using FieldFail = std::function<void(Field, const std::string&)>;

void checkMaterial(const Material& m, const FieldFail& fail);

}  // namespace sph::render::readers
