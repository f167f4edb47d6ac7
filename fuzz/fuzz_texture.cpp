// libFuzzer target: an image texture from bytes. The first byte picks the file kind (PNG or
// OpenEXR: its low bit), the filter, wrap mode, encoding, scale sign and invert (its other bits);
// the rest is the file, decoded through the image library (header checked before any pixel is
// allocated, texels checked finite), then looked up as a colour and a float texture at corners,
// far-out, negative and non-finite coordinates. A std::exception is the expected outcome for a
// bad file; a crash, sanitizer report, leak, time-out or an allocation beyond libFuzzer's memory
// limit is a finding.
#include <exception>
#include <limits>
#include <memory>
#include <string_view>

#include "fuzz/fuzz_common.h"
#include "renderer/textures/imagemap.h"

namespace tex = sph::render::tex;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const uint8_t flags = data[0];
  const auto path = sph::fuzz::workDir() / ((flags & 1) ? "t.exr" : "t.png");
  sph::fuzz::writeFile(path, std::string_view(reinterpret_cast<const char*>(data + 1), size - 1));
  try {
    const auto img = tex::loadTexelImage(path.string(), (flags & 2) ? tex::ImageEncoding::Linear : tex::ImageEncoding::Srgb);
    tex::ImageMapOptions o;
    o.filter = (flags & 4) ? tex::ImageFilter::Point : tex::ImageFilter::Bilinear;
    o.wrap = tex::WrapMode((flags >> 3) % 3);
    o.scale = (flags & 32) ? -2.0f : 1.5f;
    o.invert = (flags & 64) != 0;
    o.mapping = {3.0f, -2.0f, 0.25f, 0.5f};
    const tex::ImageTexture<sph::render::V3> colour(img, o);
    const tex::ImageTexture<float> scalar(img, o);
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    const float cs[] = {0.0f, 1.0f, 0.5f, -0.25f, 1e-7f, 0.9999999f, 1e30f, -1e30f, inf, -inf, nan};
    float sum = 0;
    for (float u : cs)
      for (float v : cs) {
        const sph::render::V3 c = colour.eval({u, v});
        sum += c.x + c.y + c.z + scalar.eval({u, v});
      }
    volatile float sink = sum;  // keeps the lookups from being optimised away
    (void)sink;
  } catch (const std::exception&) {
  }
  return 0;
}
