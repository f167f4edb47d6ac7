// A generator produces 2-D points in [0,1)^2: the (u, v) pairs that a method maps onto the sphere.
// Each instance is one independent stream, selected by (seed, stream); the renderer derives the
// stream from (pixel, dimension), so results do not depend on thread scheduling.
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include "samplers/vec3.h"

namespace sph {

class Generator {
 public:
  virtual ~Generator() = default;
  // The next point of the stream, both coordinates in [0, 1).
  virtual Point2 next() = 0;
  // The next out.size() points; one virtual call per set instead of one per point.
  virtual void fill(std::span<Point2> out) = 0;
};

// Base of a concrete (final) generator: its fill() loops over its own next(), which the compiler
// can then inline.
template <class Derived>
class GeneratorImpl : public Generator {
 public:
  void fill(std::span<Point2> out) final {
    Derived& self = static_cast<Derived&>(*this);
    for (Point2& p : out) p = self.Derived::next();
  }
};

// Static facts about a generator kind, shown by `--list` and in docs.
struct GeneratorInfo {
  std::string_view name;
  std::string_view summary;  // what it is, period, state size, seeding
  bool quasiRandom;          // low-discrepancy sequence rather than pseudo-random
  std::unique_ptr<Generator> (*make)(uint64_t seed, uint64_t stream);
};

}  // namespace sph
