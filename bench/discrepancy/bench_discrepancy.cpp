// Engine vs a plain scalar double loop, both in the same run; pair-terms/s count all N^2 terms.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "discrepancy/discrepancy.h"
#include "discrepancy/pair_sum.h"
#include "tests/discrepancy/test_points.h"
#include "samplers/pointset.h"
#include "samplers/registry.h"

namespace {
using namespace sph;

// The engine tests' iid points, seed 42.
std::vector<Vec3> randomSphere(int n) { return sph::test::discrepancy::randomSphere(n, 42); }

void setRate(benchmark::State& st, int n) {
  st.counters["pair_terms_per_s"] =
      benchmark::Counter(double(n) * double(n), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Engine(benchmark::State& st) {
  const int n = int(st.range(0));
  const auto p = randomSphere(n);
  const DiscrepancyOptions opt{static_cast<DiscrepancyKernel>(st.range(1)), st.range(2) != 0};
  if (!kernelAvailable(opt.kernel)) {
    st.SkipWithError("kernel not available on this CPU");
    return;
  }
  for (auto _ : st) benchmark::DoNotOptimize(discrepancy(p, opt));
  setRate(st, n);
  st.SetLabel(kernelDescription(opt.kernel) + (opt.parallel ? " tbb" : " 1-thread"));
}

void BM_PlainScalarLoop(benchmark::State& st) {
  const int n = int(st.range(0));
  const auto p = randomSphere(n);
  for (auto _ : st) benchmark::DoNotOptimize(discrepancyPlainLoop(p));
  setRate(st, n);
}

// The whole Figure-2 grid: 6 methods x 4 generators x N = 96 ... 12288 (point generation included).
void BM_Figure2Grid(benchmark::State& st) {
  for (auto _ : st) {
    double acc = 0;
    for (const auto& m : paperMethodNames())
      for (const auto& g : paperGeneratorNames())
        for (int n = 96; n <= 12288; n *= 2) acc += discrepancy(generatePoints(m, g, n, 0, Domain::Sphere));
    benchmark::DoNotOptimize(acc);
  }
}

// Weighted double sums (pairSum) with distinct weights: per-pair log1p or distance, TBB.
void BM_PairSum(benchmark::State& st) {
  const int n = int(st.range(0));
  const auto p = randomSphere(n);
  std::vector<double> w(p.size());
  for (size_t i = 0; i < w.size(); ++i) w[i] = 1.0 + 0.5 * std::sin(double(i));
  const auto k = static_cast<PairKernel>(st.range(1));
  for (auto _ : st) benchmark::DoNotOptimize(pairSum(p, w, k));
  setRate(st, n);
  st.SetLabel(std::string(toString(k)) + " weighted");
}

constexpr int kAuto = int(DiscrepancyKernel::Auto), kScalar = int(DiscrepancyKernel::Scalar),
              kSse4 = int(DiscrepancyKernel::Sse4), kAvx2 = int(DiscrepancyKernel::Avx2),
              kAvx512 = int(DiscrepancyKernel::Avx512), kLog1p = int(DiscrepancyKernel::Log1p);

BENCHMARK(BM_PlainScalarLoop)->Arg(4096)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(BM_Engine)
    ->Args({4096, kScalar, 0})
    ->Args({4096, kSse4, 0})
    ->Args({4096, kAvx2, 0})
    ->Args({4096, kAvx512, 0})
    ->Args({4096, kLog1p, 0})
    ->Args({4096, kAuto, 0})
    ->Args({4096, kAuto, 1})
    ->Args({12288, kAuto, 1})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.5)
    ->UseRealTime();
BENCHMARK(BM_PairSum)
    ->Args({4096, int(PairKernel::CuiFreeden)})
    ->Args({4096, int(PairKernel::Distance)})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.5)
    ->UseRealTime();
BENCHMARK(BM_Engine)->Args({100000, kAuto, 1})->Unit(benchmark::kSecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_Engine)->Args({100000, kLog1p, 1})->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_Figure2Grid)->Unit(benchmark::kSecond)->Iterations(3)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
