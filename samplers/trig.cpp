#include "samplers/trig.h"

#include <sleef.h>

namespace sph {

SinCos sinCosPi(double x) {
  const Sleef_double2 r = Sleef_sincospi_u35(x);
  return {r.x, r.y};
}

}  // namespace sph
