// Statistics of the fade study: Spearman rank correlation (ties get their average rank) and the
// law-of-total-variance split of a pixel's error into the part the direction sets control and
// the part of the other dimensions.
//
// A pixel value X depends on the direction sets S (render --seed) and on the path sampler's
// numbers T (render --path-seed: pixel jitter, light choice and point, Russian roulette). For an
// unbiased estimator
//   MSE = Var(X) = E_S[Var(X | S)] + Var_S(E[X | S]),
// the first term coming from the dimensions S does not control, the second from S. On a grid of
// renders X_st (A direction seeds s times B path seeds t, all independent) the unbiased
// estimates are (two-way random-effects ANOVA, conditioning on S):
//   other  = (1/A) sum_s (1/(B-1)) sum_t (X_st - m_s)^2                    (E = E_S[Var(X|S)])
//   sphere = (1/(A-1)) sum_s (m_s - m)^2 - other / B                       (E = Var_S(E[X|S]))
// with m_s the mean over t and m the grand mean (the row means' variance contains Var(X|S)/B).
#pragma once
#include <cstddef>
#include <span>
#include <vector>

namespace sph::fade {

// Ranks 1..n of x, ties sharing the mean of their ranks.
std::vector<double> averageRanks(std::span<const double> x);
// Pearson correlation of the average ranks; NaN if fewer than 3 values or one side is constant
// (sizes must agree: std::invalid_argument otherwise).
double spearman(std::span<const double> x, std::span<const double> y);

// The two parts for one scalar, from x[s * B + t] (A >= 2, B >= 2; std::invalid_argument else).
struct VarianceParts {
  double sphere = 0;  // Var_S(E[X | S]) estimate (can be negative by noise)
  double other = 0;   // E_S[Var(X | S)] estimate
  double total() const { return sphere + other; }
};
VarianceParts decompose(std::span<const double> x, int A, int B);

// Mean over many scalars (pixels, channels) of the parts and of the squared error against a
// reference, each an unbiased estimate for its scalar, so the means are unbiased for the image.
class ImageErrors {
 public:
  ImageErrors(int A, int B) : A_(A), B_(B) {}
  // One scalar: its grid x[s * B + t], the reference value and the reference's own error
  // variance (0 if exact); the reference's variance is subtracted from the squared error.
  void add(std::span<const double> x, double reference, double referenceVariance);
  size_t count() const { return n_; }
  double sphere() const { return n_ ? sphere_ / double(n_) : 0; }
  double other() const { return n_ ? other_ / double(n_) : 0; }
  double variance() const { return sphere() + other(); }
  // Mean over the grid's A * B renders of (X - reference)^2 minus the reference's variance.
  double mse() const { return n_ ? (sq_ - refVar_) / double(n_) : 0; }
  double referenceVariance() const { return n_ ? refVar_ / double(n_) : 0; }
  // mse - variance: estimates the squared bias (0 for unbiased samplers, up to noise).
  double bias2() const { return mse() - variance(); }

 private:
  int A_, B_;
  size_t n_ = 0;
  double sphere_ = 0, other_ = 0, sq_ = 0, refVar_ = 0;
};

}  // namespace sph::fade
