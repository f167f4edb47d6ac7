// loadScene: the reader of the file's extension (renderer/readers/readers.def), then the build.
#include <filesystem>
#include <stdexcept>

#include "renderer/readers/mitsuba.h"
#include "renderer/readers/readers.h"
#include "renderer/readers/text_input.h"
#include "renderer/scene.h"

namespace sph::render {

std::shared_ptr<const Scene> loadScene(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw std::runtime_error(path + ":0: no such file");
  if (fs::is_directory(st))
    readers::failFile(path, "is a directory (expected a scene file: " + readers::knownExtensionsShort() + ")");
  const std::string ext = fs::path(path).extension().string();
  const readers::ReaderEntry* reader = readers::findReader(ext);
  if (!reader)
    throw std::runtime_error(path + ":0: unknown scene type " + readers::shown(ext) + " (known: " +
                             readers::knownExtensions() + ")");
  std::shared_ptr<Scene> scene = reader->read(path);
  scene->build();
  return scene;
}

std::shared_ptr<const Scene> loadScene(const std::string& path, const SceneParameters& params) {
  if (params.empty()) return loadScene(path);
  // Only Mitsuba 3 scenes have parameters ($name); other formats would silently ignore them.
  if (std::filesystem::path(path).extension() != ".xml")
    throw std::runtime_error(path + ": -D parameters apply only to Mitsuba 3 scenes (.xml)");
  if (!std::filesystem::exists(path)) throw std::runtime_error(path + ":0: no such file");
  std::shared_ptr<Scene> scene = readers::readMitsubaScene(path, params);
  scene->build();
  return scene;
}

}  // namespace sph::render
