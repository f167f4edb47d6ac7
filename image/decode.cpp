// Decoding of images used as scene inputs (environment maps, textures): the header is read and
// checked before any pixel is decoded, so a small file that declares a huge image is an error, not
// an allocation.
#include <png.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "image/image.h"

namespace sph::image {
namespace {

// Deflate (PNG, EXR ZIP) expands at most about 1032:1; 1100 bytes of pixel data per byte of
// file, plus a header allowance, is more than any valid file can hold.
constexpr double kMaxExpansion = 1100.0, kSlackBytes = 65536.0;

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

void checkSize(const std::string& path, double w, double h, double bytesPerPixel, double fileBytes, uint64_t maxPixels) {
  if (w * h > double(maxPixels))
    throw std::runtime_error(path + ": image of " + fmtDims(int(w), int(h)) + " pixels is above the limit of " +
                             std::to_string(maxPixels) + " pixels");
  if (w * h * bytesPerPixel > kMaxExpansion * fileBytes + kSlackBytes)
    throw std::runtime_error(path + ": header declares " + fmtDims(int(w), int(h)) + " pixels, more than a file of " +
                             std::to_string(uint64_t(fileBytes)) + " bytes can hold (truncated or forged header)");
}

}  // namespace

std::string fmtDims(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

float srgbToLinear(float v) {
  // IEC 61966-2-1 decoding (the inverse of the PNG writer's transfer function).
  return v <= 0.04045f ? v * (1.0f / 12.92f) : std::pow((v + 0.055f) * (1.0f / 1.055f), 2.4f);
}

ImageFileInfo readImageInfo(const std::string& path) {
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  if (ec) throw std::runtime_error(path + ": cannot read: " + ec.message());
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  ImageFileInfo info;
  info.fileBytes = uint64_t(bytes);
  if (ext == ".exr") {
    const ExrHeader h = readExrHeader(path);
    info.width = h.width, info.height = h.height, info.format = ImageFileInfo::Exr;
  } else if (ext == ".png") {
    png_image im{};
    im.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&im, path.c_str()))
      throw std::runtime_error(path + ": cannot read PNG: " + std::string(im.message));
    info.width = int(std::min<png_uint_32>(im.width, 1u << 30)), info.height = int(std::min<png_uint_32>(im.height, 1u << 30));
    info.format = ImageFileInfo::Png;
    png_image_free(&im);
  } else {
    throw std::runtime_error(path + ": unknown image type '" + ext + "' (expected .exr or .png)");
  }
  return info;
}

Image readLinearImage(const std::string& path, uint64_t maxPixels) {
  const ImageFileInfo info = readImageInfo(path);
  // The smallest pixel data the format can declare: 8-bit grey (PNG), 16-bit half (EXR).
  checkSize(path, info.width, info.height, info.format == ImageFileInfo::Png ? 1.0 : 2.0, double(info.fileBytes), maxPixels);
  if (info.format == ImageFileInfo::Exr) return readExr(path);
  Image img = readPng(path);  // 8-bit sRGB-encoded values / 255
  for (float& v : img.rgb) v = srgbToLinear(v);
  return img;
}

}  // namespace sph::image
