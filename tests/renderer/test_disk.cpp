// The analytic disk and its area light (renderer/disk.cpp, lights.h): the light's solid-angle
// density integrates to one over the disk and repeats itself at a hit, its next-event estimate
// of irradiance agrees with a brute-force one (a z-test), and the pbrt-v4 and Mitsuba 3 disk-light
// scenes give the analytic radiance a L r^2 / (h^2 + r^2) on the floor below the disk.
#include <cstdio>
#include <random>

#include "renderer/lights.h"
#include "renderer/rays.h"
#include "renderer/scene.h"
#include "samplers/registry.h"
#include "tests/renderer/test_support.h"

namespace sph::test::renderer {
using namespace sph::render;
using sph::render::render;  // the function, not the namespace
using sph::render::LightSampling;  // not sph::LightSampling of the samplers
namespace {

// A diffuse floor at z = 0 and one disk light facing down onto it; `disk` holds the transform
// directives and the Shape line.
std::shared_ptr<const Scene> diskScene(const std::string& disk) {
  const auto d = tempDir();
  writeText(d / "s.pbrt", "LookAt 3 0 0.3  0 0 0  0 0 1\nCamera \"perspective\"\nWorldBegin\n"
                          "Shape \"trianglemesh\" \"integer indices\" [0 1 2 0 2 3] \"point3 P\" [-20 -20 0 20 -20 0 20 20 0 -20 20 0]\n"
                          "AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [2 3 4]\nMaterial \"diffuse\" \"rgb reflectance\" [0 0 0]\n" +
                              disk + "\nAttributeEnd\n");
  return loadScene((d / "s.pbrt").string());
}

// A whole disk facing down at height 1, and an annulus sector under a rotation and a
// non-uniform scale (an elliptic one, tilted), also facing down.
const char* const kWhole = "ReverseOrientation\nShape \"disk\" \"float radius\" 0.5 \"float height\" 1";
const char* const kSector =
    "Translate 0.3 -0.2 1.5\nRotate 40 1 0.5 0\nScale 1.5 0.7 1\nReverseOrientation\n"
    "Shape \"disk\" \"float radius\" 0.8 \"float innerradius\" 0.3 \"float phimax\" 270 \"float height\" 0.2";

const Method& uniformMethod() { return findMethod("uniform"); }

// The solid-angle density of the disk light seen from p (normal +z), found by intersecting the
// ray p -> q and asking emitterPdf for the hit (0 if the ray does not hit the disk at q).
template <class LS>
double pdfAt(const Scene& s, const LS& ls, V3 p, V3 q) {
  const RayQuery<kAllEffects> rays(s);
  const V3 dir = normalize(q - p);
  Hit hit;
  if (!rays.intersect(p, dir, hit) || !hit.disk || length(hit.p - q) > 1e-4f * length(q - p)) return 0;
  return ls.emitterPdf(s.materials[hit.material], hit, dir, p, {0, 0, 1});
}

// The integral of the light's solid-angle density over the disk, as an area integral
// (pdf cos theta_q / d^2 dA) by the midpoint rule in the disk's object polar coordinates: 1.
TEST(DiskLight, SolidAngleDensityIntegratesToOneOverTheDisk) {
  for (const char* shape : {kWhole, kSector}) {
    const auto s = diskScene(shape);
    ASSERT_EQ(s->disks.size(), 1u);
    ASSERT_EQ(s->lights.size(), 1u);
    const Disk& dk = s->disks[0];
    const double objectArea = 0.5 * dk.phiMax * (double(dk.radius) * dk.radius - double(dk.innerRadius) * dk.innerRadius);
    const double areaScale = dk.area / objectArea;
    const V3 p{0.1f, 0.2f, 0};
    for (LightSelection sel : {LightSelection::Power, LightSelection::Uniform, LightSelection::Bvh}) {
      const LightSampler<kAllEffects> ls(*s, uniformMethod(), LightSampling::Area, sel);
      const int nr = 200, nphi = 400;
      const double dr = (dk.radius - dk.innerRadius) / double(nr), dphi = dk.phiMax / double(nphi);
      double sum = 0;
      for (int i = 0; i < nr; ++i)
        for (int j = 0; j < nphi; ++j) {
          const double r = dk.innerRadius + (i + 0.5) * dr, phi = (j + 0.5) * dphi;
          const V3 q = dk.pointAt(r * std::cos(phi), r * std::sin(phi));
          const V3 d = q - p;
          const double d2 = dot(d, d), cosQ = std::fabs(dot(dk.n, normalize(d)));
          sum += pdfAt(*s, ls, p, q) * cosQ / d2 * areaScale * r * dr * dphi;
        }
      EXPECT_NEAR(sum, 1.0, 2e-3) << shape << " " << toString(sel);
      std::printf("%s, %s: integral of the pdf %.6f\n", shape == kWhole ? "whole" : "sector", std::string(toString(sel)).c_str(), sum);
    }
  }
}

// sample() draws points on the disk (inside the annulus sector in object space) with the density
// emitterPdf gives the same point when a ray hits it.
TEST(DiskLight, SampledPointsLieOnTheDiskWithTheDensityOfAHit) {
  for (const char* shape : {kWhole, kSector}) {
    const auto s = diskScene(shape);
    const Disk& dk = s->disks[0];
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> unit(0, 1);
    for (LightSelection sel : {LightSelection::Power, LightSelection::Bvh}) {
      const LightSampler<kAllEffects> ls(*s, uniformMethod(), LightSampling::Area, sel);
      int checked = 0;
      for (int k = 0; k < 2000; ++k) {
        const V3 p{4 * unit(rng) - 2, 4 * unit(rng) - 2, 0};
        const LightSample x = ls.sample(p, {0, 0, 1}, unit(rng), unit(rng), unit(rng), [] { return DirectionSample{}; });
        if (!(x.pdf > 0)) continue;
        // The object point of q: on the plane, inside the radii and the angle.
        const double w[3] = {x.q.x, x.q.y, x.q.z};
        double o[3];
        for (int i = 0; i < 3; ++i)
          o[i] = dk.toObject[4 * i] * w[0] + dk.toObject[4 * i + 1] * w[1] + dk.toObject[4 * i + 2] * w[2] + dk.toObject[4 * i + 3];
        const double r = std::hypot(o[0], o[1]);
        EXPECT_NEAR(o[2], dk.height, 1e-5);
        EXPECT_LE(r, dk.radius * (1 + 1e-5));
        EXPECT_GE(r, dk.innerRadius * (1 - 1e-5));
        double phi = std::atan2(o[1], o[0]);
        if (phi < 0) phi += 2 * M_PI;
        EXPECT_LE(phi, dk.phiMax + 1e-5);
        const double again = pdfAt(*s, ls, p, x.q);
        if (again == 0) continue;  // q on the rim, where the ray may just miss
        EXPECT_NEAR(again, x.pdf, 1e-3 * x.pdf) << shape;
        ++checked;
      }
      EXPECT_GT(checked, 1000) << shape;
    }
  }
}

// Twelve disk lights of random placement, orientation, radii, angle, side and radiance next to
// emissive quads: from random shading points the density sample() reports is the one emitterPdf
// gives the hit of a ray towards the sampled point, for power, uniform and BVH selection and both
// light-sampling modes (disks are sampled by area in both), and the selection pmfs sum to at most 1.
TEST(DiskLight, ManyDisksAmongTrianglesKeepSampleAndHitDensitiesEqual) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(0, 1);
  std::string world;
  for (int i = 0; i < 12; ++i) {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "AttributeBegin\nTranslate %g %g %g\nRotate %g %g %g %g\nScale %g %g 1\n%s"
                  "AreaLightSource \"diffuse\" \"rgb L\" [%g %g %g] \"bool twosided\" %s\n"
                  "Shape \"disk\" \"float radius\" %g \"float innerradius\" %g \"float phimax\" %g\nAttributeEnd\n",
                  8 * u(rng) - 4, 8 * u(rng) - 4, 2 + 4 * u(rng), 360 * u(rng), u(rng) - 0.5, u(rng) - 0.5, u(rng) + 0.1,
                  0.5 + u(rng), 0.5 + u(rng), i % 3 == 0 ? "ReverseOrientation\n" : "", 10 * u(rng), u(rng), 1 + u(rng),
                  i % 4 == 1 ? "true" : "false", 0.2 + u(rng), i % 2 ? 0.1 * u(rng) : 0.0, i % 5 == 2 ? 200 : 360.0);
    world += buf;
  }
  world += "AreaLightSource \"diffuse\" \"rgb L\" [3 3 3]\nShape \"trianglemesh\" \"integer indices\" [0 1 2 0 2 3] "
           "\"point3 P\" [-1 -1 6 1 -1 6 1 1 6 -1 1 6]\n";
  const auto d = tempDir();
  writeText(d / "many.pbrt", "LookAt 0 -10 2  0 0 0  0 0 1\nCamera \"perspective\"\nWorldBegin\n" + world);
  const auto s = loadScene((d / "many.pbrt").string());
  ASSERT_EQ(s->disks.size(), 12u);
  for (LightSelection sel : {LightSelection::Power, LightSelection::Uniform, LightSelection::Bvh})
    for (LightSampling mode : {LightSampling::Area, LightSampling::SolidAngle}) {
      const LightSampler<kAllEffects> ls(*s, uniformMethod(), mode, sel);
      std::uniform_real_distribution<float> pos(-5, 5), unit(0, 1);
      int disks = 0;
      for (int k = 0; k < 3000; ++k) {
        const V3 p{pos(rng), pos(rng), pos(rng)};
        std::normal_distribution<float> g;
        const V3 n = normalize(V3{g(rng), g(rng), g(rng)});
        double sum = 0;
        for (size_t i = 0; i < s->lights.size(); ++i) sum += ls.selectionPmf(i, p, n);
        EXPECT_LE(sum, 1 + 1e-5);
        const LightSample x = ls.sample(p, n, unit(rng), unit(rng), unit(rng), [] { return DirectionSample{}; });
        if (!(x.pdf > 0) || s->lights[x.index].kind != LightRef::DiskL) continue;
        Hit hit;
        hit.p = x.q, hit.t = x.dist, hit.ng = x.nL, hit.disk = &s->disks[s->lights[x.index].a];
        const float again = ls.emitterPdf(s->materials[hit.disk->material], hit, x.wi, p, n);
        EXPECT_NEAR(again, x.pdf, 2e-3 * x.pdf) << toString(sel) << " " << toString(mode);
        ++disks;
      }
      EXPECT_GT(disks, 300) << toString(sel) << " " << toString(mode);
    }
}

// Irradiance at a floor point from the disk: next-event estimation (area sampling of the disk)
// against brute force (cosine-weighted directions, the exact ray-disk intersection counting the
// emitting side). Fixed seeds; |z| < 4 (two-sided significance 6e-5). For the whole disk also
// against pbrt-v4's analytic on-axis value pi L r^2 / (h^2 + r^2) at the point below its centre.
TEST(DiskLight, NextEventEstimateAgreesWithBruteForce) {
  for (const char* shape : {kWhole, kSector}) {
    const auto s = diskScene(shape);
    const LightSampler<kAllEffects> ls(*s, uniformMethod(), LightSampling::Area, LightSelection::Power);
    const RayQuery<kAllEffects> rays(*s);
    for (const V3 p : {V3{0, 0, 0}, V3{0.4f, -0.3f, 0}}) {
      std::mt19937 rng(11);
      std::uniform_real_distribution<double> unit(0, 1);
      const int n = 200000;
      double s1 = 0, q1 = 0, s2 = 0, q2 = 0;
      for (int k = 0; k < n; ++k) {
        const LightSample x = ls.sample(p, {0, 0, 1}, float(unit(rng)), float(unit(rng)), float(unit(rng)), [] { return DirectionSample{}; });
        const double e = x.pdf > 0 && x.wi.z > 0 ? x.Le.z * x.wi.z / x.pdf : 0;
        s1 += e, q1 += e * e;
        // Cosine-weighted direction: E = pi * mean(L over hits).
        const double r = std::sqrt(unit(rng)), phi = 2 * M_PI * unit(rng);
        const V3 w{float(r * std::cos(phi)), float(r * std::sin(phi)), float(std::sqrt(std::max(0.0, 1 - r * r)))};
        Hit hit;
        const double b = rays.intersect(p, w, hit) && hit.disk && dot(hit.ng, w) < 0 ? M_PI * 4 : 0;
        s2 += b, q2 += b * b;
      }
      const double m1 = s1 / n, m2 = s2 / n, v1 = (q1 / n - m1 * m1) / n, v2 = (q2 / n - m2 * m2) / n;
      const double z = (m1 - m2) / std::sqrt(v1 + v2);
      EXPECT_LT(std::fabs(z), 4.0) << shape << " at " << p.x << " " << p.y << ": NEE " << m1 << ", brute force " << m2;
      std::printf("%s at (%g, %g): NEE %.5f +- %.5f, brute force %.5f +- %.5f, z = %.2f\n", shape == kWhole ? "whole" : "sector",
                  double(p.x), double(p.y), m1, std::sqrt(v1), m2, std::sqrt(v2), z);
      EXPECT_GT(m1, 0.05);
      if (shape == kWhole && p.x == 0) {
        const double exact = M_PI * 4 * 0.25 / (1 + 0.25);
        EXPECT_LT(std::fabs(m1 - exact) / std::sqrt(v1), 4.0) << m1 << " vs " << exact;
        EXPECT_LT(std::fabs(m2 - exact) / std::sqrt(v2), 4.0) << m2 << " vs " << exact;
      }
    }
  }
}

// The centre pixel of both disk-light scenes sees the floor point below the disk: radiance
// a L r^2 / (h^2 + r^2) = 0.5 * 4 * 0.25 / 1.25 = 0.4. Every sample through the pixel centre
// (one floor point), MIS and BSDF-only paths, power and BVH light selection; |z| < 4 against the
// analytic value, and the two formats agree within noise (|z| < 4).
TEST(DiskLight, PbrtAndMitsubaScenesGiveTheAnalyticFloorRadiance) {
  const auto pb = loadScene(scenePath("pbrt/disk-light.pbrt")), mi = loadScene(scenePath("mitsuba/disk-light.xml"));
  ASSERT_EQ(pb->disks.size(), 1u);
  ASSERT_EQ(mi->disks.size(), 1u);
  EXPECT_NEAR(pb->disks[0].area, M_PI * 0.25, 1e-6);
  EXPECT_NEAR(mi->disks[0].area, M_PI * 0.25, 1e-6);
  EXPECT_NE(effectsSummary(*pb).find("disks=yes"), std::string::npos) << effectsSummary(*pb);
  for (Integrator integ : {Integrator::Mis, Integrator::Bsdf})
    for (LightSelection sel : {LightSelection::Power, LightSelection::Bvh}) {
      RenderSettings st;
      st.width = st.height = 33, st.spp = integ == Integrator::Mis ? 1024 : 16384, st.threads = 2;
      st.pixelSample = PixelSample::Center, st.integrator = integ, st.lightSelection = sel, st.maxDepth = 5;
      st.rowBegin = 16, st.rowEnd = 17;
      st.seed = 3;
      const RenderOutput a = render(*pb, st);
      st.seed = 4;
      const RenderOutput b = render(*mi, st);
      const size_t i = 3 * 16;  // pixel (16, 16) in the one rendered row
      for (int c = 0; c < 3; ++c) {
        const double va = a.image.rgb[i + size_t(c)], vb = b.image.rgb[i + size_t(c)];
        const double sa = std::sqrt(a.variance.rgb[i + size_t(c)]), sb = std::sqrt(b.variance.rgb[i + size_t(c)]);
        ASSERT_GT(sa, 0);
        EXPECT_LT(std::fabs(va - 0.4) / sa, 4.0) << "pbrt " << va << " +- " << sa;
        EXPECT_LT(std::fabs(vb - 0.4) / sb, 4.0) << "mitsuba " << vb << " +- " << sb;
        EXPECT_LT(std::fabs(va - vb) / std::hypot(sa, sb), 4.0) << va << " vs " << vb;
        EXPECT_LT(sa, 0.02);
        if (c == 0)
          std::printf("%s, %s: pbrt %.5f +- %.5f, mitsuba %.5f +- %.5f (exact 0.4)\n", integ == Integrator::Mis ? "mis" : "bsdf",
                      std::string(toString(sel)).c_str(), va, sa, vb, sb);
      }
    }
}

}  // namespace
}  // namespace sph::test::renderer
