// Textures: values of a surface parameter (a colour V3 or a scalar float) as functions of the
// hit's texture coordinates, the kinds of pbrt-v4's texture library (one file each): constant,
// checkerboard, scale, mix and imagemap. Evaluated at a point (no ray differentials: an
// image is filtered by its texels only, bilinearly or by the nearest texel).
//
// Coordinates follow pbrt-v4's "uv" mapping: (s, t) = (su u + du, sv v + dv) from the hit's (u, v)
// (OBJ vt for meshes), t = 0 at the image's bottom row.
#pragma once
#include <memory>

#include "renderer/vecmath.h"

namespace sph::render::tex {

struct TexCoord {
  float u = 0, v = 0;
};

// pbrt-v4's UVMapping: scale then offset of (u, v).
struct UvMapping {
  float su = 1, sv = 1, du = 0, dv = 0;
  TexCoord map(TexCoord c) const { return {su * c.u + du, sv * c.v + dv}; }
};

template <class T>
class Texture {
 public:
  virtual ~Texture() = default;
  virtual T eval(TexCoord c) const = 0;
};

using FloatTexture = Texture<float>;
using ColourTexture = Texture<V3>;
template <class T>
using TexturePtr = std::shared_ptr<const Texture<T>>;

}  // namespace sph::render::tex
