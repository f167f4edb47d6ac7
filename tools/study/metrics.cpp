#include "tools/study/metrics.h"

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sph::conv {
namespace {

double luminance(const Image& v, size_t p) {
  return 0.2126 * v.rgb[3 * p] + 0.7152 * v.rgb[3 * p + 1] + 0.0722 * v.rgb[3 * p + 2];
}

// Welch–Satterthwaite degrees of freedom of a + b, a estimated with dofA, b with dofB.
double welchDof(double a, double dofA, double b, double dofB) {
  const double num = (a + b) * (a + b);
  double den = 0;
  if (a > 0) den += a * a / dofA;
  if (b > 0 && std::isfinite(dofB)) den += b * b / dofB;
  if (den <= 0) return std::numeric_limits<double>::infinity();
  return num / den;
}

}  // namespace

double twoSidedPStudent(double t, double dof) {
  if (std::isnan(t) || std::isnan(dof) || !(dof > 0)) throw std::invalid_argument("twoSidedPStudent: bad input");
  const double at = std::fabs(t);
  if (std::isinf(at)) return 0.0;
  if (std::isinf(dof) || dof > 1e7) {
    boost::math::normal n;
    return 2.0 * boost::math::cdf(boost::math::complement(n, at));
  }
  boost::math::students_t st(dof);
  return 2.0 * boost::math::cdf(boost::math::complement(st, at));
}

double sigmaOfTwoSidedP(double p) {
  if (std::isnan(p)) throw std::invalid_argument("sigmaOfTwoSidedP: NaN");
  p = std::clamp(p, 1e-300, 1.0);
  if (p >= 1.0) return 0.0;
  boost::math::normal n;
  return boost::math::quantile(boost::math::complement(n, p / 2.0));
}

BiasResult biasTest(const std::vector<Image>& runs, const Image& ref, const Image* refVariance,
                    double flagSigma) {
  const size_t K = runs.size();
  if (K < 2) throw std::invalid_argument("bias test needs at least 2 runs (seeds), got " + std::to_string(K));
  checkFinite(ref);
  for (const Image& r : runs) {
    checkSameSize(r, ref);
    checkFinite(r);
  }
  if (refVariance) {
    checkSameSize(*refVariance, ref);
    checkFinite(*refVariance);
  }
  const size_t P = size_t(ref.width) * size_t(ref.height);
  const double dK = double(K);
  // The reference's variance counts as known very precisely (it comes from thousands of samples).
  const double refDof = std::numeric_limits<double>::infinity();

  BiasResult out;
  out.runs = int(K);
  std::vector<double> b(K, 0.0);
  double refMean = 0, vrefSum = 0, s2Sum = 0, s4Sum = 0;
  std::vector<double> y(K);
  for (size_t p = 0; p < P; ++p) {
    const double yr = luminance(ref, p);
    refMean += yr;
    double m = 0;
    for (size_t k = 0; k < K; ++k) {
      y[k] = luminance(runs[k], p);
      m += y[k];
      b[k] += y[k] - yr;
    }
    m /= dK;
    double s2 = 0;
    for (size_t k = 0; k < K; ++k) s2 += (y[k] - m) * (y[k] - m);
    s2 /= dK - 1.0;
    s2Sum += s2;
    s4Sum += s2 * s2;
    double vp = 0;
    if (refVariance) {
      // Luminance variance from per-channel variances (channels treated as independent).
      const double r = refVariance->rgb[3 * p], g = refVariance->rgb[3 * p + 1], bl = refVariance->rgb[3 * p + 2];
      vp = 0.2126 * 0.2126 * r + 0.7152 * 0.7152 * g + 0.0722 * 0.0722 * bl;
    }
    vrefSum += vp;
    const double var = s2 / dK + vp;
    const double diff = m - yr;
    if (var > 0) {
      ++out.pixelsTested;
      const double tp = diff / std::sqrt(var);
      if (std::fabs(tp) > 4.0) ++out.pixelsOver4;
    } else if (std::fabs(diff) > 1e-6 * std::max(std::fabs(yr), 1e-6)) {
      ++out.pixelsConstantMismatch;
    }
  }
  refMean /= double(P);
  double B = 0;
  for (double& bk : b) {
    bk /= double(P);
    B += bk;
  }
  B /= dK;
  double vb = 0;
  for (double bk : b) vb += (bk - B) * (bk - B);
  vb /= dK - 1.0;
  const double dP = double(P);
  const double pooledVar = s2Sum / (dP * dP);  // Var(b_k) if pixels are independent
  const double pooledDof = s4Sum > 0 ? (dK - 1.0) * s2Sum * s2Sum / s4Sum : std::numeric_limits<double>::infinity();
  double varB = pooledVar, dofB = pooledDof;
  if (pooledVar > 0) {
    const double x = (dK - 1.0) * vb / pooledVar;
    boost::math::chi_squared chi(dK - 1.0);
    out.correlationP = boost::math::cdf(boost::math::complement(chi, x));
    if (out.correlationP < 1e-3) {
      out.pooled = false;
      varB = vb;
      dofB = dK - 1.0;
    }
  } else if (vb > 0) {
    out.pooled = false;
    varB = vb;
    dofB = dK - 1.0;
  }
  const double a = varB / dK;
  const double vref = vrefSum / (dP * dP);
  out.meanBias = B;
  out.relBias = refMean != 0 ? B / refMean : 0.0;
  out.stdError = std::sqrt(a + vref);
  out.dof = welchDof(a, dofB, vref, refDof);
  if (out.stdError > 0) {
    out.t = B / out.stdError;
    out.pValue = twoSidedPStudent(out.t, out.dof);
  } else {
    // No spread at all: identical runs. Any difference is then certain.
    out.t = B == 0 ? 0.0 : std::copysign(std::numeric_limits<double>::infinity(), B);
    out.pValue = B == 0 ? 1.0 : 0.0;
  }
  out.sigma = sigmaOfTwoSidedP(out.pValue);
  out.flagged = out.sigma > flagSigma;
  out.expectedFracOver4 = twoSidedPStudent(4.0, dK - 1.0);
  return out;
}

}  // namespace sph::conv
