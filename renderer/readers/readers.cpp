// The reader table of readers.def.
#include "renderer/readers/readers.h"

#include <array>

namespace sph::render::readers {

namespace {

// Per entry of readers.def: its extensions as a static array the table's span points into.
#define SPH_SCENE_READER(fn, format, ...) constexpr std::string_view kExts_##fn[] = {__VA_ARGS__};
#include "renderer/readers/readers.def"
#undef SPH_SCENE_READER

const ReaderEntry kReaders[] = {
#define SPH_SCENE_READER(fn, format, ...) {&fn, format, kExts_##fn},
#include "renderer/readers/readers.def"
#undef SPH_SCENE_READER
};

}  // namespace

std::span<const ReaderEntry> sceneReaders() { return kReaders; }

const ReaderEntry* findReader(std::string_view ext) {
  for (const ReaderEntry& r : kReaders)
    for (std::string_view e : r.exts)
      if (e == ext) return &r;
  return nullptr;
}

std::string knownExtensionsShort() {
  std::string out;
  const size_t n = std::size(kReaders);
  for (size_t i = 0; i < n; ++i) {
    if (i > 0) out += i + 1 == n ? " or " : ", ";
    out += kReaders[i].exts.front();
  }
  return out;
}

std::string knownExtensions() {
  std::string out;
  for (const ReaderEntry& r : kReaders) {
    if (!out.empty()) out += ", ";
    for (size_t i = 0; i < r.exts.size(); ++i) out.append(i ? "/" : "").append(r.exts[i]);
    out.append(" (").append(r.format).append(")");
  }
  return out;
}

}  // namespace sph::render::readers
