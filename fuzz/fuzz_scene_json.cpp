// libFuzzer target: the JSON scene parser. The input is a scene file; its folder also holds the
// bundled Cornell box OBJ/MTL, so inputs that reference "cornell-box.obj" reach the OBJ path with
// overrides and transforms. Errors (std::exception) are the expected outcome for bad input; any
// crash, sanitizer report or leak is a finding.
#include <exception>

#include "fuzz/fuzz_common.h"
#include "renderer/render.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const auto& dir = sph::fuzz::workDir();
  for (const char* f : {"cornell-box.obj", "cornell-box.mtl"})
    std::filesystem::copy_file(std::filesystem::path(SPH_SOURCE_DIR) / "scenes/cornell-box" / f, dir / f,
                               std::filesystem::copy_options::overwrite_existing);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = sph::fuzz::workDir() / "scene.json";
  sph::fuzz::writeFile(path, std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    auto scene = sph::render::loadScene(path.string());
    // Touch the queries the CLI runs on a loaded scene.
    (void)sph::render::effectsSummary(*scene);
    (void)sph::render::sceneWarnings(*scene);
  } catch (const std::exception&) {
  }
  return 0;
}
