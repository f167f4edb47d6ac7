#include "discrepancy/cap.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sph::disc {

double capDiscrepancy2FromTerms(const KernelTerms& t) {
  const double dw = t.weightSum - 1;
  return std::max(0.0, dw * dw - 0.25 * (t.pair - 2 * t.potential + t.constant));
}

double capDiscrepancy2(std::span<const Vec3> pts, std::span<const double> w, Measure mu) {
  if (pts.size() != w.size()) throw std::invalid_argument("capDiscrepancy2: weight count differs from the point count");
  checkUnitPoints(pts);
  return capDiscrepancy2FromTerms(kernelTerms(pts, w, mu, BaseKernel::Distance, pairSum(pts, w, BaseKernel::Distance)));
}

double stolarskyCap2(std::span<const Vec3> pts) {
  checkUnitPoints(pts);
  const double mean = pairSum(pts, equalWeights(pts.size()), BaseKernel::Distance);
  return std::max(0.0, (4.0 / 3.0 - mean) / 4);
}

double capMeasure(Vec3 c, double t, Measure mu) {
  t = std::clamp(t, -1.0, 1.0);
  if (mu == Measure::Sphere) return (1 - t) / 2;
  const double br[1] = {t};
  return zonalIntegral([t](double s) { return s >= t ? 1.0 : 0.0; }, c.z, mu, Height::Full, br);
}

double capKernel(Vec3 x, Vec3 y) { return 1 - length(x - y) / 4; }

}  // namespace sph::disc
