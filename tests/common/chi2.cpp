#include "tests/common/chi2.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include <boost/math/special_functions/gamma.hpp>
#include "tests/support/support.h"

namespace sph::test::common {
namespace {

using sph::test::support::kPi;

// 3-point Gauss-Legendre on [-1, 1]: exact for polynomials of degree 5 in each variable.
constexpr std::array<double, 3> kGaussX = {-0.77459666924148337704, 0.0, 0.77459666924148337704};
constexpr std::array<double, 3> kGaussW = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};

double zMin(Region r) { return r == Region::Sphere ? -1.0 : 0.0; }

Vec3 directionOf(double z, double phi) {
  const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {s * std::cos(phi), s * std::sin(phi), z};
}

struct Rect {
  double z0, z1, p0, p1;
};

// One region of the adaptive cubature: its 3x3 Gauss estimate, an error estimate (difference to
// the 2x2 rule) and the axis along which the integrand varies most (where to split it).
struct Region2 {
  Rect r;
  double value, error;
  int splitAxis;  // 0: z, 1: phi
};

// Counts pdf values that are NaN or infinite; they are left out of the sum (and reported).
thread_local int64_t tNonFinite = 0;

double safePdf(const PdfFn& pdf, double z, double phi) {
  const double v = pdf(directionOf(z, phi));
  if (std::isfinite(v)) return v;
  ++tNonFinite;
  return 0.0;
}

Region2 evaluate(const PdfFn& pdf, const Rect& r) {
  const double hz = 0.5 * (r.z1 - r.z0), cz = 0.5 * (r.z1 + r.z0);
  const double hp = 0.5 * (r.p1 - r.p0), cp = 0.5 * (r.p1 + r.p0);
  double f[3][3];
  double g3 = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      f[i][j] = safePdf(pdf, cz + hz * kGaussX[i], cp + hp * kGaussX[j]);
      g3 += kGaussW[i] * kGaussW[j] * f[i][j];
    }
  // 2-point rule (nodes +-1/sqrt(3), weights 1): exact to degree 3, so |g3 - g2| bounds the
  // error of g2 and, for smooth integrands, overestimates that of g3.
  constexpr double x2 = 0.57735026918962576451;
  double g2 = 0;
  for (double a : {-x2, x2})
    for (double b : {-x2, x2}) g2 += safePdf(pdf, cz + hz * a, cp + hp * b);
  // Tensor Simpson rule on the corners, edge midpoints and centre. Gauss nodes never see a
  // discontinuity that only clips the outer ~11% of a region (beyond +-0.775), and such a
  // sliver can repeat coherently along a seam that runs parallel to the bins; the edge nodes
  // see it. An edge node may sit exactly on an integrable singularity (a pole, a cube-face
  // centre), where the pdf may be infinite: then this rule is skipped for the region.
  constexpr double sx[3] = {-1.0, 0.0, 1.0}, sw[3] = {1.0 / 3, 4.0 / 3, 1.0 / 3};
  double s3 = 0, e[3][3];
  bool simpsonOk = true;
  for (int i = 0; i < 3 && simpsonOk; ++i)
    for (int j = 0; j < 3; ++j) {
      e[i][j] = pdf(directionOf(cz + hz * sx[i], cp + hp * sx[j]));
      if (!std::isfinite(e[i][j])) {
        simpsonOk = false;
        break;
      }
      s3 += sw[i] * sw[j] * e[i][j];
    }
  // Split where the second differences are largest (the Genz-Malik heuristic, simplified).
  double dz = 0, dp = 0;
  for (int k = 0; k < 3; ++k) {
    dz += std::abs(f[0][k] - 2 * f[1][k] + f[2][k]);
    dp += std::abs(f[k][0] - 2 * f[k][1] + f[k][2]);
    if (simpsonOk) {
      dz += std::abs(e[0][k] - 2 * e[1][k] + e[2][k]);
      dp += std::abs(e[k][0] - 2 * e[k][1] + e[k][2]);
    }
  }
  Region2 out;
  out.r = r;
  out.value = g3 * hz * hp;
  out.error = std::max(std::abs(g3 - g2), simpsonOk ? std::abs(g3 - s3) : 0.0) * hz * hp;
  // Regions near the resolution of double are final: the nodes would coincide with the edges
  // (e.g. z rounding to 1 at a pole, where a pdf may be singular).
  if (hz < 1e-13 || hp < 1e-13) out.error = 0;
  out.splitAxis = dz >= dp ? 0 : 1;
  return out;
}

// Globally adaptive cubature of one rectangle: keep splitting the region with the largest
// error estimate until the summed estimate is below `tol` (so error is spent where the
// integrand is rough: along pdf discontinuities and near integrable singularities).
double adaptive(const PdfFn& pdf, const Rect& r, double tol, int maxRegions, bool& hitLimit) {
  auto worse = [](const Region2& a, const Region2& b) { return a.error < b.error; };
  std::vector<Region2> heap;
  heap.push_back(evaluate(pdf, r));
  double total = heap[0].error;
  while (true) {
    if (total <= tol) {
      // Confirm with a fresh sum, so that drift of the running sum never stops early.
      total = 0;
      for (const Region2& g : heap) total += g.error;
      if (total <= tol) break;
    }
    if (int(heap.size()) >= maxRegions) {
      hitLimit = true;
      break;
    }
    std::pop_heap(heap.begin(), heap.end(), worse);
    const Region2 w = heap.back();
    heap.pop_back();
    Rect a = w.r, b = w.r;
    if (w.splitAxis == 0) {
      a.z1 = b.z0 = 0.5 * (w.r.z0 + w.r.z1);
    } else {
      a.p1 = b.p0 = 0.5 * (w.r.p0 + w.r.p1);
    }
    total -= w.error;
    for (const Rect& c : {a, b}) {
      heap.push_back(evaluate(pdf, c));
      total += heap.back().error;
      std::push_heap(heap.begin(), heap.end(), worse);
    }
  }
  double sum = 0;
  for (const Region2& g : heap) sum += g.value;
  return sum;
}

}  // namespace

double sidak(double alpha, int numTests) {
  if (!(alpha > 0 && alpha < 1) || numTests < 1) throw std::invalid_argument("sidak: need 0 < alpha < 1, m >= 1");
  // 1 - (1 - a)^(1/m), computed without cancellation.
  return -std::expm1(std::log1p(-alpha) / numTests);
}

double chiSquareSurvival(double dof, double statistic) {
  if (!(dof > 0)) throw std::invalid_argument("chiSquareSurvival: dof must be > 0");
  if (!(statistic > 0)) return 1.0;
  if (!std::isfinite(statistic)) return 0.0;
  return boost::math::gamma_q(0.5 * dof, 0.5 * statistic);
}

void resolution(const Options& o, int& thetaBins, int& phiBins) {
  thetaBins = o.thetaBins > 0 ? o.thetaBins : (o.region == Region::Sphere ? 20 : 10);
  phiBins = o.phiBins > 0 ? o.phiBins : 40;
}

int binOf(const Vec3& w, Region region, int thetaBins, int phiBins) {
  const double z0 = zMin(region);
  if (!(w.z >= z0)) return -1;
  int t = int(std::floor((w.z - z0) / (1.0 - z0) * thetaBins));
  t = std::clamp(t, 0, thetaBins - 1);
  double phi = std::atan2(w.y, w.x);
  if (phi < 0) phi += 2 * kPi;
  int p = int(std::floor(phi / (2 * kPi) * phiBins));
  p = std::clamp(p, 0, phiBins - 1);
  return t * phiBins + p;
}

std::vector<double> integrateBins(const PdfFn& pdf, Region region, int thetaBins, int phiBins,
                                  const std::function<double(double)>& tolerance, int maxRegions,
                                  IntegrationStats* stats) {
  if (thetaBins < 1 || phiBins < 1) throw std::invalid_argument("integrateBins: need >= 1 bin per axis");
  const double z0 = zMin(region);
  const double dz = (1.0 - z0) / thetaBins, dp = 2 * kPi / phiBins;
  std::vector<double> out(size_t(thetaBins) * phiBins);
  int limited = 0;
  tNonFinite = 0;
  for (int t = 0; t < thetaBins; ++t) {
    for (int p = 0; p < phiBins; ++p) {
      const Rect r{z0 + t * dz, t + 1 == thetaBins ? 1.0 : z0 + (t + 1) * dz, p * dp,
                   p + 1 == phiBins ? 2 * kPi : (p + 1) * dp};
      bool hit = false;
      const double first = evaluate(pdf, r).value;
      out[size_t(t) * phiBins + p] = adaptive(pdf, r, tolerance(first), maxRegions, hit);
      limited += hit;
    }
  }
  if (stats) {
    stats->binsAtLimit = limited;
    stats->nonFinite = tNonFinite;
  }
  return out;
}

double integrate(const PdfFn& pdf, Region region, double absTolerance, int thetaBins, int phiBins,
                 int maxRegions) {
  IntegrationStats st;
  const auto bins = integrateBins(
      pdf, region, thetaBins, phiBins, [&](double) { return absTolerance; }, maxRegions, &st);
  if (st.nonFinite > 0) return std::numeric_limits<double>::quiet_NaN();
  // Kahan-free is fine here: a few thousand positive terms of similar size.
  return std::accumulate(bins.begin(), bins.end(), 0.0);
}

std::vector<double> expectedProbabilities(const PdfFn& pdf, const Options& o, IntegrationStats* stats) {
  int T, P;
  resolution(o, T, P);
  const double n = double(o.samples);
  // Error in counts <= accuracy * sqrt(expected count), with a floor at the pooling limit.
  auto tol = [&](double estimate) {
    const double counts = std::max(std::abs(estimate) * n, o.minExpected);
    return o.integrationAccuracy * std::sqrt(counts) / n;
  };
  return integrateBins(pdf, o.region, T, P, tol, o.maxRegions, stats);
}

Result test(const SampleFn& sampler, const PdfFn& pdf, const Options& o,
            const std::vector<double>* given) {
  Result res;
  resolution(o, res.thetaBins, res.phiBins);
  const int T = res.thetaBins, P = res.phiBins;
  const size_t nb = size_t(T) * P;
  if (o.samples < 1) throw std::invalid_argument("chi2::test: samples must be >= 1");

  std::vector<double> prob;
  IntegrationStats st;
  if (given) {
    if (given->size() != nb) throw std::invalid_argument("chi2::test: expected probabilities have the wrong size");
    prob = *given;
  } else {
    prob = expectedProbabilities(pdf, o, &st);
  }
  res.pdfIntegral = std::accumulate(prob.begin(), prob.end(), 0.0);

  // Histogram.
  res.observed.assign(nb, 0.0);
  for (int64_t i = 0; i < o.samples; ++i) {
    const Sample s = sampler(i);
    if (!s.valid) {
      ++res.invalid;
      continue;
    }
    const Vec3& w = s.w;
    const double len = std::sqrt(w.x * w.x + w.y * w.y + w.z * w.z);
    if (!std::isfinite(len) || std::abs(len - 1.0) > o.normTolerance) {
      ++res.malformed;
      continue;
    }
    if (!std::isnan(s.pdf)) {
      const double ref = pdf(w);
      const double rel = std::abs(s.pdf - ref) / std::max(std::abs(ref), 1e-300);
      if (!(rel <= o.pdfTolerance)) ++res.pdfMismatch;
      if (std::isfinite(rel)) res.maxPdfRelError = std::max(res.maxPdfRelError, rel);
    }
    const int b = binOf(w, o.region, T, P);
    if (b < 0) {
      ++res.outside;
      continue;
    }
    res.observed[size_t(b)] += 1;
  }

  const double n = double(o.samples);
  res.expected.resize(nb);
  for (size_t b = 0; b < nb; ++b) res.expected[b] = prob[b] * n;

  // Cells for the statistic: every bin plus one "missing" cell for failures and samples outside
  // the region, which expects the probability mass the pdf does not put into the region.
  struct Cell {
    double obs, exp;
  };
  std::vector<Cell> cells;
  cells.reserve(nb + 1);
  for (size_t b = 0; b < nb; ++b) {
    // A sample where the pdf integrates to (numerically) nothing is a plain failure.
    if (res.expected[b] < 1e-9 && res.observed[b] > 0) res.inZeroBins += int64_t(res.observed[b]);
    cells.push_back({res.observed[b], res.expected[b]});
  }
  // With failures allowed (BSDF lobes that absorb), they form one more cell that expects the
  // probability the pdf leaves out of the region. Otherwise any failure fails the test, and the
  // statistic uses the bins alone (so the small, one-sided cubature error of the total is not
  // turned into a spurious "missing" cell).
  if (o.allowFailures) {
    const double missingExp = std::max(0.0, n * (1.0 - res.pdfIntegral));
    cells.push_back({double(res.invalid + res.outside), missingExp});
  }

  // Pool low-expectation cells; if the pool is still below the limit, grow it with the next
  // smallest cells so that every cell of the statistic expects >= minExpected.
  std::sort(cells.begin(), cells.end(), [](const Cell& a, const Cell& b) { return a.exp < b.exp; });
  Cell pool{0, 0};
  size_t k = 0;
  while (k < cells.size() && (cells[k].exp < o.minExpected || (k > 0 && pool.exp < o.minExpected))) {
    pool.obs += cells[k].obs;
    pool.exp += cells[k].exp;
    ++k;
  }
  res.pooledBins = int(k);
  std::vector<Cell> used(cells.begin() + long(k), cells.end());
  if (k > 0) used.push_back(pool);

  double stat = 0;
  for (const Cell& c : used) {
    if (c.exp > 0) {
      stat += (c.obs - c.exp) * (c.obs - c.exp) / c.exp;
    } else if (c.obs > 0) {
      stat = std::numeric_limits<double>::infinity();
    }
  }
  res.statistic = stat;
  res.dof = int(used.size()) - 1;
  res.threshold = sidak(o.alpha, o.numTests);
  res.pValue = res.dof >= 1 ? chiSquareSurvival(res.dof, stat) : 0.0;
  const bool integralOk = res.pdfIntegral <= 1.0 + 1e-3;
  res.pdfNonFinite = st.nonFinite;
  const bool failuresOk = o.allowFailures || (res.invalid == 0 && res.outside == 0);
  res.passed = res.dof >= 1 && res.pValue >= res.threshold && res.malformed == 0 && st.nonFinite == 0 && failuresOk &&
               res.pdfMismatch == 0 && res.inZeroBins == 0 && integralOk;

  std::ostringstream m;
  m.precision(6);
  m << (res.passed ? "accepted" : "REJECTED") << ": chi2 = " << stat << ", dof = " << res.dof
    << ", p = " << res.pValue << " (threshold " << res.threshold << " = Sidak(" << o.alpha << ", "
    << o.numTests << ")); " << o.samples << " samples, " << T << "x" << P << " bins over the "
    << (o.region == Region::Sphere ? "sphere" : "hemisphere") << ", " << res.pooledBins
    << " cells pooled; pdf integral " << res.pdfIntegral << "; invalid " << res.invalid
    << ", outside " << res.outside << ", malformed " << res.malformed << ", pdf mismatches "
    << res.pdfMismatch << " (max rel " << res.maxPdfRelError << "), in zero-pdf bins "
    << res.inZeroBins << ".";
  if (!integralOk) m << " The pdf integrates to more than 1.";
  if (!failuresOk) m << " Failed or out-of-region samples, which these options do not allow.";
  if (st.nonFinite > 0) m << " The pdf returned NaN/Inf at " << st.nonFinite << " cubature nodes.";
  if (st.binsAtLimit > 0) m << " " << st.binsAtLimit << " bins reached the cubature's region limit.";
  if (!res.passed) {
    // The bins that contribute most, to locate a wrong pdf or sampler.
    std::vector<size_t> order(nb);
    std::iota(order.begin(), order.end(), 0);
    auto contrib = [&](size_t b) {
      const double e = std::max(res.expected[b], 1e-12);
      return (res.observed[b] - e) * (res.observed[b] - e) / e;
    };
    std::partial_sort(order.begin(), order.begin() + long(std::min<size_t>(5, nb)), order.end(),
                      [&](size_t a, size_t b) { return contrib(a) > contrib(b); });
    const double z0 = zMin(o.region);
    m << " Worst bins:";
    for (size_t j = 0; j < std::min<size_t>(5, nb); ++j) {
      const size_t b = order[j];
      const int t = int(b) / P, p = int(b) % P;
      const double za = z0 + (1 - z0) * t / T, zb = z0 + (1 - z0) * (t + 1) / T;
      char buf[200];
      std::snprintf(buf, sizeof buf, " [cos(theta) %.3f..%.3f, phi %.1f..%.1f deg: obs %.0f exp %.1f]", za, zb,
                    360.0 * p / P, 360.0 * (p + 1) / P, res.observed[b], res.expected[b]);
      m << buf;
    }
  }
  res.message = m.str();
  return res;
}

}  // namespace sph::test::common
