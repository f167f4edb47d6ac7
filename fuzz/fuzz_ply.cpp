// libFuzzer target: the PLY reader on bytes in memory (header, ASCII and binary data of both byte
// orders, the face lists), then the quads' triangulation and planarity test. A std::exception is
// the expected outcome for bad input; a crash, sanitizer report, leak, time-out or an allocation
// beyond libFuzzer's memory limit (the header counts are checked against the size first) is a
// finding.
#include <exception>
#include <string_view>

#include "renderer/readers/ply.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const auto m = sph::render::ply::parsePly("fuzz.ply", std::string_view(reinterpret_cast<const char*>(data), size));
    (void)sph::render::ply::triangles(m);
    (void)sph::render::ply::nonPlanarQuads(m);
  } catch (const std::exception&) {
  }
  return 0;
}
