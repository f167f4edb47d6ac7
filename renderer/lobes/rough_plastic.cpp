// The rough interface tables of Mitsuba 3's roughplastic (renderer/lobes/rough_plastic.h), by
// quadrature in double precision. Each entry is an expectation over the visible normals of wi,
//   E[g] = int D_wi(m) g(m) dm,  D_wi(m) = G1(wi) max(0, wi.m) D(m) / cos_i
// (Heitz 2014, "Understanding the Masking-Shadowing Function in Microfacet-Based BRDFs", eq. 38),
// written over the normals' D cos parameterisation (u, phi): D(m) cos_m dm = du dphi / (2 pi),
// tan^2 theta_m = -alpha^2 log(1 - u) (Beckmann) or alpha^2 u / (1 - u) (GGX), so
//   E[g] = int_0^1 du int_0^2pi dphi / (2 pi) G1(wi) (cos_i + sin_i tan_m cos phi) / cos_i g(m).
// The factor tan_m grows like (1 - u)^-1/2 for GGX; u = 1 - (1 - t)^2 makes it bounded in t.
// The visible part, cos phi > -cot_i cot_m, is integrated alone (the integrand has a kink at its
// edge); wi lies in the xz plane, so phi and -phi give the same g. 30-point Gauss-Legendre on 4
// panels of t and 2 of phi: the entries agree with twice the points on twice the panels to 1e-5
// at eta 1.49 (Rint to 1.3e-4 at eta 10); a table set costs some tens of milliseconds.
#include "renderer/lobes/rough_plastic.h"

#include <boost/math/quadrature/gauss.hpp>

#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <tuple>

namespace sph::render {

namespace {

struct D3 {
  double x, y, z;
};
double dot3(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

// The distribution in double precision, the same formulas as renderer/lobes/microfacet.h.
struct Interface {
  bool ggx;
  double alpha;
  double tan2Theta(double u) const { return ggx ? alpha * alpha * u / (1 - u) : -alpha * alpha * std::log1p(-u); }
  // Smith G1 of direction w (either side), 0 when w is on the back of m (Mitsuba's smith_g1).
  double G1(D3 w, D3 m) const {
    if (dot3(w, m) * w.z <= 0) return 0;
    const double xy2 = w.x * w.x + w.y * w.y;
    if (xy2 == 0) return 1;
    const double t2 = alpha * alpha * xy2 / (w.z * w.z);
    if (ggx) return 2 / (1 + std::sqrt(1 + t2));
    const double a = 1 / std::sqrt(t2);
    return a >= 1.6 ? 1 : (3.535 * a + 2.181 * a * a) / (1 + 2.276 * a + 2.577 * a * a);
  }
};

// Fresnel reflectance for light arriving at cosine c > 0 on the side of index 1, the other side
// of relative index eta; cosT: the refracted cosine (0 on total internal reflection).
double fresnel(double c, double eta, double& cosT) {
  const double s2t = (1 - c * c) / (eta * eta);
  if (s2t >= 1) {
    cosT = 0;
    return 1;
  }
  cosT = std::sqrt(1 - s2t);
  const double rs = (c - eta * cosT) / (c + eta * cosT), rp = (eta * c - cosT) / (eta * c + cosT);
  return 0.5 * (rs * rs + rp * rp);
}

// E[g(m)] over the visible normals of wi = (sin_i, 0, cos_i), cos_i in (0, 1].
template <class G>
double visibleNormalMean(const Interface& mf, double cosI, G&& g) {
  using Gauss = boost::math::quadrature::gauss<double, 30>;
  const double sinI = std::sqrt(std::max(0.0, 1 - cosI * cosI));
  const D3 wi{sinI, 0, cosI};
  const double g1i = mf.G1(wi, {0, 0, 1});
  auto overPhi = [&](double t) {
    const double u = 1 - (1 - t) * (1 - t), dudt = 2 * (1 - t);
    const double tanM = std::sqrt(mf.tan2Theta(u)), cosM = 1 / std::sqrt(1 + tanM * tanM), sinM = tanM * cosM;
    // Visible where cos_i + sin_i tan_m cos phi > 0.
    const double c = sinI * tanM > cosI ? -cosI / (sinI * tanM) : -1.0;
    const double phiMax = std::acos(c);
    auto integrand = [&](double phi) {
      const D3 m{sinM * std::cos(phi), sinM * std::sin(phi), cosM};
      const double proj = cosI + sinI * tanM * std::cos(phi);
      return proj > 0 ? proj * g(wi, m) : 0.0;
    };
    const double half = 0.5 * phiMax;
    return dudt * (Gauss::integrate(integrand, 0.0, half) + Gauss::integrate(integrand, half, phiMax));
  };
  // Panels finer towards t = 1, where the grazing normals are.
  const double edges[] = {0, 0.5, 0.8, 0.95, 1};
  double sum = 0;
  for (size_t k = 0; k + 1 < std::size(edges); ++k) sum += Gauss::integrate(overPhi, edges[k], edges[k + 1]);
  // 2 / (2 pi): both halves of phi, the uniform density of phi.
  return g1i / cosI * sum / std::numbers::pi;
}

// T(mu): the power refracted into the base, with the masking of the refracted direction.
double transmittance(const Interface& mf, double cosI, double eta) {
  return visibleNormalMean(mf, cosI, [&](D3 wi, D3 m) {
    const double c = dot3(wi, m);
    double cosT;
    const double F = fresnel(c, eta, cosT);
    if (cosT == 0) return 0.0;
    // Refracted direction: -wi / eta + (c / eta - cosT) m.
    const D3 wt{-wi.x / eta + (c / eta - cosT) * m.x, -wi.y / eta + (c / eta - cosT) * m.y, -wi.z / eta + (c / eta - cosT) * m.z};
    return wt.z < 0 ? (1 - F) * mf.G1(wt, m) : 0.0;
  });
}

// R(mu): the power reflected, with the masking of the reflected direction.
double reflectance(const Interface& mf, double cosI, double eta) {
  return visibleNormalMean(mf, cosI, [&](D3 wi, D3 m) {
    const double c = dot3(wi, m);
    double cosT;
    const double F = fresnel(c, eta, cosT);
    const D3 wr{2 * c * m.x - wi.x, 2 * c * m.y - wi.y, 2 * c * m.z - wi.z};
    return wr.z > 0 ? F * mf.G1(wr, m) : 0.0;
  });
}

RoughInterfaceTables computeTables(bool ggx, float alpha, float eta) {
  const Interface mf{ggx, double(alpha)};
  RoughInterfaceTables t;
  constexpr int n = RoughInterfaceTables::kNodes;
  double rint = 0, mean = 0;
  for (int k = 0; k < n; ++k) {
    const double mu = std::max(1e-6, double(k) / (n - 1));
    const double tk = transmittance(mf, mu, eta);
    t.transmittance[size_t(k)] = float(tk);
    rint += reflectance(mf, mu, 1 / double(eta)) * mu;
    // Trapezoid weights of 2 int T mu dmu on the nodes.
    mean += (k == 0 || k == n - 1 ? 0.5 : 1.0) * tk * mu;
  }
  t.internalReflectance = float(2 * rint / n);
  t.meanTransmittance = float(2 * mean / (n - 1));
  return t;
}

}  // namespace

const RoughInterfaceTables& roughInterfaceTables(bool ggx, float alpha, float eta) {
  static std::mutex mutex;
  static std::map<std::tuple<bool, float, float>, std::unique_ptr<const RoughInterfaceTables>> cache;
  const std::lock_guard lock(mutex);
  auto& slot = cache[{ggx, alpha, eta}];
  if (!slot) slot = std::make_unique<const RoughInterfaceTables>(computeTables(ggx, alpha, eta));
  return *slot;
}

}  // namespace sph::render
