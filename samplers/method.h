// A method maps uniform (u, v) points onto the sphere or the upper hemisphere (z >= 0).
//
// Every method deals an N-sample set over `slots(domain, n)` equal-probability slots; slotOf()
// says which slot sample i takes. A slot belongs to one cell (the paper's sub-domains: a
// spherical triangle, quadrangle, grid cell or hemisphere). With the slot offset drawn uniformly
// (as the renderer does) every sample is marginally distributed with density pdf(), whatever N
// is, so an estimator that divides by pdf() is unbiased; when N is a multiple of slots() and
// offset = 0 the set is the paper's point set.
//
// Two fills say which generator point a sample uses:
//  - Independent (default): sample i uses point i, and consecutive runs of samples share a slot
//    (slot = floor(i * slots / n)), so each cell receives a contiguous run of the sequence. Dealing
//    points round-robin instead would give cell c only the indices i = c mod slots, which for a
//    Halton or Sobol' sequence fixes their leading digits and confines the cell to a sub-box.
//  - Symmetric: the paper's parallel scheme, "sample only one sub-domain and calculate the
//    symmetric points": sample i takes slot i mod slots and point i / slots, so each generator
//    point is copied into every cell (and, for the cosine family on the sphere, mirrored).
#pragma once
#include <algorithm>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "samplers/vec3.h"

namespace sph {

enum class Domain { Sphere, Hemisphere };
std::string_view toString(Domain d);
Domain parseDomain(std::string_view s);  // "sphere" | "hemisphere"; throws std::invalid_argument

enum class Fill { Independent, Symmetric };
std::string_view toString(Fill f);
Fill parseFill(std::string_view s);  // "independent" | "symmetric"; throws std::invalid_argument

struct SlotUv {
  int slot = 0;
  Point2 uv;
};

class Method {
 public:
  virtual ~Method() = default;
  virtual std::string_view name() const = 0;
  virtual std::string_view summary() const = 0;

  // Number of equal-probability slots of an n-sample set (n >= 1).
  virtual int slots(Domain d, int n) const = 0;
  // Number of distinct cells, and the cell a slot lies in (several slots may share a cell).
  virtual int cells(Domain d, int n) const { return slots(d, n); }
  virtual int cellOfSlot(int slot, Domain d, int n) const {
    (void)d, (void)n;
    return slot;
  }
  // Whether direction w lies in the closed cell (boundaries count for both neighbours).
  virtual bool inCell(int cell, Vec3 w, Domain d, int n) const = 0;

  // Direction of slot `slot` for (u, v) in [0,1]^2; always a unit vector in the domain.
  virtual Vec3 map(int slot, Point2 uv, Domain d, int n) const = 0;

  // The slot of sample i (0 <= i < n) of an n-sample set.
  virtual int slotOf(int i, int n, Domain d, int slotOffset, Fill fill) const {
    const int s = slots(d, n);
    const int base = fill == Fill::Symmetric ? i % s : int(int64_t(i) * s / n);
    return (base + slotOffset) % s;
  }
  // Sample i of an n-sample set, given the set's n generator points `pts` (pts.size() >= n).
  // The default uses the point the fill names in slot slotOf(i, ...); methods that share or
  // combine points (systematic, stratified, Fibonacci) override it.
  virtual Vec3 setSample(int i, int n, Domain d, std::span<const Point2> pts, int slotOffset, Fill fill) const {
    const int slot = slotOf(i, n, d, slotOffset, fill);
    return map(slot, pts[fill == Fill::Symmetric ? i / slots(d, n) : i], d, n);
  }
  Vec3 setSample(int i, int n, Domain d, std::span<const Point2> pts, int slotOffset) const {
    return setSample(i, n, d, pts, slotOffset, Fill::Independent);
  }

  // Density w.r.t. solid angle of one sample of a set (marginal over its random slot).
  // Exact: the paper's maps are not equal-area, so this is their inverse Jacobian.
  virtual double pdf(Vec3 w, Domain d) const = 0;

  // Inverse of map(): the slot (first of the cell's slots) and (u, v) that map to w, if the map
  // is invertible there. Points where the map is many-to-one (poles of polar maps) return some
  // preimage.
  virtual std::optional<SlotUv> invert(Vec3 w, Domain d, int n) const {
    (void)w, (void)d, (void)n;
    return std::nullopt;
  }

  // pdf() is constant over the domain (the map is equal-area).
  virtual bool uniform() const = 0;

  // Whether an n-point set fills every slot equally (n a multiple of slots); the paper's
  // experiment (generatePoints) requires it, the renderer does not.
  bool fullSet(Domain d, int n) const { return n >= 1 && n % slots(d, n) == 0; }
  // The smallest full-set size >= max(n, 1) (searched up to n + 100000), or 0 if there is none:
  // what to score when a renderer's spp is not itself a full set.
  int smallestFullSet(Domain d, int n) const {
    for (int c = std::max(n, 1); c <= std::max(n, 1) + 100000; ++c)
      if (fullSet(d, c)) return c;
    return 0;
  }
  // Human-readable rule for valid set sizes, for error messages.
  virtual std::string validSizes(Domain d) const;
};

}  // namespace sph
