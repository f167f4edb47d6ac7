// libFuzzer target: the Mitsuba 3 scene reader (XML, parameters, includes, plugins). The input is a
// scene file; its folder also holds scenes/mitsuba/materials.xml (an include that uses $wall, which
// the target defines as -D would) and the bundled Cornell box OBJ, so inputs reach includes and the
// obj shape. Errors (std::exception) are the expected outcome for bad input; any crash, sanitizer
// report or leak is a finding.
#include <exception>

#include "fuzz/fuzz_common.h"
#include "renderer/render.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const auto& dir = sph::fuzz::workDir();
  const std::filesystem::path src(SPH_SOURCE_DIR);
  for (const auto& f : {src / "scenes/mitsuba/materials.xml", src / "scenes/cornell-box/cornell-box.obj"})
    std::filesystem::copy_file(f, dir / f.filename(), std::filesystem::copy_options::overwrite_existing);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = sph::fuzz::workDir() / "scene.xml";
  sph::fuzz::writeFile(path, std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    auto scene = sph::render::loadScene(path.string(), {{"wall", "0.5, 0.5, 0.5"}});
    (void)sph::render::effectsSummary(*scene);
    (void)sph::render::sceneWarnings(*scene);
    (void)sph::render::sceneFileSettings(*scene);
  } catch (const std::exception&) {
  }
  return 0;
}
