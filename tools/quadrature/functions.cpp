#include "tools/quadrature/functions.h"

#include "common/strings.h"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace sph::quad {
namespace {
constexpr double kPi = std::numbers::pi;

double legendre(int l, double t) {
  if (l == 0) return 1;
  double pm = 1, p = t;
  for (int n = 1; n < l; ++n) {
    const double nx = ((2.0 * n + 1) * t * p - n * pm) / (n + 1);
    pm = p;
    p = nx;
  }
  return p;
}

double ggx(double alpha, double t) {
  if (t <= 0) return 0;
  const double a2 = alpha * alpha, q = t * t * (a2 - 1) + 1;
  return a2 / (kPi * q * q);
}

std::vector<std::string> split(std::string_view s, char c) {
  std::vector<std::string> out;
  size_t b = 0;
  for (;;) {
    const size_t e = s.find(c, b);
    out.emplace_back(s.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b));
    if (e == std::string_view::npos) break;
    b = e + 1;
  }
  return out;
}

double number(const std::string& spec, const std::string& key, const std::string& v) {
  double x = 0;
  if (!parseDouble(v, x) || !std::isfinite(x))
    throw std::invalid_argument("function '" + spec + "': " + key + "='" + v + "' is not a number");
  return x;
}

// The error "function 'SPEC': " followed by the pieces, appended one by one: it is raised inside the
// parameter loop, where a chain of + would make a temporary string per piece.
template <class... Pieces>
std::invalid_argument specError(const std::string& spec, const Pieces&... pieces) {
  std::string m = "function '";
  m += spec;
  m += "': ";
  ((m += pieces), ...);
  return std::invalid_argument(m);
}
}  // namespace

FunctionSpec parseFunction(std::string_view specView) {
  const std::string spec(specView);
  const auto parts = split(spec, ':');
  FunctionSpec f;
  const std::string& name = parts[0];
  std::string need;  // the required parameter
  if (name == "harmonic") f.family = Family::Harmonic, need = "l";
  else if (name == "vmf") f.family = Family::Vmf, need = "kappa";
  else if (name == "clamped-cos") f.family = Family::ClampedCos;
  else if (name == "cap") f.family = Family::Cap, need = "h";
  else if (name == "cos-cap") f.family = Family::CosCap, need = "h";
  else if (name == "cos-ggx") f.family = Family::CosGgx, need = "alpha";
  else
    throw std::invalid_argument("unknown function '" + name + "' in '" + spec +
                                "' (valid: harmonic:l=L, vmf:kappa=K, clamped-cos, cap:h=H, cos-cap:h=H, cos-ggx:alpha=A; "
                                "optional :axis=X/Y/Z)");
  bool have = false;
  f.text = name;
  for (size_t i = 1; i < parts.size(); ++i) {
    const auto eq = parts[i].find('=');
    if (eq == std::string::npos) throw specError(spec, "expected key=value, got '", parts[i], "'");
    const std::string key = parts[i].substr(0, eq), val = parts[i].substr(eq + 1);
    if (key == "axis") {
      const auto c = split(val, '/');
      if (c.size() != 3) throw specError(spec, "axis must be X/Y/Z, got '", val, "'");
      Vec3 a{number(spec, "axis", c[0]), number(spec, "axis", c[1]), number(spec, "axis", c[2])};
      if (length(a) == 0) throw specError(spec, "axis is the zero vector");
      f.axis = normalize(a);
      continue;
    }
    if (key != need)
      throw specError(spec, "unknown parameter '", key, "' for ", name, " (it takes ", need,
                      need.empty() ? "only axis)" : " and axis)");
    const double x = number(spec, key, val);
    if (key == "l") {
      if (x != std::floor(x) || x < 0 || x > 1000)
        throw specError(spec, "l must be an integer in [0, 1000]");
      f.l = int(x);
    } else if (key == "kappa") {
      if (!(x > 0) || x > 1e4) throw specError(spec, "kappa must be in (0, 1e4]");
      f.kappa = x;
    } else if (key == "h") {
      if (x < -1 || x > 1) throw specError(spec, "h must be in [-1, 1]");
      f.h = x;
    } else {
      // The lobe's width in t = cos(angle to the axis) is about alpha^2, so below alpha = 1e-3 it
      // nears the rounding of t near 1 and the exact integral's quadrature loses digits (1e-8
      // relative at 1e-4, 5e-5 at 1e-6, a wrong value or a failed integration below); at 1e-3 it
      // still matches the normalization to 1e-11.
      if (!(x >= 1e-3) || x > 1)
        throw specError(spec, "alpha must be in [0.001, 1] (narrower lobes are beyond the exact integral's double "
                              "precision)");
      f.alpha = x;
    }
    have = true;
    f.text.append(":").append(key).append("=").append(val);
  }
  if (!need.empty() && !have) throw std::invalid_argument("function '" + spec + "': " + name + " needs " + need + "=...");
  return f;
}

double evaluate(const FunctionSpec& f, Vec3 x) {
  const double t = dot(f.axis, x);
  switch (f.family) {
    case Family::Harmonic: return legendre(f.l, t);
    case Family::Vmf: return std::exp(f.kappa * (t - 1));
    case Family::ClampedCos: return std::max(0.0, t);
    case Family::Cap: return t >= f.h ? 1.0 : 0.0;
    case Family::CosCap: return t >= f.h ? std::max(0.0, x.z) : 0.0;
    case Family::CosGgx: return std::max(0.0, x.z) * ggx(f.alpha, t);
  }
  return 0;
}

double exactIntegral(const FunctionSpec& f, disc::Measure mu) {
  using disc::Height;
  const double az = f.axis.z;
  switch (f.family) {
    case Family::Harmonic: return disc::legendreMoments(mu, f.l)[size_t(f.l)] * legendre(f.l, az);
    case Family::Vmf: {
      if (mu == disc::Measure::Sphere) return -std::expm1(-2 * f.kappa) / (2 * f.kappa);
      const double k = f.kappa;
      return disc::zonalIntegral([k](double t) { return std::exp(k * (t - 1)); }, az, mu, Height::Full);
    }
    case Family::ClampedCos: {
      if (mu == disc::Measure::Sphere) return 0.25;
      const double br[1] = {0.0};
      return disc::zonalIntegral([](double t) { return std::max(0.0, t); }, az, mu, Height::Full, br);
    }
    case Family::Cap: {
      if (mu == disc::Measure::Sphere) return (1 - f.h) / 2;
      const double h = f.h, br[1] = {h};
      return disc::zonalIntegral([h](double t) { return t >= h ? 1.0 : 0.0; }, az, mu, Height::Full, br);
    }
    case Family::CosCap: {
      const double h = f.h, br[1] = {h};
      return disc::zonalIntegral([h](double t) { return t >= h ? 1.0 : 0.0; }, az, mu, Height::Clamped, br);
    }
    case Family::CosGgx: {
      const double a = f.alpha, br[3] = {0.0, 1 - a * a, 1 - 0.1 * a * a};
      return disc::zonalIntegral([a](double t) { return ggx(a, t); }, az, mu, Height::Clamped, br);
    }
  }
  return 0;
}

std::string columnName(const FunctionSpec& f) {
  std::string s = f.text;
  std::string out;
  for (char c : s) {
    if (c == ':') out += '_';
    else if (c != '=') out += c;
  }
  return out;
}

Vec3 randomAxis(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  const double z = 1 - 2 * u(rng), phi = 2 * kPi * u(rng);
  const double r = std::sqrt(std::max(0.0, 1 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace sph::quad
