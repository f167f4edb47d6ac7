// OBJ models (one pass over the file that checks every statement and builds the mesh; MTL
// libraries through mtl.h), as a mesh of a scene or as a scene of their own (a bare .obj file).
#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "renderer/scene.h"

namespace sph::render::readers {

struct Transform {
  float scale = 1;
  V3 translate{0.f};
  V3 apply(V3 p) const { return scale * p + translate; }
};

// How a scene file uses an OBJ model.
struct ObjOptions {
  Transform xf;
  int overrideAll = -1;                 // scene material for every face (-1: the MTL materials)
  std::map<std::string, int> overrides;  // MTL material name -> scene material
  // Reports that the file cannot be read (the message says why) at the line that names it;
  // null: the error is reported at the file itself.
  std::function<void(const std::string&)> failRead;
  // Reports an override of a material the file does not define.
  std::function<void(const std::string& name)> failOverride;
};

// Loads one OBJ into a mesh of `scene`; MTL materials are appended to scene.materials unless
// overridden. Folds the bytes read into `hash`.
void loadObj(Scene& scene, const std::string& file, const ObjOptions& opt, uint64_t& hash);

// The defaults of a bare model file (OBJ, PLY) as a scene: a camera framing the meshes' bounds, a
// white environment, 256x256.
void frameBareModel(Scene& s);

// A bare OBJ file as a scene: a camera framing its bounds, a white environment, 256x256.
std::shared_ptr<Scene> readObjScene(const std::string& path);

}  // namespace sph::render::readers
