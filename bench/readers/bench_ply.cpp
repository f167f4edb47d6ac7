// PLY reader throughput: a generated binary little-endian mesh of about 10^6 triangles (a grid of
// 708 x 708 vertices, float x y z, uchar/int vertex lists), parsed from memory and read from a
// file; the figure is bytes of the file per second.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "renderer/readers/ply.h"

namespace {

std::string gridPly(int n) {  // n x n vertices, 2 (n-1)^2 triangles
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(n * n) +
                  "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                  std::to_string(2 * (n - 1) * (n - 1)) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const float v[3] = {float(i), float(j), 0.5f * float(i ^ j)};
      s.append(reinterpret_cast<const char*>(v), sizeof v);
    }
  auto tri = [&](int a, int b, int c) {
    s.push_back(char(3));
    const int32_t v[3] = {a, b, c};
    s.append(reinterpret_cast<const char*>(v), sizeof v);
  };
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i;
      tri(a, a + 1, a + n + 1);
      tri(a, a + n + 1, a + n);
    }
  return s;
}

const std::string& data() {
  static const std::string d = gridPly(708);  // 2 x 707^2 = 999,698 triangles
  return d;
}

void BM_ParsePly(benchmark::State& st) {
  const std::string& d = data();
  for (auto _ : st) benchmark::DoNotOptimize(sph::render::ply::parsePly("grid.ply", d));
  st.SetBytesProcessed(int64_t(st.iterations()) * int64_t(d.size()));
}
BENCHMARK(BM_ParsePly)->Unit(benchmark::kMillisecond);

void BM_ReadPlyFile(benchmark::State& st) {
  const auto path = std::filesystem::temp_directory_path() / ("sph-bench-ply-" + std::to_string(::getpid()) + ".ply");
  std::ofstream(path, std::ios::binary) << data();
  for (auto _ : st) benchmark::DoNotOptimize(sph::render::ply::readPly(path.string()));
  st.SetBytesProcessed(int64_t(st.iterations()) * int64_t(data().size()));
  std::filesystem::remove(path);
}
BENCHMARK(BM_ReadPlyFile)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
