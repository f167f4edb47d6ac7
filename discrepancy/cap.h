// L2 spherical-cap discrepancy of a weighted rule against a zonal measure mu, by Stolarsky's
// invariance principle.
//
// Caps C(c, t) = {y : c.y >= t}. For the signed measure nu = sum_i w_i delta_{x_i} - mu,
//   D_cap^2 = int_{-1}^{1} int_{S^2} nu(C(c, t))^2 dsigma(c) dt        (sigma normalized)
//           = int int k_cap(x, y) dnu(x) dnu(y),   k_cap(x, y) = 1 - |x - y| / 4,
// because int_{-1}^{1} 1[x.c >= t] 1[y.c >= t] dt = 1 + min(x.c, y.c) and, over c,
// E[min(x.c, y.c)] = -E|(x - y).c| / 2 = -|x - y| / 4 (E|c_1| = 1/2 on S^2). Hence
//   D_cap^2 = (W - 1)^2 - (1/4) [sum sum w_i w_j |x_i - x_j| - 2 sum w_i int |x_i - y| dmu(y) + int int |x - y| dmu dmu].
// For mu the sphere (int |x - y| dsigma(y) = 4/3) and w_i = 1/N this is Stolarsky's principle
//   (1/N^2) sum sum |x_i - x_j| + 4 D_cap^2 = 4/3
// (K. B. Stolarsky, Proc. AMS 41 (1973) 575-582; constant as in J. S. Brauchart and J. Dick,
// Proc. AMS 141 (2013) 2085-2096, for S^2). The mean squared error of Q(1_C) - mu(C) over a
// uniform centre and a uniform height t in [-1, 1] is D_cap^2 / 2.
#pragma once
#include <span>

#include "discrepancy/potentials.h"
#include "discrepancy/worst_case.h"

namespace sph::disc {

// D_cap^2 (clamped to >= 0) from the distance-kernel terms (kernelTerms with BaseKernel::Distance).
double capDiscrepancy2FromTerms(const KernelTerms& t);
double capDiscrepancy2(std::span<const Vec3> pts, std::span<const double> w, Measure mu);
// Equal weights on the sphere, straight from the sum of distances: (4/3 - mean distance) / 4.
double stolarskyCap2(std::span<const Vec3> pts);
// mu(C(c, t)) exactly (closed form on the sphere, one-dimensional quadrature otherwise).
double capMeasure(Vec3 c, double t, Measure mu);
// k_cap(x, y) = 1 - |x - y| / 4.
double capKernel(Vec3 x, Vec3 y);

}  // namespace sph::disc
