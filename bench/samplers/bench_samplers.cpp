// Directions per second of every registry method x generator, single thread, the renderer's
// use: per set, n = 96 points from a generator stream, then the n set samples (random slot
// offset) on the hemisphere. A "points only" row per generator is the baseline in the same run.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "samplers/registry.h"

namespace {

constexpr int kSetSize = 96;

void pointsOnly(benchmark::State& state, const sph::GeneratorInfo* g) {
  auto gen = g->make(1, 2);
  std::vector<sph::Point2> pts(kSetSize);
  for (auto _ : state) {
    gen->fill(pts);
    benchmark::DoNotOptimize(pts.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * kSetSize);
}

void directions(benchmark::State& state, const sph::Method* m, const sph::GeneratorInfo* g, sph::Domain d) {
  auto gen = g->make(1, 2);
  std::vector<sph::Point2> pts(kSetSize);
  const int slots = m->slots(d, kSetSize);
  uint64_t k = 0;
  for (auto _ : state) {
    gen->fill(pts);
    const int off = int((k++ * 0x9e3779b97f4a7c15ull >> 40) % uint64_t(slots));
    for (int i = 0; i < kSetSize; ++i) {
      sph::Vec3 w = m->setSample(i, kSetSize, d, pts, off);
      benchmark::DoNotOptimize(w);
    }
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * kSetSize);
}

}  // namespace

int main(int argc, char** argv) {
  for (const sph::GeneratorInfo* g : sph::allGenerators())
    benchmark::RegisterBenchmark(("points/" + std::string(g->name)).c_str(), pointsOnly, g);
  for (const sph::Method* m : sph::allMethods())
    for (const sph::GeneratorInfo* g : sph::allGenerators())
      benchmark::RegisterBenchmark((std::string(m->name()) + "/" + std::string(g->name)).c_str(), directions, m, g,
                                   sph::Domain::Hemisphere);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
