// 8-bit RGB PNG through libpng's simplified API (png_image).
#include <png.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/files.h"
#include "image/image.h"

namespace sph::image {

void writePngFile(const std::string& file, const Image& img, PngTransfer transfer) {
  checkShape(img);
  std::vector<unsigned char> px(img.rgb.size());
  for (size_t i = 0; i < img.rgb.size(); ++i) {
    float v = img.rgb[i];
    if (!std::isfinite(v) || v < 0) v = 0;
    v = std::min(v, 1.0f);
    if (transfer == PngTransfer::Srgb)  // sRGB transfer function (IEC 61966-2-1)
      v = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
    px[i] = static_cast<unsigned char>(std::lround(v * 255.0f));
  }
  png_image im{};
  im.version = PNG_IMAGE_VERSION;
  im.width = png_uint_32(img.width);
  im.height = png_uint_32(img.height);
  im.format = PNG_FORMAT_RGB;
  if (!png_image_write_to_file(&im, file.c_str(), 0, px.data(), 0, nullptr)) {
    const std::string msg = im.message;
    png_image_free(&im);
    throw std::runtime_error(file + ": PNG write failed: " + msg);
  }
}

void writePng(const std::string& path, const Image& img, PngTransfer transfer) {
  checkShape(img);
  OutputSet out;
  out.stage(path, [&](const std::string& tmp) { writePngFile(tmp, img, transfer); });
  out.commit();
}

Image readPng(const std::string& path) {
  png_image im{};
  im.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&im, path.c_str()))
    throw std::runtime_error(path + ": cannot read PNG: " + std::string(im.message));
  im.format = PNG_FORMAT_RGB;
  Image img;
  img.width = int(im.width), img.height = int(im.height), img.name = path;
  std::vector<unsigned char> px(PNG_IMAGE_SIZE(im));
  if (!png_image_finish_read(&im, nullptr, px.data(), 0, nullptr)) {
    const std::string msg = im.message;
    png_image_free(&im);
    throw std::runtime_error(path + ": cannot decode PNG: " + msg);
  }
  img.rgb.resize(px.size());
  for (size_t i = 0; i < px.size(); ++i) img.rgb[i] = float(px[i]) / 255.0f;
  return img;
}

}  // namespace sph::image
