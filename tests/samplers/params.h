// Parameter lists for the sampler tests, built from the registry so that a new method or
// generator is tested without editing any test.
#pragma once
#include <random>
#include <string>
#include <vector>

#include "samplers/method.h"
#include "samplers/registry.h"

namespace sph::test::samplers {
// Independent reference randomness (not the library's generators): std::mt19937_64.
struct Rng {
  std::mt19937_64 e;
  explicit Rng(uint64_t seed) : e(seed) {}
  double u01() { return double(e() >> 11) * 0x1.0p-53; }
  int below(int k) { return int(e() % uint64_t(k)); }
  sph::Point2 point() {
    const double a = u01();
    return {a, u01()};
  }
  // Uniform direction on the sphere (z = 1 - 2u, phi = 2 pi v), or the upper hemisphere.
  sph::Vec3 direction(sph::Domain d) {
    const double a = u01(), b = u01();
    const double z = d == sph::Domain::Sphere ? 1 - 2 * a : 1 - a;
    const double r = std::sqrt(std::max(0.0, (1 - z) * (1 + z)));
    const double phi = 2 * 3.14159265358979323846 * b;
    return {r * std::cos(phi), r * std::sin(phi), z};
  }
};

inline std::string safeName(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return out;
}

struct MethodDomain {
  const sph::Method* method;
  sph::Domain domain;
};

inline std::vector<MethodDomain> allMethodDomains() {
  std::vector<MethodDomain> out;
  for (const sph::Method* m : sph::allMethods())
    for (sph::Domain d : {sph::Domain::Sphere, sph::Domain::Hemisphere}) out.push_back({m, d});
  return out;
}

inline std::string methodDomainName(const MethodDomain& p) {
  return safeName(p.method->name()) + "_" + std::string(sph::toString(p.domain));
}

// Set sizes exercised: a single sample, a size that fits no method's slot count, and the
// paper's smallest N (a full set for every method).
inline const std::vector<int>& setSizes() {
  static const std::vector<int> s = {1, 7, 96};
  return s;
}

}  // namespace sph::test::samplers
