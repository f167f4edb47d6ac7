// libFuzzer target: the OBJ/MTL loader (the one pass that checks and builds the mesh, the MTL
// checks and tinyobjloader's MTL reader).
// The input is an OBJ file, optionally followed by a line "#--mtl--" and the text of a material
// library that is written next to it as m.mtl (the seeds say "mtllib m.mtl"); without the marker
// no m.mtl exists, which exercises the missing-library error.
#include <exception>

#include "fuzz/fuzz_common.h"
#include "renderer/render.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto& dir = sph::fuzz::workDir();
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  constexpr std::string_view marker = "\n#--mtl--\n";
  const size_t cut = in.find(marker);
  sph::fuzz::writeFile(dir / "m.obj", in.substr(0, cut));
  std::error_code ec;
  if (cut == std::string_view::npos)
    std::filesystem::remove(dir / "m.mtl", ec);
  else
    sph::fuzz::writeFile(dir / "m.mtl", in.substr(cut + marker.size()));
  try {
    auto scene = sph::render::loadScene((dir / "m.obj").string());
    (void)sph::render::effectsSummary(*scene);
  } catch (const std::exception&) {
  }
  return 0;
}
