#include "common/memory.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace sph {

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

}  // namespace sph
