// Generalized discrepancy D(N) of a point set on the unit sphere (Cui & Freeden, SIAM J. Sci. Comput.
// 18(2):595-609, 1997; the form used by Penzov et al.):
//   D(N) = 1/(2N sqrt(pi)) * [ sum_{i,j} K(P_i . P_j) ]^{1/2},  K(t) = 1 - 2 ln(1 + sqrt((1 - t)/2)).
//
// Numerics (error budget):
// - sqrt((1 - t)/2) is evaluated as |P_i - P_j| / 2 (no cancellation, exact 0 on the diagonal);
// - the diagonal contributes exactly N, the off-diagonal part is 2 * sum_{i<j};
// - sum_{i<j} ln(1 + d_ij/2) is taken as ln of products of (1 + d_ij/2) over runs of at most 64
//   factors per SIMD lane, each product split exactly into 2^e * m (m in [1,2)); the exponents are
//   summed as integers (exact), the ln m with TwoSum-compensated vector sums, and the final
//   N^2 - 4 (E ln 2 + sum ln m) is formed in double-double, then clamped to >= 0.
//   One rounding per factor and per product (~1.1e-16 each) replaces the per-pair log1p rounding;
//   the per-pair log1p kernel is kept (Log1p) for comparison and is about 2.5x slower.
// - Conditioning: S is N^2 minus nearly as much, so its relative error grows with N for well-spread
//   sets. The points are renormalized in double; a mean error e of |P|^2 - 1 stretches every
//   distance alike and moves S by about -0.39 e N^2 (uniform sets). Against the long-double
//   reference (renormalized in long double) D agrees to <= 1e-12 relative up to N ~ 1100 (tests);
//   measured on spherical Fibonacci sets, the relative error of S is 3.3e-12 at N = 4096 and
//   2.4e-11 at N = 12288 (D: half of that; the same for the product and the log1p kernel).
// The SIMD kernels are one Google Highway source (kernels.cpp) compiled for SSE4, AVX2 and AVX-512
// and chosen at run time; ln and log1p are Highway's (hwy/contrib/math, <= 4 ulp).
// Inputs are renormalized to unit length; empty sets, zero vectors and non-finite coordinates are
// rejected with std::invalid_argument. Memory is O(N) (one padded SoA copy of the points).
#pragma once
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "samplers/vec3.h"

namespace sph {

enum class DiscrepancyKernel {
  Auto,    // the best SIMD target of the running CPU (Highway dynamic dispatch)
  Scalar,  // portable C++ (same product algorithm), always available
  Sse4,    // one SIMD target, for tests and benchmarks: 2 lanes
  Avx2,    // 4 lanes (AVX2 + FMA)
  Avx512,  // 8 lanes (AVX-512F)
  Log1p,   // best SIMD target with log1p on every pair (slower; for comparison only)
};

std::string_view toString(DiscrepancyKernel k);
// Accepts auto, scalar, sse4, avx2, avx512, log1p; throws std::invalid_argument otherwise.
DiscrepancyKernel parseDiscrepancyKernel(std::string_view s);
// Compiled in and supported by the running CPU. Auto, Log1p and Scalar are always available.
bool kernelAvailable(DiscrepancyKernel k);
// The kernel with the SIMD target it runs on here, e.g. "auto (AVX3)" or "avx2 (AVX2)".
std::string kernelDescription(DiscrepancyKernel k);

struct DiscrepancyOptions {
  DiscrepancyKernel kernel = DiscrepancyKernel::Auto;
  bool parallel = true;  // TBB over row blocks; the result does not depend on the thread count
};

// The kernel sum S = sum_{i,j} K(P_i . P_j) of the renormalized points, clamped to >= 0.
// Throws std::invalid_argument for an empty set, a non-finite or zero vector (message names the
// index), or a kernel that is not available.
double discrepancyKernelSum(std::span<const Vec3> points, const DiscrepancyOptions& opt = {});

// Row-block entry points (distributed evaluation, mpi/). discrepancyKernelSum splits the pair sum
// into discrepancyRowTasks(N) tasks of about equal size, each summed into its own accumulator, and
// adds the accumulators in task order. Computing tasks [begin, end) anywhere and combining all
// tasks' accumulators in task order gives discrepancyKernelSum's value bit for bit.
struct DiscrepancyPartial {
  double sum = 0, comp = 0;  // sum of ln(mantissa) as an unevaluated pair
  long long expSum = 0;      // sum of the binary exponents of the products
};
size_t discrepancyRowTasks(size_t n);
// Same input checks as discrepancyKernelSum; throws std::invalid_argument if begin > end or end
// exceeds discrepancyRowTasks(N).
std::vector<DiscrepancyPartial> discrepancyRowPartials(std::span<const Vec3> points, size_t begin, size_t end,
                                                       const DiscrepancyOptions& opt = {});
// S from the accumulators of all tasks (in task order) of an n-point set.
double discrepancyCombine(std::span<const DiscrepancyPartial> tasks, size_t n);

// D(N) = sqrt(S / N^2) / (2 sqrt(pi)).
double discrepancy(std::span<const Vec3> points, const DiscrepancyOptions& opt = {});

// Slow O(N^2) reference in long double (all N^2 terms, difference form, log1pl, Neumaier sum).
// For tests only.
long double discrepancyReference(std::span<const Vec3> points);

// Plain scalar double loop over all N^2 terms (difference form, std::log1p, naive sum): the
// baseline the benchmark measures the engine against. Same input checks.
double discrepancyPlainLoop(std::span<const Vec3> points);

// 1/(2 sqrt(pi)): D of N copies of one point, for every N.
inline constexpr double kDiscrepancyOnePoint = 0.28209479177387814;
// sqrt(E[D^2]) = 1/(2 sqrt(pi N)) for N iid uniform points on the sphere.
double discrepancyIid(double n);

}  // namespace sph
