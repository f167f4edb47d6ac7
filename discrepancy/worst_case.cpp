#include "discrepancy/worst_case.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "discrepancy/discrepancy.h"
#include "discrepancy/pair_sum.h"

namespace sph::disc {
namespace {
constexpr double kPi = std::numbers::pi;

std::string idx(size_t i) { return "point " + std::to_string(i + 1); }

// Neumaier-compensated running sum.
struct Neumaier {
  double s = 0, c = 0;
  void add(double v) {
    const double t = s + v;
    c += std::fabs(s) >= std::fabs(v) ? (s - t) + v : (v - t) + s;
    s = t;
  }
  double value() const { return s + c; }
};

}  // namespace

void checkUnitPoints(std::span<const Vec3> pts) {
  for (size_t i = 0; i < pts.size(); ++i) {
    const Vec3 p = pts[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw std::invalid_argument(idx(i) + ": coordinate is not finite");
    const double r = length(p);
    if (std::fabs(r - 1) > 1e-9)
      throw std::invalid_argument(idx(i) + ": not a unit vector (|x| = " + std::to_string(r) + ", tolerance 1e-9)");
  }
}

std::vector<double> equalWeights(size_t n) { return std::vector<double>(n, 1.0 / double(n)); }

std::vector<double> pdfWeights(std::span<const Vec3> pts, Measure mu, const Method& method, Domain domain) {
  if (mu == Measure::Sphere && domain == Domain::Hemisphere)
    throw std::invalid_argument("measure sphere is not covered by pdf:" + std::string(method.name()) +
                                " on the hemisphere (its pdf is 0 for z < 0)");
  std::vector<double> w(pts.size());
  const double n = double(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    const double p = method.pdf(pts[i], domain);
    if (!(p > 0) || !std::isfinite(p))
      throw std::invalid_argument(idx(i) + " (z = " + std::to_string(pts[i].z) + "): the pdf of " +
                                  std::string(method.name()) + " on the " + std::string(toString(domain)) +
                                  " is 0 there, so the point cannot come from it");
    w[i] = measureDensity(mu, pts[i]) / (n * p);
  }
  return w;
}

namespace {
PairKernel pairKernelOf(BaseKernel k) { return k == BaseKernel::CuiFreeden ? PairKernel::CuiFreeden : PairKernel::Distance; }

std::vector<std::span<const double>> spans(std::span<const std::vector<double>> ws) {
  return {ws.begin(), ws.end()};
}
}  // namespace

std::vector<double> pairSums(std::span<const Vec3> pts, std::span<const std::vector<double>> ws, BaseKernel k) {
  const PairKernel pk = pairKernelOf(k);
  return sph::pairSums(pts, spans(ws), std::span<const PairKernel>(&pk, 1))[0];
}

double pairSum(std::span<const Vec3> pts, std::span<const double> w, BaseKernel k) {
  return sph::pairSum(pts, w, pairKernelOf(k));
}

KernelPairSums pairSumsBothKernels(std::span<const Vec3> pts, std::span<const std::vector<double>> ws, PairPasses passes) {
  KernelPairSums r;
  if (passes == PairPasses::Fused) {
    const PairKernel ks[] = {PairKernel::CuiFreeden, PairKernel::Distance};
    auto both = sph::pairSums(pts, spans(ws), ks);
    r.cuiFreeden = std::move(both[0]);
    r.distance = std::move(both[1]);
    return r;
  }
  // One call per kernel and distinct vector.
  for (BaseKernel k : {BaseKernel::CuiFreeden, BaseKernel::Distance}) {
    std::vector<double> out(ws.size(), 0.0);
    for (size_t q = 0; q < ws.size(); ++q) {
      size_t same = q;
      for (size_t p = 0; p < q && same == q; ++p)
        if (ws[p] == ws[q]) same = p;
      out[q] = same < q ? out[same] : sph::pairSum(pts, ws[q], pairKernelOf(k));
    }
    (k == BaseKernel::CuiFreeden ? r.cuiFreeden : r.distance) = std::move(out);
  }
  return r;
}

long double pairSumReference(std::span<const Vec3> pts, std::span<const double> w, BaseKernel k) {
  long double s = 0, c = 0;
  for (size_t i = 0; i < pts.size(); ++i)
    for (size_t j = 0; j < pts.size(); ++j) {
      const long double dx = (long double)pts[i].x - pts[j].x, dy = (long double)pts[i].y - pts[j].y,
                        dz = (long double)pts[i].z - pts[j].z;
      const long double d = std::sqrt(dx * dx + dy * dy + dz * dz);
      const long double kv = k == BaseKernel::CuiFreeden ? 1 - 2 * std::log1p(d / 2) : d;
      const long double v = (long double)w[i] * w[j] * kv;
      const long double t = s + v;
      c += std::fabs(s) >= std::fabs(v) ? (s - t) + v : (v - t) + s;
      s = t;
    }
  return s + c;
}

KernelTerms kernelTerms(std::span<const Vec3> pts, std::span<const double> w, Measure mu, BaseKernel k, double pair) {
  const Potential& u = Potential::get(mu, k);
  KernelTerms t;
  Neumaier W, P;
  for (size_t i = 0; i < pts.size(); ++i) {
    W.add(w[i]);
    P.add(w[i] * u(pts[i].z));
  }
  t.weightSum = W.value();
  t.pair = pair;
  t.potential = P.value();
  t.constant = u.constant();
  return t;
}

WorstCase worstCaseFromTerms(const KernelTerms& t) {
  WorstCase r;
  r.terms = t;
  const double dw = t.weightSum - 1;
  r.wce2 = std::max(0.0, dw * dw + t.pair - 2 * t.potential + t.constant);
  r.wce = std::sqrt(r.wce2);
  r.D = r.wce / std::sqrt(4 * kPi);
  return r;
}

WorstCase worstCase(std::span<const Vec3> pts, std::span<const double> w, Measure mu) {
  if (pts.size() != w.size()) throw std::invalid_argument("worstCase: weight count differs from the point count");
  checkUnitPoints(pts);
  return worstCaseFromTerms(kernelTerms(pts, w, mu, BaseKernel::CuiFreeden, pairSum(pts, w, BaseKernel::CuiFreeden)));
}

}  // namespace sph::disc
