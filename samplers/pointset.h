// Point sets as in the paper's experiment: N directions from a method fed by a generator.
#pragma once
#include <cstdint>
#include <string_view>
#include <vector>

#include "samplers/method.h"
#include "samplers/generator.h"

namespace sph {

// N points of `method` fed by the first N points of `gen` (slot offset 0; see Fill in method.h).
// Throws std::invalid_argument if n < 1 or n is not a full set for the method (message states
// the valid sizes).
std::vector<Vec3> generatePoints(const Method& method, Generator& gen, int n, Domain d,
                                 Fill fill = Fill::Independent);

// Same by names, with the generator stream (seed, stream 0).
std::vector<Vec3> generatePoints(std::string_view method, std::string_view rng, int n, uint64_t seed,
                                 Domain d, Fill fill = Fill::Independent);

}  // namespace sph
