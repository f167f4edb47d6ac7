// libFuzzer target: the pbrt-v4 reader (tokenizer, parser, builder). The input is a scene file,
// optionally followed by a line "#--ply--" and the bytes of a PLY file written next to it as m.ply
// (the seeds say "string filename" "m.ply"); without the marker no m.ply exists, which exercises
// the missing-file error. Errors (std::exception) are the expected outcome for bad input; a crash,
// sanitizer report, leak or time-out is a finding.
#include <exception>

#include "fuzz/fuzz_common.h"
#include "renderer/render.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto& dir = sph::fuzz::workDir();
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  constexpr std::string_view marker = "\n#--ply--\n";
  const size_t cut = in.find(marker);
  sph::fuzz::writeFile(dir / "m.pbrt", in.substr(0, cut));
  std::error_code ec;
  if (cut == std::string_view::npos)
    std::filesystem::remove(dir / "m.ply", ec);
  else
    sph::fuzz::writeFile(dir / "m.ply", in.substr(cut + marker.size()));
  try {
    auto scene = sph::render::loadScene((dir / "m.pbrt").string());
    (void)sph::render::effectsSummary(*scene);
    (void)sph::render::sceneFileSettings(*scene);
  } catch (const std::exception&) {
  }
  return 0;
}
