// Sobol' (0,2)-sequence in 2-D (dimension 0 = van der Corput, dimension 1 = Sobol's second
// dimension, primitive polynomial x + 1) with hash-based nested uniform (Owen) scrambling,
// Burley 2020, "Practical Hash-based Owen Scrambling", JCGT 9(4). Every (seed, stream) is an
// independent scramble; the index starts at 0 (scrambling moves point 0 off the corner).
#include "samplers/generator.h"
#include "samplers/hash.h"
#include "samplers/owen.h"

namespace sph {
namespace {

class SobolOwen final : public GeneratorImpl<SobolOwen> {
 public:
  SobolOwen(uint64_t seed, uint64_t stream) {
    const uint64_t h = hashWords({seed, stream, 0x50b});
    seed0_ = uint32_t(h), seed1_ = uint32_t(h >> 32);
  }
  Point2 next() override {
    const uint32_t i = index_++;
    // owenScramble(v) = reverseBits(laineKarras(reverseBits(v))): the van der Corput value
    // reverseBits(i) needs no reversal at all, the second dimension comes reversed from its table.
    const uint32_t x = reverseBits(laineKarras(i, seed0_));
    const uint32_t y = reverseBits(laineKarras(kReversedSobolDim1(i), seed1_));
    const uint64_t low = mix64((uint64_t(seed0_) << 32) ^ i);
    return {fractionWithLowBits(x, low), fractionWithLowBits(y, low >> 21)};
  }

 private:
  uint32_t seed0_, seed1_;
  uint32_t index_ = 0;
};
}  // namespace

std::unique_ptr<Generator> make_sobol_owen(uint64_t seed, uint64_t stream) {
  return std::make_unique<SobolOwen>(seed, stream);
}
extern const GeneratorInfo info_sobol_owen{
    "sobol-owen",
    "2-D Sobol' (0,2)-sequence with hash-based Owen scrambling (Burley 2020); period 2^32 points, state 12 "
    "bytes; seed/stream hashed to the two scramble seeds",
    true, make_sobol_owen};
}  // namespace sph
