// pbrt-v4 "scale": tex times a float texture `scale`.
#pragma once
#include "renderer/textures/texture.h"

namespace sph::render::tex {

template <class T>
class ScaleTexture final : public Texture<T> {
 public:
  ScaleTexture(TexturePtr<T> tex, TexturePtr<float> scale) : tex_(std::move(tex)), scale_(std::move(scale)) {}
  T eval(TexCoord c) const override {
    const float s = scale_->eval(c);
    if (s == 0) return T(0.0f);  // pbrt-v4 skips the other texture then
    return tex_->eval(c) * s;
  }

 private:
  TexturePtr<T> tex_;
  TexturePtr<float> scale_;
};

}  // namespace sph::render::tex
