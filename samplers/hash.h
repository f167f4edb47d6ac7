// Integer hashing for deterministic, order-independent random streams
// (the pbrt-v4 model: every (pixel, dimension, seed) gets its own stream from a hash).
#pragma once
#include <cstdint>
#include <initializer_list>

namespace sph {

// splitmix64 finaliser (Steele, Lea, Flood 2014): a bijection with full avalanche.
constexpr uint64_t mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// Hash of several words; order matters, so (a, b) and (b, a) differ.
constexpr uint64_t hashWords(std::initializer_list<uint64_t> words) {
  uint64_t h = 0x6a09e667f3bcc909ull;
  for (uint64_t w : words) h = mix64(h ^ mix64(w));
  return h;
}

// Uniform double in [0, 1) from the top 53 bits.
constexpr double toUnit53(uint64_t bits) { return double(bits >> 11) * 0x1.0p-53; }

}  // namespace sph
