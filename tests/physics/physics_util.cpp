#include "tests/physics/physics_util.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>

namespace sph::test::physics {

std::string writeTempScene(const std::string& name, const std::string& json) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string tag = info ? std::string(info->test_suite_name()) + "-" + info->name() : "none";
  const auto dir = std::filesystem::temp_directory_path() / ("sph-physics-" + std::to_string(::getpid())) / tag;
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  std::ofstream(p) << json;
  return p.string();
}

std::string jsonVec(const std::array<double, 3>& v) {
  std::ostringstream os;
  os.precision(17);
  os << "[" << v[0] << ", " << v[1] << ", " << v[2] << "]";
  return os.str();
}

const std::array<double, 3> kSphereCameraPos{0, 0, -4};

std::string sphereInEnv(const std::string& material, const std::array<double, 3>& env, int w, int h) {
  return R"({"image": {"width": )" + std::to_string(w) + R"(, "height": )" + std::to_string(h) + R"(},
 "camera": {"position": [0, 0, -4], "look_at": [0, 0, 0], "up": [0, 1, 0], "fov": 20},
 "materials": {"m": )" + material + R"(},
 "spheres": [{"center": [0, 0, 0], "radius": 1, "material": "m"}],
 "lights": [{"type": "environment", "radiance": )" + jsonVec(env) + "}]}";
}

RenderSettings settings(int w, int h, int spp, uint64_t seed, const std::string& integrator) {
  RenderSettings s;
  s.width = w, s.height = h, s.spp = spp, s.seed = seed, s.integrator = render::parseIntegrator(integrator);
  s.threads = 2;
  return s;
}

::testing::AssertionResult allFinite(const RenderOutput& r) {
  if (r.stats.nonFinite != 0) {
    std::ostringstream os;
    os << r.stats.nonFinite << " non-finite samples";
    if (!r.nonFiniteSamples.empty())
      os << ", first at pixel (" << r.nonFiniteSamples[0].x << ", " << r.nonFiniteSamples[0].y << ") sample "
         << r.nonFiniteSamples[0].sample;
    return ::testing::AssertionFailure() << os.str();
  }
  for (size_t i = 0; i < r.image.rgb.size(); ++i)
    if (!std::isfinite(r.image.rgb[i]) || !std::isfinite(r.variance.rgb[i]))
      return ::testing::AssertionFailure() << "non-finite pixel value at index " << i / 3;
  if (r.image.rgb.size() != size_t(r.image.width) * r.image.height * 3)
    return ::testing::AssertionFailure() << "image size mismatch";
  return ::testing::AssertionSuccess();
}

double normalTwoSided(double alpha) {
  double lo = 0, hi = 40;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (std::erfc(mid / std::sqrt(2.0)) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

namespace {
// P(|T| > t) for Student's t with nu dof: the regularised incomplete beta I_x(nu/2, 1/2) at
// x = nu / (nu + t^2) (Abramowitz & Stegun 26.7.1 with 26.5), by Simpson's rule on [0, x]; the
// integrand s^(a-1) (1-s)^(-1/2) is smooth there for a >= 1 and x < 1.
double studentTail(double t, double nu) {
  const double a = 0.5 * nu, b = 0.5, x = nu / (nu + t * t);
  const double logB = std::lgamma(a) + std::lgamma(b) - std::lgamma(a + b);
  const int n = 4000;
  const double hstep = x / n;
  double s = 0;
  for (int i = 0; i <= n; ++i) {
    const double u = i * hstep;
    const double f = (u == 0 && a > 1) ? 0.0 : std::exp((a - 1) * std::log(u) + (b - 1) * std::log1p(-u) - logB);
    s += f * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
  }
  return s * hstep / 3;
}
}  // namespace

double studentTwoSided(double alpha, double nu) {
  double lo = 0.05, hi = 200;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (studentTail(mid, nu) > alpha ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double sidak(double alphaFamily, double m) { return -std::expm1(std::log1p(-alphaFamily) / m); }

std::string BlockResult::describe() const {
  char buf[256];
  std::snprintf(buf, sizeof buf, "max |z| = %.3f at block (%d, %d) channel %d: %.6g vs %.6g; %d exact-block failures of %d tests",
                maxAbsZ, worstX, worstY, worstC, worstA, worstB, exactFailures, tests);
  return buf;
}

RefImage toRef(const RenderOutput& r) {
  RefImage o;
  o.w = r.image.width, o.h = r.image.height;
  o.mean.assign(r.image.rgb.begin(), r.image.rgb.end());
  o.var.assign(r.variance.rgb.begin(), r.variance.rgb.end());
  return o;
}

RefImage toRefWithFloor(const RenderOutput& r, const RefImage& ref, int spp) {
  RefImage o = toRef(r);
  for (size_t i = 0; i < o.var.size(); ++i) o.var[i] = std::max(o.var[i], ref.sampleVar[i] / spp);
  return o;
}

RefImage footprintImage(int w, int h, int k, const std::function<std::array<double, 3>(double, double)>& f) {
  RefImage ref;
  ref.w = w, ref.h = h;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const FootprintMean fm = footprint(x, y, k, f);
      for (int c = 0; c < 3; ++c)
        ref.mean.push_back(fm.mean[c]), ref.var.push_back(fm.var[c]), ref.sampleVar.push_back(fm.sampleVar[c]);
    }
  return ref;
}

BlockResult compareBlocks(const RefImage& a, const RefImage& b, int bs, double absTol) {
  BlockResult res;
  for (int by = 0; by < a.h / bs; ++by)
    for (int bx = 0; bx < a.w / bs; ++bx)
      for (int c = 0; c < 3; ++c) {
        double ma = 0, mb = 0, va = 0, vb = 0;
        for (int y = by * bs; y < (by + 1) * bs; ++y)
          for (int x = bx * bs; x < (bx + 1) * bs; ++x) {
            const size_t i = 3 * (size_t(y) * a.w + x) + c;
            ma += a.mean[i], mb += b.mean[i], va += a.var[i], vb += b.var[i];
          }
        const double n = double(bs) * bs;
        ma /= n, mb /= n, va /= n * n, vb /= n * n;
        ++res.tests;
        // Deviation beyond the float-rounding allowance, in standard errors.
        const double dev = std::max(0.0, std::fabs(ma - mb) - absTol * std::max(1.0, std::fabs(mb)));
        double z = 0;
        if (dev > 0) {
          if (va + vb > 0) z = dev / std::sqrt(va + vb);
          else ++res.exactFailures;
        }
        if (std::fabs(z) > res.maxAbsZ || res.worstX < 0) {
          res.maxAbsZ = std::fabs(z);
          res.worstX = bx, res.worstY = by, res.worstC = c, res.worstA = ma, res.worstB = mb;
        }
      }
  return res;
}

namespace {
using D3 = std::array<double, 3>;
D3 sub(D3 a, D3 b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
D3 crs(D3 a, D3 b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double dt(D3 a, D3 b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
D3 nrm(D3 a) {
  const double l = std::sqrt(dt(a, a));
  return {a[0] / l, a[1] / l, a[2] / l};
}
}  // namespace

Camera::Camera(D3 position, D3 lookAt, D3 upHint, double fovDeg, int w_, int h_) : pos(position), w(w_), h(h_) {
  fwd = nrm(sub(lookAt, position));
  right = nrm(crs(fwd, upHint));
  up = crs(right, fwd);
  tanHalf = std::tan(0.5 * fovDeg * M_PI / 180.0);
  aspect = double(w) / double(h);
}

D3 Camera::dir(double px, double py) const {
  const double sx = (2.0 * px / w - 1.0) * tanHalf * aspect, sy = (1.0 - 2.0 * py / h) * tanHalf;
  return nrm({fwd[0] + sx * right[0] + sy * up[0], fwd[1] + sx * right[1] + sy * up[1], fwd[2] + sx * right[2] + sy * up[2]});
}

double fresnel(double cosI, double eta) {
  const double sin2T = eta * eta * std::max(0.0, 1.0 - cosI * cosI);
  if (sin2T >= 1.0) return 1.0;
  const double cosT = std::sqrt(1.0 - sin2T);
  const double rs = (eta * cosI - cosT) / (eta * cosI + cosT);
  const double rp = (cosI - eta * cosT) / (cosI + eta * cosT);
  return 0.5 * (rs * rs + rp * rp);
}

double projectedSolidAngle(const D3& p, const D3& n, const std::vector<D3>& poly) {
  double sum = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const D3 a = nrm(sub(poly[i], p)), b = nrm(sub(poly[(i + 1) % poly.size()], p));
    const D3 c = crs(a, b);
    const double len = std::sqrt(dt(c, c));
    if (len == 0) continue;
    const double theta = std::atan2(len, dt(a, b));
    sum += theta * dt(n, c) / len;
  }
  return 0.5 * std::fabs(sum);
}

double ggxAlbedo(double mu, double alpha, int n) {
  const double a2 = alpha * alpha;
  auto g1 = [&](double c) {
    const double tan2 = std::max(0.0, 1.0 - c * c) / (c * c);
    return 2.0 / (1.0 + std::sqrt(1.0 + a2 * tan2));
  };
  const D3 wo{std::sqrt(std::max(0.0, 1 - mu * mu)), 0, mu};
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double u = (i + 0.5) / n;
    const double tan2 = a2 * u / (1 - u);
    const double cosH = 1 / std::sqrt(1 + tan2), sinH = std::sqrt(std::max(0.0, 1 - cosH * cosH));
    for (int j = 0; j < n; ++j) {
      const double phi = 2 * M_PI * (j + 0.5) / n;
      const D3 hv{sinH * std::cos(phi), sinH * std::sin(phi), cosH};
      const double oh = dt(wo, hv);
      const double ciz = 2 * oh * hv[2] - wo[2];  // z of the mirrored direction
      if (ciz <= 0 || oh <= 0) continue;
      sum += g1(mu) * g1(ciz) * oh / (mu * cosH);
    }
  }
  return sum / (double(n) * n);
}

FootprintMean footprint(int x, int y, int k, const std::function<std::array<double, 3>(double, double)>& f) {
  std::mt19937_64 rng(0x9e3779b97f4a7c15ull ^ (uint64_t(x) << 32) ^ uint64_t(y));
  std::uniform_real_distribution<double> U(0.0, 1.0);
  FootprintMean m;
  double s2[3] = {0, 0, 0};
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < k; ++j) {
      const auto v = f(x + (i + U(rng)) / k, y + (j + U(rng)) / k);
      for (int c = 0; c < 3; ++c) m.mean[c] += v[c], s2[c] += v[c] * v[c];
    }
  const double n = double(k) * k;
  for (int c = 0; c < 3; ++c) {
    m.mean[c] /= n;
    m.sampleVar[c] = std::max(0.0, s2[c] / n - m.mean[c] * m.mean[c]) * n / (n - 1);
    m.var[c] = m.sampleVar[c] / n;
  }
  return m;
}

namespace {
// Removes this process's temporary scene folder at the end of the run.
class TempCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(std::filesystem::temp_directory_path() / ("sph-physics-" + std::to_string(::getpid())), ec);
  }
};
[[maybe_unused]] ::testing::Environment* const kCleanup = ::testing::AddGlobalTestEnvironment(new TempCleanup);
}  // namespace
}  // namespace sph::test::physics
