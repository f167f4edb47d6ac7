// The bias test of the convergence study (on the image layer's RGB float images).
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "image/metrics.h"

namespace sph::conv {

// The image type and the plain error metrics live in the image layer; the study uses them here.
using image::Image;
using image::checkFinite;
using image::checkSameSize;
using image::kRelMseEpsilon;
using image::meanValue;
using image::mse;
using image::relMse;
using image::rmse;

// Bias of K independent runs (different seeds) of one configuration against a reference, on
// luminance Y = 0.2126 R + 0.7152 G + 0.0722 B (Rec. 709) so there is one statistic per pixel.
//
// Per pixel p: m_p = mean over runs, s_p² = between-run sample variance, and
//   t_p = (m_p − ref_p) / sqrt(s_p²/K + v_p),
// v_p being the reference's own variance of its pixel mean if known (else 0). Under "no bias" and
// normal pixel values t_p follows Student's t with K − 1 degrees of freedom (Welch–Satterthwaite
// when v_p > 0); the report shows the fraction of |t_p| > 4 next to that expectation.
//
// Global test (the one that flags): the image-mean difference per run,
//   b_k = mean_p (Y_k,p − Yref_p),   B = mean_k b_k.
// Its variance is estimated by pooling the per-pixel between-seed variances,
//   Var(b_k) ≈ Σ_p s_p² / P²,
// which holds when a run's pixels are independent (the renderer seeds every pixel's streams by a
// hash) and has ~P·(K − 1) degrees of freedom, so a 4-seed study still detects small biases.
// That assumption is checked: under it (K − 1)·var_k(b_k)/pooled follows χ²_{K−1}; if that is
// exceeded at p < 0.001 the test falls back to var_k(b_k) alone (K − 1 dof). Then
// SE = sqrt(Var(b)/K + Vref), Vref = Σ v_p / P², t = B/SE (Welch–Satterthwaite dof), converted to
// the normal-equivalent sigma of the same two-sided p-value, and the configuration is flagged when
// that exceeds `flagSigma` (4 by default: p < 6.3e-5).
struct BiasResult {
  int runs = 0;
  double meanBias = 0;      // B, absolute (luminance units)
  double relBias = 0;       // B / mean(Yref)
  double stdError = 0;      // SE of B
  double dof = 0;           // degrees of freedom of the global t
  double t = 0;             // B / SE
  double sigma = 0;         // normal-equivalent |z| of the two-sided p-value of t
  double pValue = 1;        // two-sided
  bool flagged = false;     // sigma > flagSigma
  bool pooled = true;       // variance pooled over pixels (false: seeds only, pixels looked correlated)
  double correlationP = 1;  // p-value of the pixel-independence check
  // Per-pixel diagnostics.
  size_t pixelsTested = 0;  // pixels with a non-zero denominator
  size_t pixelsOver4 = 0;   // |t_p| > 4
  double expectedFracOver4 = 0;  // P(|T_{K−1}| > 4) under no bias (normal pixels)
  size_t pixelsConstantMismatch = 0;  // zero variance everywhere yet m_p != ref_p
};

// `runs` K >= 2 images of one configuration; `refVariance` (optional) the per-pixel variance of
// the reference's pixel mean (RGB, same size). Throws std::invalid_argument on K < 2, size
// mismatch or non-finite input.
BiasResult biasTest(const std::vector<Image>& runs, const Image& ref,
                    const Image* refVariance = nullptr, double flagSigma = 4.0);

// Normal-equivalent sigma of a two-sided p-value (p = 6.3e-5 → 4). Exposed for tests.
double sigmaOfTwoSidedP(double p);
// Two-sided p-value of Student's t with `dof` degrees of freedom (dof may be non-integer; +inf ok).
double twoSidedPStudent(double t, double dof);

}  // namespace sph::conv
