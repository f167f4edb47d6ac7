// The memory a run may use and the estimate of what it will use, checked before anything large is
// allocated (--max-memory of render, convergence, imgcheck and report).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace sph {

// Physical memory, or the cgroup (v2) memory limit of this process if lower; 0 if unknown.
uint64_t availableMemoryBytes();
// Default --max-memory: 3/4 of availableMemoryBytes() (16 GiB if that is unknown).
uint64_t defaultMemoryLimit();
// "auto" (the default limit), or a byte count with an optional binary suffix K, M, G, T
// ("512M", "1.5G"). Throws std::invalid_argument naming `option` on anything else.
uint64_t parseMemoryLimit(const std::string& text, const std::string& option);
std::string formatBytes(double bytes);  // "1.50 GiB"

struct MemoryEstimate {
  struct Item {
    std::string what;
    double bytes;
  };
  std::vector<Item> items;
  double total() const;
  void add(std::string what, double bytes) { items.push_back(Item{std::move(what), bytes}); }
  // Throws std::runtime_error listing the items, the total and the limit if total() > limit.
  void check(uint64_t limit, const std::string& context) const;
};

}  // namespace sph
