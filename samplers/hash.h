// Integer hashing for deterministic, order-independent random streams
// (the pbrt-v4 model: every (pixel, dimension, seed) gets its own stream from a hash).
#pragma once
#include <cstddef>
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

// A SeedSequence (the interface std:: and Boost engines' seed(seq) take) that fills an engine's
// state words from a splitmix64 stream of one 64-bit hash. std::seed_seq scrambles its input over
// several passes of the state (~25 us for mt19937); this costs ~1 us and still gives every hash its
// own state, which matters when the renderer seeds one engine per (pixel, depth).
struct SplitMixSeedSeq {
  using result_type = uint32_t;
  uint64_t h;
  template <class It>
  void generate(It begin, It end) const {
    uint64_t k = 0;
    for (It it = begin; it != end; ++it) *it = uint32_t(mix64(h + k++) >> 32);
  }
  static constexpr size_t size() { return 0; }
  template <class Out>
  void param(Out) const {}
};

// Uniform double in [0, 1) from the top 53 bits.
constexpr double toUnit53(uint64_t bits) { return double(bits >> 11) * 0x1.0p-53; }

}  // namespace sph
