// loadScene: the reader of the file's extension (renderer/readers/readers.def), then the build,
// reporting the phases to a progress callback.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "renderer/readers/mitsuba.h"
#include "renderer/readers/readers.h"
#include "renderer/readers/text_input.h"
#include "renderer/scene.h"

namespace sph::render {

namespace {

// The scene's identity (EXR metadata, checkpoint and study keys): the reader's own digest (its
// text, Mitsuba's parameters) folded with the bytes of every file the scene read, in the order
// read, so that an edited mesh, texture or include changes it and nothing in it depends on the
// process (addresses, padding). Read in 1 MiB chunks: a big mesh costs no second copy in memory.
std::string sceneIdentity(const Scene& s) {
  uint64_t h = readers::hashBytes(0, s.hash);
  std::string chunk;
  for (const std::string& file : s.inputs) {
    // Only regular files: the readers refused the others, and a FIFO must not block here.
    const int fd = ::open(file.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) throw std::runtime_error(file + ":0: cannot read it again to identify the scene");
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd);
      continue;
    }
    for (;;) {
      chunk = readers::readUpTo(fd, size_t(1) << 20);
      if (chunk.empty()) break;
      h = readers::hashBytes(h, chunk);
    }
    ::close(fd);
  }
  return readers::hashHex(h);
}

}  // namespace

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
  if (std::find(scene->inputs.begin(), scene->inputs.end(), path) == scene->inputs.end())
    scene->inputs.insert(scene->inputs.begin(), path);
  scene->hash = sceneIdentity(*scene);
  scene->build(progress);
  return scene;
}

}  // namespace sph::render
