// RNG-1 of the paper: a lagged Fibonacci generator, Boost.Random's lagged_fibonacci607
// (x_n = x_{n-273} + x_{n-607} mod 1 on 48-bit doubles; period ~2^32000; state 607 doubles).
#include <boost/random/lagged_fibonacci.hpp>

#include "samplers/generator.h"
#include "samplers/hash.h"

namespace sph {
namespace {
class Lfg final : public GeneratorImpl<Lfg> {
 public:
  Lfg(uint64_t seed, uint64_t stream) {
    // (0, 0) keeps Boost's default seeding, so the stream is "the generator as shipped". Others
    // fill the 607 lags from a splitmix64 stream (Boost's seed(uint32) runs a minstd generator
    // over them: ~25 us per engine and only 2^32 distinct streams).
    if (seed != 0 || stream != 0) {
      SplitMixSeedSeq seq{hashWords({seed, stream, 0x1f6})};
      engine_.seed(seq);
    }
  }
  Point2 next() override {
    const double u = engine_();
    return {u, engine_()};
  }

 private:
  boost::random::lagged_fibonacci607 engine_;
};
}  // namespace

std::unique_ptr<Generator> make_lfg(uint64_t seed, uint64_t stream) {
  return std::make_unique<Lfg>(seed, stream);
}
extern const GeneratorInfo info_lfg{
    "lfg",
    "lagged Fibonacci (Boost.Random lagged_fibonacci607: lags 273/607, 48-bit doubles, period ~2^32000, "
    "state 4.9 KB); lags filled by splitmix64 from the hash of (seed, stream), (0,0) = Boost default",
    false, make_lfg};
}  // namespace sph
