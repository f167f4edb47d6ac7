// The image type of every tool: linear RGB float, row-major, 3 values per pixel, and the files it
// is stored in (float32 RGB EXR with "sph:<key>" string metadata; 8-bit RGB PNG previews).
#pragma once
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace sph::image {

struct Image {
  int width = 0, height = 0;
  std::vector<float> rgb;  // linear RGB, row-major, 3 floats per pixel
  std::string name;        // where it came from (a file, a run); names the image in error messages
  size_t values() const { return size_t(width) * size_t(height) * 3; }
  float at(int x, int y, int c) const { return rgb[(size_t(y) * size_t(width) + size_t(x)) * 3 + size_t(c)]; }
};

using Metadata = std::map<std::string, std::string>;

// What an EXR's header says, read without decoding any pixels.
struct ExrHeader {
  int width = 0, height = 0;
  std::vector<std::string> channels;
  Metadata metadata;  // the "sph:<key>" string attributes, key without the prefix
};

// Throws std::runtime_error naming `path` if it is not an OpenEXR file or its header is unreadable.
ExrHeader readExrHeader(const std::string& path);
// Decodes R, G and B (any pixel type, converted to float); throws std::runtime_error naming the
// file if it is not an EXR, lacks one of R, G, B, or is truncated. The image's name is `path`.
Image readExr(const std::string& path, Metadata* metadata = nullptr);

// Float32 RGB, ZIP compression, metadata as "sph:<key>" string attributes. writeExr replaces
// `path` atomically (common/files.h); writeExrFile writes exactly the file named (for an
// OutputSet's temporary). Both throw std::runtime_error on any failure.
void writeExr(const std::string& path, const Image&, const Metadata& metadata);
void writeExrFile(const std::string& file, const Image&, const Metadata& metadata);

// How PNG bytes are made from linear values: Srgb applies the sRGB transfer function (a preview
// of a render), Direct stores round(255 v) (colours that are already display values). Values are
// clamped to [0, 1], non-finite ones become 0.
enum class PngTransfer { Srgb, Direct };
void writePng(const std::string& path, const Image&, PngTransfer = PngTransfer::Srgb);
void writePngFile(const std::string& file, const Image&, PngTransfer = PngTransfer::Srgb);
// 8-bit values / 255 (no transfer function undone); for tests and tools that check a preview.
Image readPng(const std::string& path);

// Throws std::runtime_error unless width, height > 0 and rgb holds width * height * 3 values.
void checkShape(const Image&);

// Images as scene inputs (environment maps, textures; decode.cpp).
struct ImageFileInfo {
  enum Format { Exr, Png } format = Exr;
  int width = 0, height = 0;
  uint64_t fileBytes = 0;
};
// The size an .exr or .png file's header declares, read without decoding any pixel.
ImageFileInfo readImageInfo(const std::string& path);
// Linear RGB of an EXR (R, G, B as stored) or a PNG (8-bit, decoded from sRGB), after the header
// is checked against maxPixels and against what the file's size can hold. Throws
// std::runtime_error naming the file.
Image readLinearImage(const std::string& path, uint64_t maxPixels);
// The sRGB decoding function (IEC 61966-2-1) on v in [0, 1].
float srgbToLinear(float v);
std::string fmtDims(int w, int h);  // "WxH"

}  // namespace sph::image
