// pbrt-v4 "mix": (1 - amount) tex1 + amount tex2, amount a float texture.
#pragma once
#include "renderer/textures/texture.h"

namespace sph::render::tex {

template <class T>
class MixTexture final : public Texture<T> {
 public:
  MixTexture(TexturePtr<T> tex1, TexturePtr<T> tex2, TexturePtr<float> amount)
      : tex1_(std::move(tex1)), tex2_(std::move(tex2)), amount_(std::move(amount)) {}
  T eval(TexCoord c) const override {
    const float a = amount_->eval(c);
    // As pbrt-v4: a texture whose weight is 0 is not evaluated.
    const T t1 = a != 1 ? tex1_->eval(c) : T(0.0f);
    const T t2 = a != 0 ? tex2_->eval(c) : T(0.0f);
    return (1 - a) * t1 + a * t2;
  }

 private:
  TexturePtr<T> tex1_, tex2_;
  TexturePtr<float> amount_;
};

}  // namespace sph::render::tex
