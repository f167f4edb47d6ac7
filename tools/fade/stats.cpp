#include "tools/fade/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace sph::fade {

std::vector<double> averageRanks(std::span<const double> x) {
  std::vector<size_t> order(x.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return x[a] < x[b]; });
  std::vector<double> r(x.size());
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j + 1 < order.size() && x[order[j + 1]] == x[order[i]]) ++j;
    const double rank = 0.5 * double(i + j) + 1.0;  // mean of ranks i+1 .. j+1
    for (size_t k = i; k <= j; ++k) r[order[k]] = rank;
    i = j + 1;
  }
  return r;
}

double spearman(std::span<const double> x, std::span<const double> y) {
  if (x.size() != y.size())
    throw std::invalid_argument("spearman: " + std::to_string(x.size()) + " values against " + std::to_string(y.size()));
  const size_t n = x.size();
  if (n < 3) return std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> rx = averageRanks(x), ry = averageRanks(y);
  const double mean = 0.5 * double(n + 1);  // the mean of average ranks is always (n + 1) / 2
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < n; ++i) {
    const double a = rx[i] - mean, b = ry[i] - mean;
    sxy += a * b, sxx += a * a, syy += b * b;
  }
  if (sxx == 0 || syy == 0) return std::numeric_limits<double>::quiet_NaN();
  return sxy / std::sqrt(sxx * syy);
}

VarianceParts decompose(std::span<const double> x, int A, int B) {
  if (A < 2 || B < 2 || x.size() != size_t(A) * size_t(B))
    throw std::invalid_argument("decompose: needs an A x B grid with A, B >= 2 (got " + std::to_string(x.size()) +
                                " values for A = " + std::to_string(A) + ", B = " + std::to_string(B) + ")");
  double grand = 0, within = 0;
  std::vector<double> rowMean(static_cast<size_t>(A));
  for (int s = 0; s < A; ++s) {
    double m = 0;
    for (int t = 0; t < B; ++t) m += x[size_t(s) * B + t];
    m /= B;
    rowMean[s] = m;
    grand += m;
    double v = 0;
    for (int t = 0; t < B; ++t) v += (x[size_t(s) * B + t] - m) * (x[size_t(s) * B + t] - m);
    within += v / (B - 1);
  }
  grand /= A;
  within /= A;
  double between = 0;
  for (double m : rowMean) between += (m - grand) * (m - grand);
  between /= (A - 1);
  return {between - within / B, within};
}

void ImageErrors::add(std::span<const double> x, double reference, double referenceVariance) {
  const VarianceParts p = decompose(x, A_, B_);
  double sq = 0;
  for (double v : x) sq += (v - reference) * (v - reference);
  sphere_ += p.sphere, other_ += p.other;
  sq_ += sq / double(x.size());
  refVar_ += referenceVariance;
  ++n_;
}

}  // namespace sph::fade
