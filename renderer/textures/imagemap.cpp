#include "renderer/textures/imagemap.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sph::render::tex {

WrapMode parseWrapMode(std::string_view s) {
  if (s == "repeat") return WrapMode::Repeat;
  if (s == "clamp") return WrapMode::Clamp;
  if (s == "black") return WrapMode::Black;
  throw std::invalid_argument("unknown wrap mode '" + std::string(s) + "' (valid: repeat, clamp, black)");
}
ImageFilter parseImageFilter(std::string_view s) {
  if (s == "point") return ImageFilter::Point;
  if (s == "bilinear") return ImageFilter::Bilinear;
  throw std::invalid_argument("unknown image filter '" + std::string(s) +
                              "' (valid: point, bilinear; trilinear and EWA need ray differentials)");
}
ImageEncoding parseImageEncoding(std::string_view s) {
  if (s == "sRGB") return ImageEncoding::Srgb;
  if (s == "linear") return ImageEncoding::Linear;
  throw std::invalid_argument("unknown image encoding '" + std::string(s) + "' (valid: sRGB, linear)");
}

TexelImage::TexelImage(image::Image img) : img_(std::move(img)) { image::checkShape(img_); }

V3 TexelImage::texel(int x, int y, WrapMode wrap) const {
  const int w = img_.width, h = img_.height;
  switch (wrap) {
    case WrapMode::Repeat:
      x = ((x % w) + w) % w, y = ((y % h) + h) % h;
      break;
    case WrapMode::Clamp:
      x = std::clamp(x, 0, w - 1), y = std::clamp(y, 0, h - 1);
      break;
    case WrapMode::Black:
      if (x < 0 || x >= w || y < 0 || y >= h) return V3(0.0f);
      break;
  }
  return {img_.at(x, y, 0), img_.at(x, y, 1), img_.at(x, y, 2)};
}

V3 TexelImage::lookup(TexCoord st, ImageFilter filter, WrapMode wrap) const {
  // Texel coordinates with y down the file: t = 1 is the first row. Far-out coordinates are
  // brought into a bounded range first (their texel is the same after any wrap), so the int
  // conversions cannot overflow.
  auto bounded = [](float c) { return std::isfinite(c) ? std::clamp(c, -1e6f, 1e6f) : 0.0f; };
  const double x = double(bounded(st.u)) * img_.width, y = (1.0 - double(bounded(st.v))) * img_.height;
  if (filter == ImageFilter::Point) return texel(int(std::floor(x)), int(std::floor(y)), wrap);
  const double fx = x - 0.5, fy = y - 0.5;  // texel centres at half-integers
  const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
  const float dx = float(fx - x0), dy = float(fy - y0);
  return ((1 - dx) * (1 - dy)) * texel(x0, y0, wrap) + (dx * (1 - dy)) * texel(x0 + 1, y0, wrap) +
         ((1 - dx) * dy) * texel(x0, y0 + 1, wrap) + (dx * dy) * texel(x0 + 1, y0 + 1, wrap);
}

std::shared_ptr<const TexelImage> loadTexelImage(const std::string& path, ImageEncoding encoding) {
  image::Image img = image::readLinearImage(path, kMaxTextureTexels);  // PNG: decoded from sRGB
  if (encoding == ImageEncoding::Linear && image::readImageInfo(path).format == image::ImageFileInfo::Png)
    img = image::readPng(path);  // the 8-bit codes / 255 as they are
  for (size_t i = 0; i < img.rgb.size(); ++i)
    if (!std::isfinite(img.rgb[i]))
      throw std::runtime_error(path + ": texel " + std::to_string(i / 3) + " is not finite (a texture must be finite)");
  return std::make_shared<const TexelImage>(std::move(img));
}

}  // namespace sph::render::tex
