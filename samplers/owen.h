// Hash-based Owen scrambling of base-2 digits (Burley 2020, "Practical Hash-based Owen
// Scrambling", JCGT 9(4)), shared by the sobol-owen and halton generators.
#pragma once
#include <cstdint>

namespace sph {

constexpr uint32_t reverseBits(uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0F0F0F0Fu) | ((x & 0x0F0F0F0Fu) << 4);
  x = ((x >> 8) & 0x00FF00FFu) | ((x & 0x00FF00FFu) << 8);
  return (x >> 16) | (x << 16);
}

// Burley 2020, eq. for the improved Laine-Karras hash: each bit is flipped depending only on
// the bits below it (in reversed order: the digits above it in the fraction), i.e. an Owen scramble.
constexpr uint32_t laineKarras(uint32_t x, uint32_t seed) {
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return x;
}

constexpr uint32_t owenScramble(uint32_t x, uint32_t seed) {
  return reverseBits(laineKarras(reverseBits(x), seed));
}

// A 32-bit fraction as a double in [0, 1), with the 21 bits below its resolution filled from
// `low` (a hash), so values are not on a 2^-32 lattice and stay strictly below 1.
constexpr double fractionWithLowBits(uint32_t x, uint64_t low) {
  return (double(x) + double(low & 0x1FFFFF) * 0x1p-21) * 0x1p-32;
}

}  // namespace sph
