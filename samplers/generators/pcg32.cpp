// PCG32 (O'Neill 2014, "PCG: a family of simple fast space-efficient statistically good
// algorithms"): 64-bit LCG state, XSH-RR output; the stream selects the LCG increment, so streams
// are distinct sequences, not offsets of one.
#include "samplers/generator.h"
#include "samplers/hash.h"

namespace sph {
namespace {
class Pcg32 final : public GeneratorImpl<Pcg32> {
 public:
  Pcg32(uint64_t seed, uint64_t stream) {
    inc_ = (mix64(stream ^ 0xda3e39cb94b95bdbull) << 1) | 1u;
    state_ = 0;
    step();
    state_ += mix64(seed);
    step();
  }
  Point2 next() override {
    const double u = unit();
    return {u, unit()};
  }

 private:
  uint32_t step() {
    const uint64_t old = state_;
    state_ = old * 6364136223846793005ull + inc_;
    const uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
    const uint32_t rot = uint32_t(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((-rot) & 31));
  }
  double unit() {
    const uint64_t hi = step(), lo = step();
    return toUnit53((hi << 32) | lo);
  }
  uint64_t state_, inc_;
};
}  // namespace

std::unique_ptr<Generator> make_pcg32(uint64_t seed, uint64_t stream) {
  return std::make_unique<Pcg32>(seed, stream);
}
extern const GeneratorInfo info_pcg32{
    "pcg32",
    "PCG32 XSH-RR (O'Neill 2014; period 2^64 per stream, 2^63 streams, state 16 bytes); stream picks the "
    "increment, seed the start state",
    false, make_pcg32};
}  // namespace sph
