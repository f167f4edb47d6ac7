// Weighted double sums of a zonal kernel over a point set on the unit sphere,
//   pairSum = sum_i sum_j w_i w_j k(x_i . x_j)   (all ordered pairs, i = j included),
// the building block of worst-case errors of quadrature rules and of energies such as Stolarsky's
// sum of distances. Same engine as discrepancy() (SIMD tiles, TBB, O(N) memory), and the same
// accuracy contract: within 1e-12 relative of pairSumReference.
//
// Numerics: k depends on t only through the chordal distance d = |x_i - x_j| = sqrt(2 - 2t),
// computed from the coordinate differences (no cancellation near t = 1). The diagonal is exact
// (K = 1, d = 0), the off-diagonal pairs are summed once (i < j) and doubled.
// - CuiFreeden, unit or all-equal weights c: c^2 * discrepancyKernelSum (the product algorithm).
// - CuiFreeden, general weights: (sum w)^2 - 4 sum_{i<j} w_i w_j ln(1 + d/2), per-pair ln(1 + d/2)
//   by a table-driven, division-free log1p (< 1 ulp with FMA; kernels.cpp).
// - Distance: 2 sum_{i<j} w_i w_j d.
// A row's terms are summed per SIMD lane, times w_i, into TwoSum-compensated tile sums; tiles and
// tasks are added in a fixed order, so the result does not depend on the thread count.
//
// pairSums evaluates several (kernel, weight vector) sums in one pass over the pairs: each pair's d
// and ln(1 + d/2) are computed once for all of them (up to 4 distinct non-constant weight vectors
// per pass; identical vectors are summed once, constant vectors ride along with the unit sums).
// pairSum is pairSums for one kernel and one vector.
#pragma once
#include <span>
#include <string_view>
#include <vector>

#include "discrepancy/discrepancy.h"
#include "samplers/vec3.h"

namespace sph {

enum class PairKernel {
  CuiFreeden,  // K(t) = 1 - 2 ln(1 + sqrt((1 - t)/2)), the kernel of D(N)
  Distance,    // |x - y| = sqrt(2 - 2t)
};

std::string_view toString(PairKernel k);

// sum_i sum_j w_i w_j k(x_i . x_j) of the renormalized points; empty weights mean all weights 1.
// Throws std::invalid_argument for an empty set, a non-finite or zero vector, a weight count other
// than the point count, a non-finite weight (messages name the index), or an unavailable kernel.
// opt.kernel chooses the SIMD target (Log1p: per-pair ln also for unit weights).
double pairSum(std::span<const Vec3> points, std::span<const double> weights, PairKernel k,
               const DiscrepancyOptions& opt = {});

// result[a][q] = pairSum(points, weights[q], kernels[a], opt), all in one pass over the pairs
// (more passes only for more than 4 distinct non-constant weight vectors). Same checks as pairSum.
std::vector<std::vector<double>> pairSums(std::span<const Vec3> points, std::span<const std::span<const double>> weights,
                                          std::span<const PairKernel> kernels, const DiscrepancyOptions& opt = {});

// Slow O(N^2) reference in long double over all N^2 ordered pairs (difference form, log1pl,
// Neumaier sum). For tests only. Same input checks.
long double pairSumReference(std::span<const Vec3> points, std::span<const double> weights, PairKernel k);

}  // namespace sph
