// RNG-3 of the paper: the POSIX drand48 family. erand48 takes its 48-bit state explicitly,
// so every stream is independent and thread-safe (drand48 itself shares one global state).
#include <stdlib.h>

#include "samplers/generator.h"
#include "samplers/hash.h"

namespace sph {
namespace {
class Drand48 final : public GeneratorImpl<Drand48> {
 public:
  Drand48(uint64_t seed, uint64_t stream) {
    // (0,0): drand48's initial state before any srand48 call, X0 = 0x1234ABCD330E.
    uint64_t x = 0x1234ABCD330Eull;
    if (seed != 0 || stream != 0) x = hashWords({seed, stream, 0x48}) & 0xFFFFFFFFFFFFull;
    state_[0] = uint16_t(x), state_[1] = uint16_t(x >> 16), state_[2] = uint16_t(x >> 32);
  }
  Point2 next() override {
    const double u = erand48(state_);
    return {u, erand48(state_)};
  }

 private:
  unsigned short state_[3];
};
}  // namespace

std::unique_ptr<Generator> make_drand48(uint64_t seed, uint64_t stream) {
  return std::make_unique<Drand48>(seed, stream);
}
extern const GeneratorInfo info_drand48{
    "drand48",
    "POSIX drand48 LCG (a = 0x5DEECE66D, c = 11, mod 2^48; period 2^48, state 6 bytes) via erand48 with "
    "explicit state; seed/stream hashed to the 48-bit state, (0,0) = drand48's unseeded state",
    false, make_drand48};
}  // namespace sph
