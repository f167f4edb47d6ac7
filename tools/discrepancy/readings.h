// Readings of the paper (Penzov et al.): alternative constructions of its point sets, used only to
// investigate which one reproduces which column of its Figure 2. These are hypotheses about what
// the authors' code did, clearly labelled; the sampler library (samplers/) holds the consistent
// methods.
#pragma once
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "samplers/vec3.h"

namespace sph::readings {

struct Reading {
  std::string id;           // e.g. "systematic/t2=1/N"
  std::string paperMethod;  // the Figure-2 block it is compared with
  std::string description;  // what the reading assumes
  // Point set of n points (the paper's N) from generator `rng`, seed `seed` (stream 0).
  std::function<std::vector<Vec3>(std::string_view rng, int n, uint64_t seed)> make;
};

// All readings, grouped by paper method in Figure-2 order.
const std::vector<Reading>& allReadings();

// The reading tools/discrepancy/findings.md finds to reproduce the paper's column of a Figure-2
// method whose library version is far from it (cosine: hemisphere-only points under the sphere
// kernel; systematic, stratified: the indexed arrays), with why the library differs; nullptr for
// the other methods.
struct ReproducingReading {
  const Reading* reading;
  std::string what;  // the reading in one sentence
  std::string why;   // why the library's method gives other values
};
std::optional<ReproducingReading> reproducingReading(std::string_view paperMethod);

}  // namespace sph::readings
