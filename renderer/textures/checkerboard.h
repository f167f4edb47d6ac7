// pbrt-v4 "checkerboard" (2-D): tex1 where floor(s) + floor(t) is even, tex2 where it is odd,
// evaluated at the point (pbrt-v4 box-filters the edges over the ray footprint; the renderer
// carries no differentials, so its edges are sampled by the pixel's samples instead).
#pragma once
#include <cmath>

#include "renderer/textures/texture.h"

namespace sph::render::tex {

template <class T>
class CheckerboardTexture final : public Texture<T> {
 public:
  CheckerboardTexture(UvMapping mapping, TexturePtr<T> tex1, TexturePtr<T> tex2)
      : mapping_(mapping), tex1_(std::move(tex1)), tex2_(std::move(tex2)) {}
  T eval(TexCoord c) const override {
    const TexCoord st = mapping_.map(c);
    const double cells = std::floor(double(st.u)) + std::floor(double(st.v));  // double: exact for large |s|, |t|
    return std::fmod(std::fabs(cells), 2.0) == 0 ? tex1_->eval(c) : tex2_->eval(c);
  }

 private:
  UvMapping mapping_;
  TexturePtr<T> tex1_, tex2_;
};

}  // namespace sph::render::tex
