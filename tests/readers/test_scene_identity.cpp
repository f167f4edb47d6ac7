// The scene's identity (Scene::hash: EXR metadata, checkpoint and study keys) is the bytes of every
// file the scene reads: the same when a scene is loaded again (no addresses in it), the same for a
// copy in another folder, and different when any file it reads changes, in every format.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "renderer/render.h"
#include "renderer/scene.h"
#include "tests/readers/scene_files.h"
#include "tests/support/support.h"

namespace sph::test::readers {
using namespace sph::render;
using sph::render::render;  // the function, not the namespace
namespace {

namespace fs = std::filesystem;
using sph::test::readers::write;

std::string hashOf(const std::string& path) { return loadScene(path)->hash; }

TEST(SceneIdentity, ATexturedSceneHasOneIdentityWhateverTheProcessState) {
  // Textures are bound by pointer: an identity made from the built parameters' bytes would differ
  // between two loads of the same file.
  for (const char* rel : {"/scenes/pbrt/textured-env.pbrt", "/scenes/mitsuba/textured-sky.xml", "/scenes/cornell-box/cornell-box.json"}) {
    const std::string path = std::string(SPH_SOURCE_DIR) + rel;
    const std::string first = hashOf(path);
    EXPECT_EQ(first.size(), 16u) << rel;
    EXPECT_EQ(hashOf(path), first) << rel;
  }
}

// A pbrt-v4 scene with an Include and a PLY mesh, a Mitsuba 3 scene with an OBJ mesh, a JSON scene
// with an OBJ mesh: an edit of the referenced file changes the identity; a copy elsewhere keeps it.
TEST(SceneIdentity, EveryFileTheSceneReadsIsPartOfIt) {
  const std::string ply = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                          "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  struct Case {
    std::string main, mainText, ref, refText;
  };
  const std::vector<Case> cases = {
      {"s.pbrt", "LookAt 0 0 3  0 0 0  0 1 0\nCamera \"perspective\"\nWorldBegin\nInclude \"lights.pbrt\"\n"
                 "Shape \"plymesh\" \"string filename\" \"m.ply\"\n",
       "m.ply", ply},
      {"s.xml", "<scene version=\"3.0.0\"><sensor type=\"perspective\"/><shape type=\"obj\"><string name=\"filename\" value=\"m.obj\"/></shape></scene>\n",
       "m.obj", obj},
      {"s.json", "{\"camera\": {\"position\": [0, 0, 3], \"look_at\": [0, 0, 0], \"up\": [0, 1, 0], \"fov\": 40},\n"
                 " \"materials\": {\"m\": {\"diffuse\": 0.5}}, \"meshes\": [{\"file\": \"m.obj\", \"material\": \"m\"}]}\n",
       "m.obj", obj},
  };
  const fs::path root = sph::test::support::tempDir("sph-identity-");
  for (const Case& c : cases) {
    const fs::path a = root / ("a" + c.main), b = root / ("b" + c.main);
    for (const fs::path& d : {a, b}) {
      fs::create_directories(d);
      write(d, c.main, c.mainText);
      write(d, c.ref, c.refText);
      write(d, "lights.pbrt", "LightSource \"distant\" \"point3 to\" [0 0 -1]\n");
    }
    const std::string h = hashOf((a / c.main).string());
    EXPECT_EQ(hashOf((b / c.main).string()), h) << c.main << ": a copy in another folder";
    std::string edited = c.refText;
    edited.replace(edited.find("1 0 0"), 5, "2 0 0");
    write(b, c.ref, edited);
    EXPECT_NE(hashOf((b / c.main).string()), h) << c.main << ": its " << c.ref << " changed";
    if (c.main == "s.pbrt") {
      write(b, c.ref, c.refText);
      write(b, "lights.pbrt", "LightSource \"distant\" \"point3 to\" [0 0 1]\n");
      EXPECT_NE(hashOf((b / c.main).string()), h) << "its Include changed";
    }
  }
}

}  // namespace
}  // namespace sph::test::readers
