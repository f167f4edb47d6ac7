// Point sets of the engine tests: iid uniform points and spherical Fibonacci points.
#pragma once
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "samplers/vec3.h"

namespace sph::test::discrepancy {
inline std::vector<Vec3> randomSphere(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::vector<Vec3> p(static_cast<size_t>(n));
  for (Vec3& v : p) v = normalize(Vec3{g(rng), g(rng), g(rng)});
  return p;
}

// Spherical Fibonacci points: z_i = 1 - (2i+1)/N, phi_i = 2 pi i / golden ratio.
inline std::vector<Vec3> fibonacci(int n) {
  std::vector<Vec3> p(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(std::max(0.0, 1 - z * z));
    const double phi = 2 * std::numbers::pi * i / std::numbers::phi;
    p[size_t(i)] = {r * std::cos(phi), r * std::sin(phi), z};
  }
  return p;
}

}  // namespace sph::test::discrepancy
