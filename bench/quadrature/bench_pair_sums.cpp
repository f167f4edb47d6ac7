// Cost per pair of the weighted pair sums behind the quadrature study, one thread, N = 6000 random
// points: single sums, the fused pass of a hemisphere set (equal + two pdf-like weight vectors, both
// kernels) against the same sums in separate passes, and the D(N) engine's per-pair Highway log1p
// kernel as the same-run baseline. ns_per_pair counts unordered pairs i < j.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "discrepancy/discrepancy.h"
#include "discrepancy/pair_sum.h"
#include "tests/discrepancy/test_points.h"

namespace {
using namespace sph;

// The engine tests' iid points, seed 42.
std::vector<Vec3> randomSphere(int n) { return sph::test::discrepancy::randomSphere(n, 42); }

void setPerPair(benchmark::State& st, int n) {
  st.counters["ns_per_pair"] = benchmark::Counter(0.5 * double(n) * double(n - 1) * 1e-9,
                                                  benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// Weights like the study's: 1/N, and two importance weights that differ per point.
struct Set {
  std::vector<Vec3> p;
  std::vector<double> equal, pdfA, pdfB;
  explicit Set(int n) : p(randomSphere(n)), equal(size_t(n), 1.0 / n), pdfA(size_t(n)), pdfB(size_t(n)) {
    for (size_t i = 0; i < p.size(); ++i) {
      pdfA[i] = (1.0 + 0.5 * std::sin(double(i))) / n;
      pdfB[i] = 2 * std::fabs(p[i].z) * pdfA[i];
    }
  }
};

const DiscrepancyOptions kOneThread{DiscrepancyKernel::Auto, false};
constexpr PairKernel kBoth[] = {PairKernel::CuiFreeden, PairKernel::Distance};

void BM_Weighted(benchmark::State& st) {
  const Set s(int(st.range(0)));
  const auto k = static_cast<PairKernel>(st.range(1));
  for (auto _ : st) benchmark::DoNotOptimize(pairSum(s.p, s.pdfA, k, kOneThread));
  setPerPair(st, int(st.range(0)));
  st.SetLabel(std::string(toString(k)) + ", one weight vector");
}

void BM_HemisphereSet(benchmark::State& st) {
  const Set s(int(st.range(0)));
  const bool fused = st.range(1) != 0;
  const std::span<const double> ws[] = {s.equal, s.pdfA, s.pdfB};
  for (auto _ : st) {
    if (fused) {
      benchmark::DoNotOptimize(pairSums(s.p, ws, kBoth, kOneThread));
    } else {
      for (PairKernel k : kBoth)
        for (const auto& w : ws) benchmark::DoNotOptimize(pairSum(s.p, w, k, kOneThread));
    }
  }
  setPerPair(st, int(st.range(0)));
  st.SetLabel(fused ? "2 kernels x 3 vectors, one pass" : "2 kernels x 3 vectors, 6 passes");
}

// Baseline: D(N) with Highway's log1p on every pair (the per-pair path of the former weighted tiles).
void BM_HighwayLog1pPerPair(benchmark::State& st) {
  const auto p = randomSphere(int(st.range(0)));
  for (auto _ : st) benchmark::DoNotOptimize(discrepancy(p, {DiscrepancyKernel::Log1p, false}));
  setPerPair(st, int(st.range(0)));
}

void BM_ProductUnitWeights(benchmark::State& st) {
  const auto p = randomSphere(int(st.range(0)));
  for (auto _ : st) benchmark::DoNotOptimize(discrepancy(p, kOneThread));
  setPerPair(st, int(st.range(0)));
}

constexpr int kN = 6000;
BENCHMARK(BM_HighwayLog1pPerPair)->Arg(kN)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(BM_ProductUnitWeights)->Arg(kN)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(BM_Weighted)
    ->Args({kN, int(PairKernel::CuiFreeden)})
    ->Args({kN, int(PairKernel::Distance)})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.5);
BENCHMARK(BM_HemisphereSet)->Args({kN, 1})->Args({kN, 0})->Unit(benchmark::kMillisecond)->MinTime(0.5);

}  // namespace

BENCHMARK_MAIN();
