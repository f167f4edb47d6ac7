// pbrt-v4 "imagemap": an image (EXR linear, or PNG decoded from sRGB unless `encoding` is linear)
// looked up at (s, t) = mapping(u, v), t = 0 the image's bottom row (pbrt-v4 flips t), filtered
// bilinearly between the four nearest texel centres (pbrt-v4's Image::Bilerp) or by the nearest
// texel ("point"), with `wrap` repeat, clamp or black outside [0, 1]^2; then times `scale`, and
// with `invert` 1 - value, clamped at 0 (pbrt-v4's order). A float texture is the mean of the
// three channels.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>

#include "image/image.h"
#include "renderer/textures/texture.h"

namespace sph::render::tex {

enum class WrapMode { Repeat, Clamp, Black };
enum class ImageFilter { Point, Bilinear };
enum class ImageEncoding { Srgb, Linear };  // of 8-bit (PNG) files; EXR values are always linear
// pbrt-v4's spellings; throw std::invalid_argument naming the valid ones.
WrapMode parseWrapMode(std::string_view);        // "repeat" | "clamp" | "black"
ImageFilter parseImageFilter(std::string_view);  // "point" | "bilinear"
ImageEncoding parseImageEncoding(std::string_view);  // "sRGB" | "linear"

struct ImageMapOptions {
  UvMapping mapping;
  WrapMode wrap = WrapMode::Repeat;
  ImageFilter filter = ImageFilter::Bilinear;
  float scale = 1;
  bool invert = false;
};

// The texels of an image texture, shared by the float and colour textures of one file.
class TexelImage {
 public:
  explicit TexelImage(image::Image img);
  int width() const { return img_.width; }
  int height() const { return img_.height; }
  // The texel (x, y) (y = 0 the first row of the file) after the wrap mode.
  V3 texel(int x, int y, WrapMode wrap) const;
  // The filtered value at (s, t) in [0, 1]^2 (t = 0 the bottom row) and beyond, per the wrap mode.
  V3 lookup(TexCoord st, ImageFilter filter, WrapMode wrap) const;

 private:
  image::Image img_;
};

// Largest texture accepted (2^26 texels, 0.8 GB as float RGB): a larger one is an error.
inline constexpr uint64_t kMaxTextureTexels = uint64_t(1) << 26;
// Reads the file through the image library (header checked before decoding, image/image.h).
std::shared_ptr<const TexelImage> loadTexelImage(const std::string& path, ImageEncoding encoding);

template <class T>
class ImageTexture final : public Texture<T> {
 public:
  ImageTexture(std::shared_ptr<const TexelImage> img, ImageMapOptions o) : img_(std::move(img)), o_(o) {}
  T eval(TexCoord c) const override {
    const TexCoord st = o_.mapping.map(c);
    V3 v = o_.scale * img_->lookup(st, o_.filter, o_.wrap);
    if (o_.invert) v = V3(1.0f) - v;
    v = vmax(v, V3(0.0f));
    if constexpr (std::is_same_v<T, float>) return (v.x + v.y + v.z) * (1.0f / 3.0f);
    else return v;
  }

 private:
  std::shared_ptr<const TexelImage> img_;
  ImageMapOptions o_;
};

}  // namespace sph::render::tex
