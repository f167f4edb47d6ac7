// The scene readers of readers.def, and the table loadScene dispatches on.
#pragma once
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "renderer/scene.h"

namespace sph::render::readers {

// A reader fills the scene's materials, geometry, lights, camera, image size, warnings and hash;
// loadScene then builds it (Scene::build).
using SceneReader = std::shared_ptr<Scene> (*)(const std::string& path);

#define SPH_SCENE_READER(fn, format, ...) std::shared_ptr<Scene> fn(const std::string& path);
#include "renderer/readers/readers.def"
#undef SPH_SCENE_READER

struct ReaderEntry {
  SceneReader read;
  std::string_view format;                  // "JSON scene"
  std::span<const std::string_view> exts;  // ".json"
};

// The entries of readers.def, in its order.
std::span<const ReaderEntry> sceneReaders();
// The reader of a file extension (".json"; exact spelling), or null.
const ReaderEntry* findReader(std::string_view ext);
// ".json or .obj": the first extension of each format (for short messages).
std::string knownExtensionsShort();
// ".json (JSON scene), .obj/.OBJ (OBJ model)": every extension (for an unknown type).
std::string knownExtensions();

}  // namespace sph::render::readers
