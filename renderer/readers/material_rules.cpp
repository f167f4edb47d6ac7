// The material rules shared by the scene readers.
#include "renderer/readers/material_rules.h"

#include <cmath>

#include "renderer/readers/text_input.h"

namespace sph::render::readers {

void checkMaterial(const Material& m, const FieldFail& fail) {
  auto range = [&](Field f, V3 v, float lo, float hi, const char* what) {
    for (int c = 0; c < 3; ++c)
      if (!std::isfinite(v[c]) || v[c] < lo || v[c] > hi)
        fail(f, std::string(what) + " component " + fmtNum(v[c]) + " is out of range [" + fmtNum(lo) + ", " + fmtNum(hi) + "]");
  };
  range(Field::Diffuse, m.diffuse, 0, 1, "diffuse");
  range(Field::Translucent, m.translucent, 0, 1, "translucent");
  range(Field::Glossy, m.glossy, 0, 1, "glossy");
  range(Field::Mirror, m.mirror, 0, 1, "mirror");
  range(Field::Tint, m.tint, 0, 1, "tint");
  range(Field::Emission, m.emission, 0, kMaxEmitted, "emission");
  if (!isBlack(m.glossy) && !(m.alpha >= 1e-3f && m.alpha <= 1.0f))
    fail(Field::Roughness, "GGX roughness " + fmtNum(m.alpha) + " is out of range [0.001, 1]");
  if (m.dielectric && !(m.ior >= 0.25f && m.ior <= 4.0f))
    fail(Field::Ior, "index of refraction " + fmtNum(m.ior) + " is out of range [0.25, 4]");
  const V3 total = m.diffuse + m.translucent + m.glossy + m.mirror;
  if (maxComp(total) > 1.0f + 1e-6f)
    fail(Field::Whole, "reflects/transmits more than it receives (diffuse+translucent+glossy+mirror = " +
                           fmtNum(maxComp(total)) + " > 1 in a channel)");
}

}  // namespace sph::render::readers
