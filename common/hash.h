// FNV-1a, 64 bit (Fowler, Noll, Vo): a short, stable identity of bytes (file contents, keys).
// Not for hash tables or random streams (samplers/hash.h mixes better).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace sph {

inline constexpr uint64_t kFnv1a64Offset = 0xcbf29ce484222325ull;
inline constexpr uint64_t kFnv1a64Prime = 0x100000001b3ull;

// `h` continues an earlier digest, so a digest can be built over several pieces.
inline uint64_t fnv1a64Bytes(const void* data, size_t n, uint64_t h = kFnv1a64Offset) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * kFnv1a64Prime;
  return h;
}
inline uint64_t fnv1a64(std::string_view s, uint64_t h = kFnv1a64Offset) { return fnv1a64Bytes(s.data(), s.size(), h); }

}  // namespace sph
