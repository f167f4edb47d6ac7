#include "tests/verification/lobe_driver.h"

#include <boost/math/special_functions/erf.hpp>
#include <cmath>

#include "renderer/scene.h"
#include "samplers/hash.h"
#include "samplers/pixel_sampler.h"
#include "samplers/registry.h"
#include "tests/support/support.h"

namespace sph::test::verification {
namespace {
using sph::test::support::kPi;
render::V3 toV3(const Vec3& v) { return {float(v.x), float(v.y), float(v.z)}; }
Rgb toRgb(render::V3 v) { return {v.x, v.y, v.z}; }

// Hashed uniform numbers of one sample, one per lobe dimension.
struct HashedU {
  uint64_t key;
  float operator()(render::LobeU u) const {
    return float(mix64(key + uint64_t(u) * 0x9e3779b97f4a7c15ull) >> 40) * 0x1.0p-24f;
  }
};

// Every lobe type compiled in.
using FullBsdf = render::Bsdf<render::kLobeBits>;

render::Material finalized(const render::Material& m) {
  render::Material out = m;
  out.finalize();
  return out;
}

LobeDraw::Kind kindOf(const render::LobeSample& s) {
  if (s.flag & render::kDirectionSourceBits) return LobeDraw::Diffuse;
  if (s.flag == render::kGlossyR) return LobeDraw::Glossy;
  if (s.flag == render::kSpecularR) return LobeDraw::Mirror;
  return s.transmit ? LobeDraw::Refract : LobeDraw::Reflect;
}
}  // namespace

Vec3 incident(double c) { return {std::sqrt(std::max(0.0, 1 - c * c)), 0, c}; }
Vec3 asFloat(const Vec3& v) { return render::toVec3(toV3(v)); }

std::vector<LobeDraw> drawMany(const render::Material& material, const Vec3& wo, const DrawSettings& ds, int64_t total,
                               int chunk, uint64_t seedBase) {
  const render::Material m = finalized(material);
  const Method& method = findMethod(ds.method);
  const FullBsdf bsdf(m, {&method, ds.front});
  const render::V3 woL = toV3(wo);
  std::vector<LobeDraw> out;
  out.reserve(size_t(total));
  for (int64_t k = 0; out.size() < size_t(total); ++k) {
    const uint64_t seed = seedBase + uint64_t(k);
    PixelSampler dirs(method, findGenerator(ds.rng), seed, chunk, 1, (m.lobes & render::kSphereDirectionBits) != 0);
    dirs.startPixel(0);
    for (int i = 0; i < chunk && out.size() < size_t(total); ++i) {
      render::DiffuseDraw<> draw{&dirs, i, 0};
      HashedU u{hashWords({seed, uint64_t(i), 0x10be5ull})};
      render::LobeSample s;
      LobeDraw d;
      if (bsdf.sample(woL, draw, u, s)) {
        d.kind = kindOf(s);
        d.wiLocal = render::toVec3(s.wi), d.pdf = s.pdf, d.weight = toRgb(s.weight);
        d.haveH = s.haveH, d.hLocal = render::toVec3(s.h), d.fresnel = s.fresnel;
      }
      out.push_back(d);
    }
  }
  return out;
}

Evaluation evaluate(const render::Material& material, const Vec3& wo, const Vec3& wi, const DrawSettings& ds) {
  const render::Material m = finalized(material);
  const FullBsdf bsdf(m, {&findMethod(ds.method), ds.front});
  float pdf = 0;
  const render::V3 f = bsdf.evalPdf(toV3(wo), toV3(wi), pdf);
  return {toRgb(f), pdf};
}

double ggxD(double cosH, double alpha) {
  if (cosH <= 0) return 0;
  const double a2 = alpha * alpha, c2 = cosH * cosH, t = c2 * (a2 - 1) + 1;
  return a2 / (kPi * t * t);
}

double ggxG1(double cosV, double alpha) {
  const double c2 = cosV * cosV;
  if (c2 <= 0) return 0;
  const double tan2 = std::max(0.0, 1 - c2) / c2;
  return 2 / (1 + std::sqrt(1 + alpha * alpha * tan2));
}

double ggxF(const Vec3& wo, const Vec3& wi, double alpha) {
  if (wo.z <= 0 || wi.z <= 0) return 0;
  const Vec3 h = normalize(wo + wi);
  return ggxD(h.z, alpha) * ggxG1(wo.z, alpha) * ggxG1(wi.z, alpha) / (4 * wo.z * wi.z);
}

double ggxPdf(const Vec3& wo, const Vec3& wi, double alpha) {
  if (wo.z <= 0 || wi.z <= 0) return 0;
  const Vec3 h = normalize(wo + wi);
  return ggxD(h.z, alpha) * h.z / (4 * std::fabs(dot(wo, h)));
}

double ggxPdfFromHalf(const Vec3& wo, const Vec3& h, double alpha) {
  if (wo.z <= 0 || h.z <= 0) return 0;
  return ggxD(h.z, alpha) * h.z / (4 * std::fabs(dot(wo, h)));
}

double fresnelDielectric(double cosI, double eta) {
  const double sin2T = eta * eta * std::max(0.0, 1 - cosI * cosI);
  if (sin2T >= 1) return 1;
  const double cosT = std::sqrt(1 - sin2T);
  // Amplitude coefficients with n_t normalised to 1 and n_i = eta.
  const double rs = (eta * cosI - cosT) / (eta * cosI + cosT);
  const double rp = (eta * cosT - cosI) / (eta * cosT + cosI);
  return 0.5 * (rs * rs + rp * rp);
}

Rotation::Rotation(const Vec3& axis) {
  z = normalize(axis);
  const Vec3 other = std::fabs(z.z) < 0.9 ? Vec3{0, 0, 1} : Vec3{1, 0, 0};
  x = normalize(cross(other, z));
  y = cross(z, x);
}

double normalQuantileTwoSided(double p) {
  // P(|Z| > z) = erfc(z / sqrt 2).
  return std::sqrt(2.0) * boost::math::erfc_inv(p);
}

}  // namespace sph::test::verification
