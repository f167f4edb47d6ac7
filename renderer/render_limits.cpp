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

uint64_t availableMemoryBytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  uint64_t mem = pages > 0 && page > 0 ? uint64_t(pages) * uint64_t(page) : 0;
  // A container's limit (cgroup v2) is what the process can really use.
  std::ifstream cg("/sys/fs/cgroup/memory.max");
  std::string v;
  if (cg >> v && v != "max") {
    char* end = nullptr;
    const unsigned long long c = std::strtoull(v.c_str(), &end, 10);
    if (end && *end == '\0' && c > 0) mem = mem ? std::min<uint64_t>(mem, c) : c;
  }
  return mem;
}

uint64_t defaultMemoryLimit() {
  const uint64_t m = availableMemoryBytes();
  return m ? m / 4 * 3 : uint64_t(16) << 30;
}

uint64_t parseMemoryLimit(const std::string& text, const std::string& option) {
  if (text == "auto") return defaultMemoryLimit();
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  double mult = 1;
  std::string suffix = end ? std::string(end) : std::string();
  if (!suffix.empty() && (suffix.back() == 'B' || suffix.back() == 'b')) suffix.pop_back();
  if (suffix == "K" || suffix == "k") mult = 1024.0;
  else if (suffix == "M" || suffix == "m") mult = 1024.0 * 1024;
  else if (suffix == "G" || suffix == "g") mult = 1024.0 * 1024 * 1024;
  else if (suffix == "T" || suffix == "t") mult = 1024.0 * 1024 * 1024 * 1024;
  else if (!suffix.empty()) mult = -1;
  if (end == text.c_str() || mult < 0 || !std::isfinite(v) || v <= 0 || v * mult > 1.8e19)
    throw std::invalid_argument(option + ": expected 'auto' or a positive size such as 4096M or 8G, got '" + text + "'");
  return uint64_t(v * mult);
}

void checkRegularFile(const std::string& path, const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return;  // a missing file is the reader's error
  const char* kind = S_ISDIR(st.st_mode) ? "a directory" : S_ISFIFO(st.st_mode) ? "a FIFO"
                     : S_ISCHR(st.st_mode) ? "a character device" : S_ISBLK(st.st_mode) ? "a block device"
                     : S_ISSOCK(st.st_mode) ? "a socket" : "a special file";
  throw std::runtime_error(what + " " + path + ": is " + kind + ", not an image file (only regular files are read)");
}

std::string formatBytes(double b) {
  char buf[32];
  if (b >= 1024.0 * 1024 * 1024) std::snprintf(buf, sizeof buf, "%.2f GiB", b / (1024.0 * 1024 * 1024));
  else if (b >= 1024.0 * 1024) std::snprintf(buf, sizeof buf, "%.1f MiB", b / (1024.0 * 1024));
  else std::snprintf(buf, sizeof buf, "%.0f KiB", std::ceil(b / 1024.0));
  return buf;
}

double MemoryEstimate::total() const {
  double t = 0;
  for (const Item& i : items) t += i.bytes;
  return t;
}

void MemoryEstimate::check(uint64_t limit, const std::string& context) const {
  const double t = total();
  if (t <= double(limit)) return;
  std::string msg = context + " needs an estimated " + formatBytes(t) + ", more than the memory limit of " +
                    formatBytes(double(limit)) + " (--max-memory; default 3/4 of the machine's memory):";
  for (const Item& i : items)
    if (i.bytes >= 1024.0 * 1024) msg += "\n  " + formatBytes(i.bytes) + "  " + i.what;
  msg += "\nreduce the image size, spp or --max-depth, or raise --max-memory if the machine has the memory";
  throw std::runtime_error(msg);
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
