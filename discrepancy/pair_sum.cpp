// Driver of pairSum: weight checks, the equal-weight shortcut, the weighted tiles, exact final sums.
#include "discrepancy/pair_sum.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "discrepancy/detail.h"

namespace sph {
namespace {

using detail::DD;

void checkWeights(std::span<const Vec3> points, std::span<const double> weights) {
  if (weights.empty()) return;
  if (weights.size() != points.size())
    throw std::invalid_argument("pairSum: " + std::to_string(weights.size()) + " weights for " +
                                std::to_string(points.size()) + " points");
  for (size_t i = 0; i < weights.size(); ++i)
    if (!std::isfinite(weights[i]))
      throw std::invalid_argument("pairSum: weight " + std::to_string(i) + " is not finite");
}

bool allEqual(std::span<const double> w) {
  return std::all_of(w.begin(), w.end(), [&](double v) { return v == w[0]; });
}

}  // namespace

std::string_view toString(PairKernel k) {
  switch (k) {
    case PairKernel::CuiFreeden: return "cui-freeden";
    case PairKernel::Distance: return "distance";
  }
  return "?";
}

double pairSum(std::span<const Vec3> points, std::span<const double> weights, PairKernel k,
               const DiscrepancyOptions& opt) {
  detail::Soa s = detail::normalizedSoa(points);
  checkWeights(points, weights);
  const double nd = static_cast<double>(points.size());

  if (k == PairKernel::CuiFreeden && (weights.empty() || allEqual(weights))) {
    // sum_ij c^2 K_ij = c^2 (N^2 - 4L).
    const DD lsum = detail::productLogSum(s, opt);
    const DD total = detail::add(DD{nd * nd, 0}, DD{-4 * lsum.hi, -4 * lsum.lo});
    const double c = weights.empty() ? 1.0 : weights[0];
    return detail::value(detail::mul(detail::mulExact(c, c), total));
  }

  s.w.assign(points.size() + detail::kDiscPad, 0.0);
  if (weights.empty())
    std::fill_n(s.w.begin(), points.size(), 1.0);
  else
    std::copy(weights.begin(), weights.end(), s.w.begin());
  const detail::TileJob job =
      k == PairKernel::Distance ? detail::TileJob::WeightedDistance : detail::TileJob::WeightedLog1p;
  const detail::DiscAcc a = detail::sumPairs(s.view(), detail::tileFor(opt.kernel, job), opt.parallel);
  const DD off{2 * a.sum, 2 * a.comp};  // sum over i != j = 2 sum_{i<j} (exact doubling)
  if (k == PairKernel::Distance) return detail::value(off);

  // sum_ij w_i w_j (1 - 2 L_ij) = W^2 - 2 off, W = sum w_i in double-double.
  DD w;
  for (size_t i = 0; i < points.size(); ++i) w = detail::add(w, DD{s.w[i], 0});
  return detail::value(detail::add(detail::mul(w, w), DD{-2 * off.hi, -2 * off.lo}));
}

long double pairSumReference(std::span<const Vec3> points, std::span<const double> weights, PairKernel k) {
  if (points.empty()) throw std::invalid_argument("discrepancy: the point set is empty");
  checkWeights(points, weights);
  const size_t n = points.size();
  std::vector<long double> x(n), y(n), z(n), w(n, 1.0L);
  for (size_t i = 0; i < n; ++i) {
    const Vec3 p = points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw std::invalid_argument("discrepancy: point " + std::to_string(i) + " has a non-finite coordinate");
    const long double len = std::sqrt((long double)p.x * p.x + (long double)p.y * p.y + (long double)p.z * p.z);
    if (!(len > 0)) throw std::invalid_argument("discrepancy: point " + std::to_string(i) + " is the zero vector");
    x[i] = p.x / len;
    y[i] = p.y / len;
    z[i] = p.z / len;
    if (!weights.empty()) w[i] = weights[i];
  }
  long double s = 0, c = 0;  // Neumaier
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j) {
      const long double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
      const long double d = std::sqrt(dx * dx + dy * dy + dz * dz);
      const long double kv = k == PairKernel::Distance ? d : 1.0L - 2.0L * std::log1p(0.5L * d);
      const long double v = w[i] * w[j] * kv;
      const long double t = s + v;
      c += std::fabs(s) >= std::fabs(v) ? (s - t) + v : (v - t) + s;
      s = t;
    }
  return s + c;
}

}  // namespace sph
