// Worst-case error of a sphere quadrature rule Q(f) = sum_i w_i f(x_i) for int f dmu, in the
// reproducing-kernel space of Kt = 1 + K (K the Cui-Freeden kernel, so constants are in the space):
//   wce^2 = sum_i sum_j w_i w_j Kt(x_i.x_j) - 2 sum_i w_i int Kt(x_i.y) dmu(y) + int int Kt dmu dmu
//         = (W - 1)^2 + [sum sum w_i w_j K - 2 sum w_i U_K(z_i) + C_K],   W = sum_i w_i.
// (The split keeps the constant part exact.) For mu the sphere and w_i = 1/N, wce = sqrt(4 pi) D(N)
// with D the paper's discrepancy; D_mu := wce / sqrt(4 pi) is reported on the same scale for every
// measure (D_sphere = D(N), D_hemi, D_cos).
//
// Weights: equal (w_i = 1/N) or importance (w_i = rho_mu(x_i) / (N p(x_i)), p the method's exact
// density w.r.t. solid angle and rho_mu the measure's, so that sum w_i f(x_i) is the estimator a
// renderer forms for int f dmu).
#pragma once
#include <span>
#include <string>
#include <vector>

#include "discrepancy/potentials.h"
#include "samplers/method.h"
#include "samplers/vec3.h"

namespace sph::disc {

// Throws std::invalid_argument naming the 0-based index of the first point that is not finite or
// not a unit vector (| |x| - 1 | > 1e-9).
void checkUnitPoints(std::span<const Vec3> pts);

std::vector<double> equalWeights(size_t n);
// w_i = rho_mu(x_i) / (N p(x_i)) with p = method.pdf(., domain). Throws std::invalid_argument if the
// domain does not cover mu's support (sphere measure, hemisphere domain) or if a point has
// p(x_i) = 0 (it cannot come from the method; the message names its index).
std::vector<double> pdfWeights(std::span<const Vec3> pts, Measure mu, const Method& method, Domain domain);

// sum_i sum_j w_i w_j k(x_i.x_j) for a base kernel and each weight vector of `ws`, in the
// difference form (sqrt((1-t)/2) = |x_i - x_j|/2). This is the one place that chooses the O(N^2)
// engine: sph::pairSums of the discrepancy engine (discrepancy/pair_sum.h), one pass over the pairs
// for all vectors; equal weights with the Cui-Freeden kernel take the exact D(N) product algorithm.
std::vector<double> pairSums(std::span<const Vec3> pts, std::span<const std::vector<double>> ws, BaseKernel k);
double pairSum(std::span<const Vec3> pts, std::span<const double> w, BaseKernel k);
// Both base kernels for every vector of `ws`. Fused: one pass over the pairs for everything (each
// pair's distance and log computed once). Separate: one pass per kernel and distinct vector (the
// same tiles; the baseline of bench/quadrature/study_time.sh).
enum class PairPasses { Fused, Separate };
struct KernelPairSums {
  std::vector<double> cuiFreeden, distance;  // [q]
};
KernelPairSums pairSumsBothKernels(std::span<const Vec3> pts, std::span<const std::vector<double>> ws,
                                   PairPasses passes = PairPasses::Fused);
// Long-double reference (log1pl, Neumaier sum over all N^2 terms). For tests.
long double pairSumReference(std::span<const Vec3> pts, std::span<const double> w, BaseKernel k);

// The three parts of a kernel's squared error for (pts, w, mu), given the pair sum.
struct KernelTerms {
  double weightSum = 0;  // W
  double pair = 0;       // sum sum w_i w_j k
  double potential = 0;  // sum w_i U_k(z_i)
  double constant = 0;   // int int k dmu dmu
};
KernelTerms kernelTerms(std::span<const Vec3> pts, std::span<const double> w, Measure mu, BaseKernel k, double pair);

struct WorstCase {
  double wce2 = 0;  // clamped to >= 0
  double wce = 0;
  double D = 0;     // wce / sqrt(4 pi)
  KernelTerms terms;
};
WorstCase worstCaseFromTerms(const KernelTerms& t);
WorstCase worstCase(std::span<const Vec3> pts, std::span<const double> w, Measure mu);

}  // namespace sph::disc
