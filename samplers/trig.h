// sin and cos of pi x for the maps' azimuths (phi = 2 pi u = pi (2u)). SLEEF's sincospi needs no
// range reduction of an irrational multiple, so it is both cheaper than sincos(2 pi u) and free
// of the rounding of 2 pi u; 3.5 ulp is far inside
// the library's 1e-12 tolerances.
#pragma once

namespace sph {

struct SinCos {
  double s, c;
};
SinCos sinCosPi(double x);

}  // namespace sph
