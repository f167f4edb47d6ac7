// Code shared by the drivers (discrepancy.cpp, pair_sum.cpp): double-double arithmetic, input
// checks and the padded structure-of-arrays copy the kernels read.
#pragma once
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "discrepancy/discrepancy.h"
#include "discrepancy/kernels.h"
#include "samplers/vec3.h"

namespace sph::detail {

// Double-double value hi + lo, with exact error-free transformations.
struct DD {
  double hi = 0, lo = 0;
};
inline void twoSum(double a, double b, double& s, double& e) {
  s = a + b;
  const double bp = s - a;
  e = (a - (s - bp)) + (b - bp);
}
inline DD add(DD a, DD b) {
  double s, e;
  twoSum(a.hi, b.hi, s, e);
  e += a.lo + b.lo;
  DD r;
  twoSum(s, e, r.hi, r.lo);
  return r;
}
inline DD mulExact(double a, double b) { return {a * b, std::fma(a, b, -(a * b))}; }
// (a.hi + a.lo) * (b.hi + b.lo) to ~1e-32 relative.
inline DD mul(DD a, DD b) {
  DD p = mulExact(a.hi, b.hi);
  p.lo += a.hi * b.lo + a.lo * b.hi;
  DD r;
  twoSum(p.hi, p.lo, r.hi, r.lo);
  return r;
}
inline double value(DD a) { return a.hi + a.lo; }

// ln 2 = kLn2 + kLn2Lo to ~1e-33.
inline constexpr double kLn2 = 0x1.62e42fefa39efp-1;
inline constexpr double kLn2Lo = 2.3190468138462996e-17;

// Validated, renormalized SoA copy with kDiscPad zero values after the n points.
struct Soa {
  std::vector<double> x, y, z;
  DiscPoints view() const {
    return {x.data(), y.data(), z.data(), static_cast<int>(x.size()) - kDiscPad};
  }
};

// Long-double unit vectors for the reference sums; the same input checks as normalizedSoa (empty
// set, non-finite coordinate, zero vector; the message names the index).
struct SoaLong {
  std::vector<long double> x, y, z;
};
SoaLong normalizedLong(std::span<const Vec3> pts);

// Throws std::invalid_argument for an empty set, more than 50,000,000 points, a non-finite
// coordinate or a zero vector (the message names the index).
Soa normalizedSoa(std::span<const Vec3> pts);

// The tile function of a kernel for a job; throws std::invalid_argument if the kernel is not
// available on this build/CPU.
DiscTileFn tileFor(DiscrepancyKernel k, TileJob job);

// L = sum_{i<j} ln(1 + |P_i - P_j|/2) in double-double, by the product algorithm (or per pair with
// DiscrepancyKernel::Log1p).
DD productLogSum(const Soa& s, const DiscrepancyOptions& opt);
// L = E ln 2 + sum ln m from the product algorithm's accumulator (expSum = 0: a plain ln sum).
DD logSumOf(const DiscAcc& a);

}  // namespace sph::detail
