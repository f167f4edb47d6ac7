// EXR (float32 + string metadata) and PNG preview output through OpenImageIO, written atomically:
// a temporary file in the target's folder is renamed over the target only after a complete write.
#include <OpenImageIO/imageio.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "render.h"

namespace sph::render {

namespace fs = std::filesystem;

namespace {

constexpr const char* kPrefix = "sph:";

std::string tempNameFor(const std::string& path) {
  const fs::path p(path);
  // Keep the extension so OIIO picks the right writer.
  const std::string name = "." + p.stem().string() + ".tmp" + std::to_string(::getpid()) + p.extension().string();
  return (p.parent_path() / name).string();
}

void writeAtomic(const std::string& path, const OIIO::ImageSpec& spec, OIIO::TypeDesc type, const void* data) {
  if (path.empty()) throw std::runtime_error("empty output path");
  const std::string tmp = tempNameFor(path);
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw std::runtime_error(path + ": cannot create an image writer (" + OIIO::geterror() + ")");
  if (!out->open(tmp, spec)) throw std::runtime_error(path + ": cannot open for writing: " + out->geterror());
  const bool ok = out->write_image(type, data);
  const bool closed = out->close();
  if (!ok || !closed) {
    const std::string err = out->geterror();
    std::error_code ec;
    fs::remove(tmp, ec);
    throw std::runtime_error(path + ": write failed: " + err);
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot rename temporary file: " + ec.message());
  }
}

void checkImage(const Image& img) {
  if (img.width <= 0 || img.height <= 0 || img.rgb.size() != size_t(img.width) * img.height * 3)
    throw std::runtime_error("image has inconsistent size");
}

}  // namespace

void writeExr(const std::string& path, const Image& img, const std::map<std::string, std::string>& metadata) {
  checkImage(img);
  OIIO::ImageSpec spec(img.width, img.height, 3, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"R", "G", "B"};
  spec.attribute("compression", "zip");
  for (const auto& [k, v] : metadata) spec.attribute(kPrefix + k, v);
  writeAtomic(path, spec, OIIO::TypeDesc::FLOAT, img.rgb.data());
}

Image readExr(const std::string& path, std::map<std::string, std::string>* metadata) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw std::runtime_error(path + ": cannot read image (" + OIIO::geterror() + ")");
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.nchannels < 3) throw std::runtime_error(path + ": expected at least 3 channels");
  Image img;
  img.width = spec.width, img.height = spec.height;
  std::vector<float> all(size_t(spec.width) * spec.height * spec.nchannels);
  if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, all.data()))
    throw std::runtime_error(path + ": read failed: " + in->geterror());
  img.rgb.resize(size_t(spec.width) * spec.height * 3);
  for (size_t p = 0; p < size_t(spec.width) * spec.height; ++p)
    for (int c = 0; c < 3; ++c) img.rgb[3 * p + c] = all[p * spec.nchannels + c];
  if (metadata) {
    metadata->clear();
    for (const auto& a : spec.extra_attribs) {
      const std::string name = a.name().string();
      if (name.rfind(kPrefix, 0) == 0 && a.type() == OIIO::TypeDesc::STRING)
        (*metadata)[name.substr(4)] = a.get_string();
    }
  }
  in->close();
  return img;
}

void writePng(const std::string& path, const Image& img) {
  checkImage(img);
  std::vector<unsigned char> px(img.rgb.size());
  for (size_t i = 0; i < img.rgb.size(); ++i) {
    float v = img.rgb[i];
    if (!std::isfinite(v) || v < 0) v = 0;
    v = std::min(v, 1.0f);
    // sRGB transfer function (IEC 61966-2-1).
    const float s = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
    px[i] = static_cast<unsigned char>(std::lround(s * 255.0f));
  }
  OIIO::ImageSpec spec(img.width, img.height, 3, OIIO::TypeDesc::UINT8);
  writeAtomic(path, spec, OIIO::TypeDesc::UINT8, px.data());
}

}  // namespace sph::render
