// The paper's low-discrepancy generator: Halton in bases 2 and 3 (u = radical inverse in base 2,
// v in base 3). The sequence starts at index 1, skipping index 0 = (0, 0), which every polar map
// sends to the pole. Stream (seed 0, stream 0) is the plain sequence (the paper's); any other
// (seed, stream) applies a hash-based Owen scramble (nested uniform digit permutations keyed by
// the digit prefix; Owen 1995, hashed as in pbrt-v4), so per-pixel streams are independent
// randomised QMC sequences that keep the stratification. Scrambled streams hold 2^32 points.
#include <cmath>

#include "samplers/generator.h"
#include "samplers/hash.h"
#include "samplers/owen.h"

namespace sph {
namespace {

constexpr double kOneMinusEps = 0x1.fffffffffffffp-1;

double radicalInverse(uint64_t a, unsigned base) {
  const double inv = 1.0 / base;
  double result = 0, scale = inv;
  while (a > 0) {
    result += double(a % base) * scale;
    a /= base;
    scale *= inv;
  }
  return result;
}

// Owen scrambling in base 3: the permutation applied to digit k depends on digits 0..k-1, so the
// whole digit tree is randomised. Digits are permuted one by one down to 3^-16 (deeper than any
// stream of < 43 M points can share a prefix) or the index's last digit, whichever is deeper; below
// that each index has a prefix of its own, its remaining permuted digits are i.i.d. uniform, and
// they are drawn at once as a hashed uniform tail (the same distribution as permuting every digit).
double owenRadicalInverse3(uint64_t a, uint64_t key) {
  static constexpr unsigned kPerm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  double result = 0, scale = 1.0 / 3;
  uint64_t prefix = key;
  for (int k = 0; a > 0 || k < 16; ++k) {
    const unsigned digit = unsigned(a % 3);
    a /= 3;
    const uint64_t h = mix64(prefix ^ (uint64_t(k) << 56));
    result += kPerm[h % 6][digit] * scale;
    scale *= 1.0 / 3;
    prefix = h + digit;  // the next digit's permutation depends on this one
  }
  // scale = 3^-(digits used + 1): the tail spans [0, 3 * scale).
  result += toUnit53(mix64(prefix ^ 0x7a11u)) * scale * 3;
  return std::fmin(result, kOneMinusEps);
}

class Halton final : public GeneratorImpl<Halton> {
 public:
  Halton(uint64_t seed, uint64_t stream)
      : scrambled_(seed != 0 || stream != 0), key_(hashWords({seed, stream, 0x4a1})) {}
  Point2 next() override {
    const uint64_t i = index_++;
    if (!scrambled_) return {radicalInverse(i, 2), radicalInverse(i, 3)};
    // Base 2: the radical inverse is the bit-reversed index, Owen-scrambled by Burley's hash
    // (streams are limited to 2^32 points).
    const uint32_t u = owenScramble(reverseBits(uint32_t(i)), uint32_t(key_));
    return {fractionWithLowBits(u, mix64(key_ ^ i)), owenRadicalInverse3(i, mix64(key_ + 1))};
  }

 private:
  bool scrambled_;
  uint64_t key_;
  uint64_t index_ = 1;
};
}  // namespace

std::unique_ptr<Generator> make_halton(uint64_t seed, uint64_t stream) {
  return std::make_unique<Halton>(seed, stream);
}
extern const GeneratorInfo info_halton{
    "halton",
    "Halton sequence, bases 2 and 3, from index 1 (infinite, state 8 bytes); (seed,stream)=(0,0) is the "
    "plain sequence, otherwise hash-based Owen scrambling keyed by the hash of (seed, stream)",
    true, make_halton};
}  // namespace sph
