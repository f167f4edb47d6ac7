// The load of one mesh file split into its phases, from loadScene's progress reports: reading
// (the reader: parse, checks, the mesh), preparing the geometry (degenerate triangles, bounds,
// lights) and building the BVH (Embree). One line: wall seconds of each phase, then the process's
// CPU seconds of each (on a loaded machine the wall time is mostly waiting; Embree builds with
// its own threads, so run it pinned to one core to make them one core's time), triangles, file bytes.
//
// Usage: bench_mesh_load FILE
#include <time.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>

#include "renderer/render.h"
#include "renderer/scene.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: bench_mesh_load FILE\n");
    return 2;
  }
  using Clock = std::chrono::steady_clock;
  auto cpu = [] {
    timespec ts{};
    ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
  };
  const Clock::time_point t0 = Clock::now();
  Clock::time_point prepare = t0, bvh = t0;
  const double c0 = cpu();
  double cPrepare = c0, cBvh = c0;
  try {
    auto scene = sph::render::loadScene(argv[1], {}, [&](const char* phase, double) {
      if (std::strcmp(phase, "preparing the geometry") == 0 && prepare == t0) prepare = Clock::now(), cPrepare = cpu();
      if (std::strcmp(phase, "building the BVH") == 0 && bvh == t0) bvh = Clock::now(), cBvh = cpu();
    });
    const Clock::time_point t1 = Clock::now();
    const double c1 = cpu();
    size_t triangles = 0;
    for (const sph::render::Mesh& m : scene->meshes) triangles += m.indices.size() / 3;
    auto s = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
    std::printf("read_s %.4f prepare_s %.4f bvh_s %.4f total_s %.4f read_cpu %.4f prepare_cpu %.4f bvh_cpu %.4f total_cpu %.4f "
                "triangles %zu bytes %ju\n",
                s(t0, prepare), s(prepare, bvh), s(bvh, t1), s(t0, t1), cPrepare - c0, cBvh - cPrepare, c1 - cBvh, c1 - c0,
                triangles, std::uintmax_t(std::filesystem::file_size(argv[1])));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
