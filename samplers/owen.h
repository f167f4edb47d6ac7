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

// reverseBits of the second Sobol' dimension (primitive polynomial x + 1; direction numbers
// v_0 = 2^31, v_k = v_{k-1} ^ (v_{k-1} >> 1)) at index j. The scrambles work on digit-reversed
// values, and reverseBits(sobolDim1(j)) is linear over GF(2) in j: four byte tables of
// reverseBits(v_k), four lookups instead of a loop over the bits and a bit reversal.
struct ReversedSobolDim1 {
  uint32_t t[4][256];
  constexpr ReversedSobolDim1() : t{} {
    uint32_t v[32] = {};
    v[0] = 0x80000000u;
    for (int k = 1; k < 32; ++k) v[k] = v[k - 1] ^ (v[k - 1] >> 1);
    for (int b = 0; b < 4; ++b)
      for (int x = 0; x < 256; ++x) {
        uint32_t r = 0;
        for (int m = 0; m < 8; ++m)
          if (x >> m & 1) r ^= reverseBits(v[8 * b + m]);
        t[b][x] = r;
      }
  }
  constexpr uint32_t operator()(uint32_t j) const {
    return t[0][j & 0xFF] ^ t[1][(j >> 8) & 0xFF] ^ t[2][(j >> 16) & 0xFF] ^ t[3][j >> 24];
  }
};
inline constexpr ReversedSobolDim1 kReversedSobolDim1;

// A 32-bit fraction as a double in [0, 1), with the 21 bits below its resolution filled from
// `low` (a hash), so values are not on a 2^-32 lattice and stay strictly below 1.
constexpr double fractionWithLowBits(uint32_t x, uint64_t low) {
  return (double(x) + double(low & 0x1FFFFF) * 0x1p-21) * 0x1p-32;
}

}  // namespace sph
