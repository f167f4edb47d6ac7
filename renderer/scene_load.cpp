// loadScene: the reader of the file's extension (renderer/readers/readers.def), then the build,
// reporting the phases to a progress callback.
#include <filesystem>
#include <stdexcept>

#include "renderer/readers/mitsuba.h"
#include "renderer/readers/readers.h"
#include "renderer/readers/text_input.h"
#include "renderer/scene.h"

namespace sph::render {

std::shared_ptr<const Scene> loadScene(const std::string& path) { return loadScene(path, {}, {}); }

std::shared_ptr<const Scene> loadScene(const std::string& path, const SceneParameters& params) {
  return loadScene(path, params, {});
}

std::shared_ptr<const Scene> loadScene(const std::string& path, const SceneParameters& params, const LoadProgress& progress) {
  namespace fs = std::filesystem;
  // Only Mitsuba 3 scenes have parameters ($name); other formats would silently ignore them.
  if (!params.empty() && fs::path(path).extension() != ".xml")
    throw std::runtime_error(path + ": -D parameters apply only to Mitsuba 3 scenes (.xml)");
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw std::runtime_error(path + ":0: no such file");
  std::shared_ptr<Scene> scene;
  if (progress) progress("reading", -1);
  if (!params.empty()) {
    scene = readers::readMitsubaScene(path, params);
  } else {
    if (fs::is_directory(st))
      readers::failFile(path, "is a directory (expected a scene file: " + readers::knownExtensionsShort() + ")");
    const std::string ext = fs::path(path).extension().string();
    const readers::ReaderEntry* reader = readers::findReader(ext);
    if (!reader)
      throw std::runtime_error(path + ":0: unknown scene type " + readers::shown(ext) + " (known: " +
                               readers::knownExtensions() + ")");
    scene = reader->read(path);
  }
  scene->build(progress);
  return scene;
}

}  // namespace sph::render
