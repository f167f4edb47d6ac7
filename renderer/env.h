// Image-based environment lights: radiance from infinitely far away, looked up in an image in
// one of two sphere parameterisations and importance-sampled by a piecewise-constant density in
// the image's own (u, v) square.
//
// Mappings (u, v in [0, 1]^2, v = 0 the image's first row; d a unit direction in the map's frame):
//  - equal-area: Clarberg's equal-area octahedral square <-> sphere map ("Fast Equal-Area Mapping
//    of the (Hemi)Sphere using SIMD", JGT 2008) in pbrt-v4's conventions (util/math.cpp
//    EqualAreaSquareToSphere / EqualAreaSphereToSquare: z up, the +z hemisphere the inner
//    diamond). Every texel has the solid angle 4 pi / (w h): pdf_solid = pdf_uv / (4 pi).
//  - latlong: Mitsuba 3's `envmap` direction <-> (u, v): u = atan2(d.x, -d.z) / (2 pi) (mod 1),
//    v = acos(d.y) / pi, y up. pdf_solid = pdf_uv / (2 pi^2 sin theta). Texels are cells: texel
//    (x, y) covers [x / w, (x + 1) / w) x [y / h, (y + 1) / h).
//  - mitsuba-latlong: the same directions, with Mitsuba 3's own lookup (src/emitters/envmap.cpp):
//    texels are grid points, texel (x, y) sits at u = (x + 0.5) / w, v = y / (h - 1) (the first
//    and last rows at the poles), the first column repeats after the last, and the radiance is
//    bilinear between the four surrounding texels. h >= 3 and w >= 2, as Mitsuba requires.
// For equal-area and latlong the radiance is the nearest texel's value (as pbrt-v4's image
// infinite light looks it up), so the map is piecewise constant over its texels. The sampling
// density is piecewise constant over the cells (the texels; for mitsuba-latlong the w x (h - 1)
// cells between grid points), proportional to the mean of the three channels (positive wherever
// the radiance is not black; for mitsuba-latlong the largest of the cell's four corners, which
// bounds the bilinear radiance inside), times sin theta at the cell centre for the latlong
// mappings (Mitsuba's weighting): the Jacobian's variation inside a cell is what the estimator
// then carries. Mitsuba's own sampler is piecewise bilinear; the expected image is the same.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "image/image.h"
#include "renderer/vecmath.h"

namespace sph::render {

// An environment map and its sampling distribution take about 24 B per texel: 2^25 texels
// (8192 x 4096) is 0.8 GB, the most a scene may declare.
inline constexpr uint64_t kMaxEnvironmentPixels = uint64_t(1) << 25;

enum class EnvMapping { EqualArea, LatLong, MitsubaLatLong };
std::string_view toString(EnvMapping);
// "equal-area" | "latlong" | "mitsuba-latlong"; throws std::invalid_argument
EnvMapping parseEnvMapping(std::string_view s);

struct Uv {
  float u = 0, v = 0;
};

V3 equalAreaSquareToSphere(Uv p);
Uv equalAreaSphereToSquare(V3 d);
V3 latLongToSphere(Uv p);
Uv sphereToLatLong(V3 d);

// A piecewise-constant density on [0, 1]^2 over nu x nv cells (row-major, v rows), sampled by
// its marginal in v and the conditional in u (each inverted linearly inside its cell).
class PiecewiseConstant2D {
 public:
  PiecewiseConstant2D() = default;
  // f >= 0, not all zero, f.size() == nu * nv.
  PiecewiseConstant2D(const std::vector<double>& f, int nu, int nv);
  // A point of [0, 1)^2 from (u1, u2) in [0, 1)^2, and its density.
  Uv sample(float u1, float u2, float& pdf) const;
  float pdf(Uv p) const;
  int nu() const { return nu_; }
  int nv() const { return nv_; }

 private:
  int nu_ = 0, nv_ = 0;
  std::vector<double> rowCdf_;   // nv + 1 values, 0 .. 1
  std::vector<double> colCdf_;   // per row nu + 1 values, 0 .. 1 (rows of zero mass: uniform)
  std::vector<float> density_;   // per cell: f / mean(f)
  static int find(const double* cdf, int n, double u);  // the cell i with cdf[i] <= u < cdf[i + 1]
};

class EnvironmentMap {
 public:
  // texels: linear RGB, finite and >= 0, not all black; toWorld: a rotation from the map's frame
  // to the world (the columns t, b, n are the images of x, y, z).
  EnvironmentMap(image::Image texels, EnvMapping mapping, const Frame& toWorld);

  EnvMapping mapping() const { return mapping_; }
  const image::Image& texels() const { return img_; }
  // Radiance seen along the world direction d (unit): the nearest texel, or Mitsuba's bilinear
  // lookup for mitsuba-latlong.
  V3 radiance(V3 d) const;
  struct Sample {
    V3 wi;       // world, unit
    V3 texel;    // radiance(wi)
    float pdf;   // pdf(wi), solid angle; 0: no sample
  };
  Sample sample(float u1, float u2) const;
  float pdf(V3 d) const;  // solid-angle density of sample() at the world direction d
  // Mean texel value over the sphere (by solid angle), and the illuminance (Rec. 709 luminance)
  // the map gives a surface facing the map's up axis (z for equal-area, y for the latlongs); for
  // mitsuba-latlong each grid point weighs the solid angle of its Voronoi band.
  V3 average() const { return average_; }
  double upIlluminance() const;

 private:
  image::Image img_;
  EnvMapping mapping_;
  Frame toWorld_;
  PiecewiseConstant2D dist_;
  V3 average_{0.f};
  Uv uvOf(V3 local) const;
  V3 dirOf(Uv p) const;
  V3 texel(Uv p) const;
  V3 bilinear(Uv p) const;
  V3 texelAt(int x, int y) const { return {img_.at(x, y, 0), img_.at(x, y, 1), img_.at(x, y, 2)}; }
  double texelSolidAngle(int x, int y) const;
  Uv texelPosition(int x, int y) const;
  bool gridTexels() const { return mapping_ == EnvMapping::MitsubaLatLong; }
  float halfTexelU() const { return 0.5f / float(img_.width); }
  std::vector<double> cellDensity() const;
  void checkTexels() const;
};

}  // namespace sph::render
