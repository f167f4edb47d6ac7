// EXR through OpenEXR's general FrameBuffer API: float32 R, G, B slices and string attributes.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <ImfTestFile.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "common/files.h"
#include "image/image.h"

namespace sph::image {
namespace {

constexpr const char* kPrefix = "sph:";
// Far above any image the tools make (2^15 per side); keeps a forged header from asking for
// an absurd allocation before its pixels are even read.
constexpr long long kMaxSide = 1 << 20, kMaxPixels = 1ll << 30;

void checkOpenable(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    const int err = errno;
    throw std::runtime_error(path + ": cannot open: " + std::strerror(err));
  }
  bool tiled = false, deep = false, multiPart = false;
  if (!Imf::isOpenExrFile(path.c_str(), tiled, deep, multiPart))
    throw std::runtime_error(path + ": not an OpenEXR file");
  if (deep) throw std::runtime_error(path + ": a deep OpenEXR file; expected a flat RGB image");
}

ExrHeader headerOf(const Imf::Header& h, const std::string& path) {
  ExrHeader out;
  const Imath::Box2i& dw = h.dataWindow();
  const long long w = (long long)dw.max.x - dw.min.x + 1, hh = (long long)dw.max.y - dw.min.y + 1;
  if (w <= 0 || hh <= 0 || w > kMaxSide || hh > kMaxSide || w * hh > kMaxPixels)
    throw std::runtime_error(path + ": EXR data window of " + std::to_string(w) + "x" + std::to_string(hh) +
                             " pixels is empty or beyond the limit (" + std::to_string(kMaxSide) + " per side, " +
                             std::to_string(kMaxPixels) + " pixels)");
  out.width = int(w), out.height = int(hh);
  for (auto c = h.channels().begin(); c != h.channels().end(); ++c) out.channels.push_back(c.name());
  for (auto a = h.begin(); a != h.end(); ++a) {
    const std::string name = a.name();
    if (name.rfind(kPrefix, 0) != 0) continue;
    if (const auto* s = dynamic_cast<const Imf::StringAttribute*>(&a.attribute()))
      out.metadata[name.substr(std::strlen(kPrefix))] = s->value();
  }
  return out;
}

}  // namespace

void checkShape(const Image& img) {
  if (img.width <= 0 || img.height <= 0 || img.rgb.size() != img.values())
    throw std::runtime_error((img.name.empty() ? std::string("image") : img.name) + ": inconsistent size (" +
                             std::to_string(img.width) + "x" + std::to_string(img.height) + ", " +
                             std::to_string(img.rgb.size()) + " values)");
}

ExrHeader readExrHeader(const std::string& path) {
  checkOpenable(path);
  try {
    Imf::InputFile in(path.c_str());
    return headerOf(in.header(), path);
  } catch (const std::runtime_error&) {
    throw;
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot read the EXR header: " + e.what());
  }
}

Image readExr(const std::string& path, Metadata* metadata) {
  checkOpenable(path);
  try {
    Imf::InputFile in(path.c_str());
    const ExrHeader h = headerOf(in.header(), path);
    for (const char* c : {"R", "G", "B"})
      if (!in.header().channels().findChannel(c))
        throw std::runtime_error(path + ": EXR has no channel " + c + " (expected R, G, B)");
    Image img;
    img.width = h.width, img.height = h.height, img.name = path;
    img.rgb.assign(img.values(), 0.0f);
    const Imath::Box2i dw = in.header().dataWindow();
    Imf::FrameBuffer fb;
    const size_t xs = 3 * sizeof(float), ys = xs * size_t(img.width);
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) fb.insert(names[c], Imf::Slice::Make(Imf::FLOAT, img.rgb.data() + c, dw, xs, ys));
    in.setFrameBuffer(fb);
    in.readPixels(dw.min.y, dw.max.y);
    if (metadata) *metadata = h.metadata;
    return img;
  } catch (const std::runtime_error&) {
    throw;
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot decode the EXR: " + e.what());
  }
}

void writeExrFile(const std::string& file, const Image& img, const Metadata& metadata) {
  checkShape(img);
  try {
    Imf::Header h(img.width, img.height);
    h.compression() = Imf::ZIP_COMPRESSION;
    const char* names[3] = {"R", "G", "B"};
    for (const char* c : names) h.channels().insert(c, Imf::Channel(Imf::FLOAT));
    for (const auto& [k, v] : metadata) h.insert(kPrefix + k, Imf::StringAttribute(v));
    Imf::OutputFile out(file.c_str(), h);
    Imf::FrameBuffer fb;
    const size_t xs = 3 * sizeof(float), ys = xs * size_t(img.width);
    for (int c = 0; c < 3; ++c)
      fb.insert(names[c], Imf::Slice(Imf::FLOAT, (char*)(img.rgb.data() + c), xs, ys));
    out.setFrameBuffer(fb);
    out.writePixels(img.height);
  } catch (const std::exception& e) {
    throw std::runtime_error(file + ": EXR write failed: " + e.what());
  }
}

void writeExr(const std::string& path, const Image& img, const Metadata& metadata) {
  checkShape(img);
  OutputSet out;
  out.stage(path, [&](const std::string& tmp) { writeExrFile(tmp, img, metadata); });
  out.commit();
}

}  // namespace sph::image
