#include "renderer/render_limits.h"

#include <sys/stat.h>
#include <tbb/task_arena.h>
#include <unistd.h>


#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "samplers/registry.h"
#include "renderer/scene.h"

namespace sph::render {

void checkRegularFile(const std::string& path, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return;  // a missing file is the reader's error
  const char* kind = S_ISDIR(st.st_mode) ? "a directory" : S_ISFIFO(st.st_mode) ? "a FIFO"
                     : S_ISCHR(st.st_mode) ? "a character device" : S_ISBLK(st.st_mode) ? "a block device"
                     : S_ISSOCK(st.st_mode) ? "a socket" : "a special file";
  throw std::runtime_error(what + " " + path + ": is " + kind + ", not an image file (only regular files are read)");
}

void addRenderMemory(MemoryEstimate& e, const Scene& scene, const RenderSettings& st, const std::string& label) {
  const double w = st.width > 0 ? st.width : scene.width, h = st.height > 0 ? st.height : scene.height;
  char dims[64];
  std::snprintf(dims, sizeof dims, "%.0fx%.0f", w, h);
  const std::string pre = label.empty() ? "" : label + ": ";
  // sum (6 doubles) + count (uint32) per pixel, then image and variance (3 floats each).
  e.add(pre + "per-pixel accumulators and image + variance outputs, " + dims + " x 76 B", (w * h) * 76.0);
  const Method& m = findMethod(st.sampler);
  const GeneratorInfo& g = findGenerator(st.rng);
  const bool sphere = (scene.effects & kSphereDirectionBits) != 0;
  const bool stream = !g.quasiRandom && m.slots(Domain::Hemisphere, st.spp) == 1 &&
                      (!sphere || m.slots(Domain::Sphere, st.spp) == 1);
  if (!stream) {
    const int tiles = int(std::ceil(w / 8) * std::ceil(h / 8));
    const int threads = st.threads > 0 ? st.threads : tbb::this_task_arena::max_concurrency();
    const double workers = st.debugX >= 0 ? 1 : std::min(double(std::max(threads, 1)), std::max(double(tiles), 1.0));
    const double perSet = double(st.spp) * std::max(st.maxDepth, 1) * 20.0;  // Point2 + permutation index
    char what[160];
    std::snprintf(what, sizeof what, "direction sets: %.0f worker(s) x %d spp x %d depths x 20 B", workers, st.spp,
                  std::max(st.maxDepth, 1));
    e.add(pre + what, workers * perSet);
  }
}

}  // namespace sph::render
