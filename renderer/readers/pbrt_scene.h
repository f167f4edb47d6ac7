// pbrt-v4 scenes (.pbrt) built into the renderer's Scene with pbrt-v4's semantics: its
// transforms and left-handed camera space, its shapes, materials, lights, camera, film and pixel
// filter; what the renderer cannot reproduce is refused with file:line and the directive or
// parameter (docs/scene-formats.md lists every case).
#pragma once
#include <memory>
#include <string>

#include "renderer/scene.h"

namespace sph::render::pbrt {

// Reads `path` and the files it includes; the Scene is filled but not built. Throws
// std::runtime_error "file:line: message".
std::shared_ptr<Scene> loadPbrtScene(const std::string& path);
// A bare PLY model (.ply, .ply.gz) as a scene: a diffuse grey mesh (reflectance 0.5) under a
// white environment, framed as a bare OBJ model is (readers::frameBareModel).
std::shared_ptr<Scene> loadPlyModel(const std::string& path);

}  // namespace sph::render::pbrt
