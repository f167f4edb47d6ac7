// RNG-2 of the paper: Mersenne Twister MT19937 (Matsumoto & Nishimura 1998), std::mt19937.
// Each coordinate takes two 32-bit outputs for a 53-bit double (as genrand_res53 does).
#include <random>

#include "samplers/generator.h"
#include "samplers/hash.h"

namespace sph {
namespace {
class Mt19937 final : public GeneratorImpl<Mt19937> {
 public:
  Mt19937(uint64_t seed, uint64_t stream) : seq_{hashWords({seed, stream, 0x319})}, engine_(seq_) {
    if (seed == 0 && stream == 0) engine_.seed(5489u);  // the standard's default seed
  }
  Point2 next() override {
    const double u = res53();
    return {u, res53()};
  }

 private:
  double res53() {
    const uint32_t a = engine_() >> 5, b = engine_() >> 6;
    return (a * 67108864.0 + b) * (1.0 / 9007199254740992.0);
  }
  SplitMixSeedSeq seq_;  // declared first: engine_ is constructed from it (one state fill, not two)
  std::mt19937 engine_;
};
}  // namespace

std::unique_ptr<Generator> make_mt19937(uint64_t seed, uint64_t stream) {
  return std::make_unique<Mt19937>(seed, stream);
}
extern const GeneratorInfo info_mt19937{
    "mt19937",
    "Mersenne Twister (std::mt19937, period 2^19937-1, state 2.5 KB); 53-bit doubles from two outputs; "
    "state filled by splitmix64 from the hash of (seed, stream), (0,0) = default seed 5489",
    false, make_mt19937};
}  // namespace sph
