// The two exact identities, as Monte Carlo experiments over random integrands.
//
// GP: f = sum_{n<=L} sum_m xi_nm sqrt(lambda_n) Y_nm with xi_nm iid N(0,1), lambda_0 = 4 pi,
// lambda_n = 4 pi / ((2n+1) n (n+1)) (Y_nm real, orthonormal on the unnormalized sphere), so that
// Cov(f(x), f(y)) = Kt_L(x.y) = 1 + sum_{n=1}^{L} P_n(x.y) / (n(n+1)), the degree-L truncation of
// Kt = 1 + K. For a fixed rule the error Q(f) - int f dmu is N(0, wce_L^2), wce_L the worst-case
// error in the space of Kt_L; the mean of M squared errors over wce_L^2 is 1 with standard error
// sqrt(2/M) (chi-square with M degrees of freedom).
//
// Caps: for a uniform centre c and a uniform height t in [-1, 1], E[(Q(1_C) - mu(C))^2] = D_cap^2/2.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "discrepancy/potentials.h"
#include "samplers/vec3.h"

namespace sph::quad {

// Real spherical harmonics Y_nm(x), n <= L, at index n^2 + n + m (m = -n..n); ((L+1)^2 values),
// orthonormal on the unnormalized sphere, by the standard normalized three-term recurrences.
class HarmonicBasis {
 public:
  explicit HarmonicBasis(int L);
  int degree() const { return L_; }
  size_t size() const { return size_t(L_ + 1) * (L_ + 1); }
  void eval(Vec3 x, double* out) const;

 private:
  int L_;
  std::vector<double> a_, b_, mm_;  // recurrence coefficients a_nm, b_nm (index n^2+n+m), P_m^m factors
};

// e_nm = sum_i w_i Y_nm(x_i) - int Y_nm dmu, for n <= L.
std::vector<double> harmonicErrors(std::span<const Vec3> pts, std::span<const double> w, disc::Measure mu, int L);
// The same for several (weights, measure) pairs, the harmonics evaluated once per point.
std::vector<std::vector<double>> harmonicErrors(std::span<const Vec3> pts, std::span<const std::vector<double>> ws,
                                                std::span<const disc::Measure> mus, int L);
// wce_L^2 = sum_n lambda_n sum_m e_nm^2 (spectral form).
double truncatedWce2Spectral(std::span<const double> e, int L);
// wce_L^2 by the kernel form with Kt_L on both sides: O(N^2 L) pair sum, potentials
// 1 + sum_n c_n P_n(z)/(n(n+1)) and constant 1 + sum_n c_n^2/(n(n+1)).
double truncatedWce2Kernel(std::span<const Vec3> pts, std::span<const double> w, disc::Measure mu, int L);

struct GpResult {
  int L = 0, M = 0;
  double mse = 0;      // mean of the M squared errors
  double wce2 = 0;     // wce_L^2 (spectral form)
  double ratio = 0;    // mse / wce2
  double ratioSe = 0;  // sqrt(2/M)
};
// Errors of M random functions from the (pts, w, mu) harmonic errors.
GpResult gpExperiment(std::span<const double> e, int L, int M, uint64_t seed);

struct CapResult {
  int M = 0;
  double mse = 0;
  double mseSe = 0;   // sample standard deviation of the squared errors / sqrt(M)
  double dcap2 = 0;   // D_cap^2 (Stolarsky form)
  double ratio = 0;   // mse / (D_cap^2 / 2)
  double ratioSe = 0;
};
struct RandomCap {
  Vec3 c;
  double t = 0;
};
std::vector<RandomCap> randomCaps(int M, uint64_t seed);
// mu(C) for each cap (the expensive part against hemisphere/cosine; independent of the points).
std::vector<double> capMeasures(std::span<const RandomCap> caps, disc::Measure mu);
// sum_i w_v,i [x_i in C_k] for every weight vector v and cap k (result[v][k]), all vectors in one
// sweep over the points per cap (sums in point order).
std::vector<std::vector<double>> capWeightSums(std::span<const Vec3> pts, std::span<const std::vector<double>> ws,
                                               std::span<const RandomCap> caps);
// Errors Q(1_C) - mu(C) of the rule for each cap.
std::vector<double> capErrors(std::span<const Vec3> pts, std::span<const double> w, std::span<const RandomCap> caps,
                              std::span<const double> exact);
CapResult capExperiment(std::span<const Vec3> pts, std::span<const double> w, disc::Measure mu, int M, uint64_t seed);

}  // namespace sph::quad
