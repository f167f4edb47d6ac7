#include "samplers/method.h"

#include <stdexcept>

namespace sph {

std::string_view toString(Domain d) { return d == Domain::Sphere ? "sphere" : "hemisphere"; }

Domain parseDomain(std::string_view s) {
  if (s == "sphere") return Domain::Sphere;
  if (s == "hemisphere") return Domain::Hemisphere;
  throw std::invalid_argument("unknown domain '" + std::string(s) + "'; valid: sphere, hemisphere");
}

std::string_view toString(Fill f) { return f == Fill::Symmetric ? "symmetric" : "independent"; }

Fill parseFill(std::string_view s) {
  if (s == "independent") return Fill::Independent;
  if (s == "symmetric") return Fill::Symmetric;
  throw std::invalid_argument("unknown fill '" + std::string(s) + "'; valid: independent, symmetric");
}

std::string Method::validSizes(Domain d) const {
  (void)d;
  return "any N >= 1";
}

}  // namespace sph
