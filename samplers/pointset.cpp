#include "samplers/pointset.h"

#include <stdexcept>
#include <string>

#include "samplers/registry.h"

namespace sph {

std::vector<Vec3> generatePoints(const Method& method, Generator& gen, int n, Domain d, Fill fill) {
  if (n < 1 || !method.fullSet(d, n))
    throw std::invalid_argument(std::string(method.name()) + " on the " + std::string(toString(d)) + ": N = " +
                                std::to_string(n) + " is not valid; needs " + method.validSizes(d));
  std::vector<Point2> pts(static_cast<size_t>(n));
  gen.fill(pts);
  std::vector<Vec3> out(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) out[size_t(i)] = method.setSample(i, n, d, pts, 0, fill);
  return out;
}

std::vector<Vec3> generatePoints(std::string_view method, std::string_view rng, int n, uint64_t seed, Domain d,
                                 Fill fill) {
  const Method& m = findMethod(method);
  auto gen = makeGenerator(rng, seed, 0);
  return generatePoints(m, *gen, n, d, fill);
}

}  // namespace sph
