// The paper's low-discrepancy generator: Halton in bases 2 and 3 (u = radical inverse in base 2,
// v in base 3). The sequence starts at index 1, skipping index 0 = (0, 0), which every polar map
// sends to the pole. Stream (seed 0, stream 0) is the plain sequence (the paper's); any other
// (seed, stream) applies a hash-based Owen scramble (nested uniform digit permutations keyed by
// the digit prefix; Owen 1995, hashed as in pbrt-v4), so per-pixel streams are independent
// randomised QMC sequences that keep the stratification.
#include <cmath>

#include "samplers/generator.h"
#include "samplers/hash.h"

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

// Owen scrambling: the permutation applied to digit k depends on digits 0..k-1, so the whole
// digit tree is randomised. Digits are permuted one by one down to the resolution where indices
// of one stream could still share a prefix (2^24 points in base 2, 3^16 in base 3) or the index's
// last digit, whichever is deeper; below that each index has a prefix of its own, its remaining
// permuted digits are i.i.d. uniform, and they are drawn at once as a hashed uniform tail (same
// distribution as scrambling every digit, about half the work).
double owenRadicalInverse(uint64_t a, unsigned base, uint64_t key) {
  const double inv = 1.0 / base;
  double result = 0, scale = inv;
  uint64_t prefix = key;
  const int minDigits = base == 2 ? 24 : 16;
  for (int k = 0; a > 0 || k < minDigits; ++k) {
    const unsigned digit = unsigned(a % base);
    a /= base;
    const uint64_t h = mix64(prefix ^ (uint64_t(k) << 56));
    unsigned permuted;
    if (base == 2) {
      permuted = digit ^ unsigned(h & 1);
    } else {  // base 3: one of the 6 permutations of {0, 1, 2}
      static constexpr unsigned kPerm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                               {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
      permuted = kPerm[h % 6][digit];
    }
    result += permuted * scale;
    scale *= inv;
    prefix = mix64(prefix * 31 + digit + 1);
  }
  // scale = base^-(digits used): the tail is uniform on [0, scale).
  result += toUnit53(mix64(prefix ^ 0x7a11u)) * scale * base;
  return std::fmin(result, kOneMinusEps);
}

class Halton final : public Generator {
 public:
  Halton(uint64_t seed, uint64_t stream)
      : scrambled_(seed != 0 || stream != 0), key_(hashWords({seed, stream, 0x4a1})) {}
  Point2 next() override {
    const uint64_t i = index_++;
    if (!scrambled_) return {radicalInverse(i, 2), radicalInverse(i, 3)};
    return {owenRadicalInverse(i, 2, key_), owenRadicalInverse(i, 3, mix64(key_ + 1))};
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
