// FNV-1a, 64 bit (Fowler, Noll, Vo): a short, stable identity of bytes (file contents, keys).
// wideDigest64: the same job for big inputs (a scene's meshes and images), 32 bytes per step.
// Neither is for hash tables or random streams (samplers/hash.h mixes better), nor resists an
// adversary who crafts collisions.
#pragma once
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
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

// Four independent lanes of 64-bit words (xor, multiply by an odd constant, xor-shift: each step
// invertible), so the multiplies overlap: about 8 bytes per cycle where byte-wise FNV-1a does one
// byte per multiply latency. Words are read little-endian; the length and the lanes are folded by
// splitmix64's finaliser. `seed` continues an earlier digest.
inline uint64_t wideDigest64(const void* data, size_t n, uint64_t seed = 0) {
  const auto fin = [](uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  };
  const auto step = [](uint64_t a, uint64_t w) {
    a = (a ^ w) * 0xff51afd7ed558ccdull;
    return a ^ (a >> 32);
  };
  const auto word = [](const unsigned char* q, size_t len) {
    uint64_t w = 0;
    for (size_t k = len; k-- > 0;) w = (w << 8) | q[k];  // little-endian on every host
    return w;
  };
  const auto* p = static_cast<const unsigned char*>(data);
  uint64_t lane[4] = {seed ^ 0x9e3779b97f4a7c15ull, seed + 0xc2b2ae3d27d4eb4full, seed ^ 0x165667b19e3779f9ull,
                      seed + 0x27d4eb2f165667c5ull};
  size_t i = 0;
  for (; i + 32 <= n; i += 32)
    for (int k = 0; k < 4; ++k) {
      uint64_t w;
      std::memcpy(&w, p + i + 8 * size_t(k), 8);
      if constexpr (std::endian::native != std::endian::little) w = word(p + i + 8 * size_t(k), 8);
      lane[k] = step(lane[k], w);
    }
  for (int k = 0; i < n; ++k, i += 8) lane[k] = step(lane[k], word(p + i, n - i < 8 ? n - i : 8));
  uint64_t h = fin(n);
  for (int k = 0; k < 4; ++k) h = fin(h ^ lane[k]);
  return h;
}

}  // namespace sph
