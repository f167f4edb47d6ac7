// Gauss-Legendre nodes and weights on [-1, 1] by Newton iteration on P_n, for the tests' own
// product quadratures (independent of the library's tanh-sinh and Chebyshev tables).
#pragma once
#include <cmath>
#include <numbers>
#include <vector>

namespace sph::test::quadrature {
inline void gaussLegendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.assign(size_t(n), 0.0);
  w.assign(size_t(n), 0.0);
  for (int i = 0; i < n; ++i) {
    double t = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5)), dp = 0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = t;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * t * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (t * p1 - p0) / (t * t - 1);
      const double dt = p1 / dp;
      t -= dt;
      if (std::fabs(dt) < 1e-16) break;
    }
    x[size_t(i)] = t;
    w[size_t(i)] = 2 / ((1 - t * t) * dp * dp);
  }
}

}  // namespace sph::test::quadrature
