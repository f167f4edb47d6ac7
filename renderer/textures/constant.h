// pbrt-v4 "constant": the same value everywhere.
#pragma once
#include "renderer/textures/texture.h"

namespace sph::render::tex {

template <class T>
class ConstantTexture final : public Texture<T> {
 public:
  explicit ConstantTexture(T value) : value_(value) {}
  T eval(TexCoord) const override { return value_; }

 private:
  T value_;
};

}  // namespace sph::render::tex
