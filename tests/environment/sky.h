// The analytic sky of the bundled environment scenes (scenes/env-sky): a blue gradient above
// the horizon, a grey ground, and a small sun disc 50 times brighter than the sky, as radiance in
// a world direction (y up). skyMap() bakes it into a map of either mapping, at texel centres.
#pragma once
#include <cmath>

#include "image/image.h"
#include "renderer/env.h"

namespace sph::test::environment {
using render::V3;

inline V3 skyRadiance(V3 d) {
  const V3 sun = render::normalize(V3(0.3f, 0.8f, 0.5f));
  if (render::dot(d, sun) > std::cos(0.15f)) return V3(50.0f, 45.0f, 35.0f);
  if (d.y < 0) return V3(0.2f, 0.18f, 0.15f);
  return V3(0.3f, 0.5f, 1.0f) * (0.5f + 0.5f * d.y) + V3(0.4f) * (1.0f - d.y);
}

// The equal-area map's frame has z up (pbrt-v4); the bundled scene's to_world turns it to y up.
inline render::Frame zUpToYUp() {
  render::Frame f;
  f.t = {1, 0, 0}, f.b = {0, 0, -1}, f.n = {0, 1, 0};
  return f;
}

inline image::Image skyMap(render::EnvMapping m, int w, int h) {
  image::Image img;
  img.width = w, img.height = h;
  img.rgb.resize(img.values());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const render::Uv p{(x + 0.5f) / w, (y + 0.5f) / h};
      const V3 d = m == render::EnvMapping::EqualArea ? zUpToYUp().toWorld(render::equalAreaSquareToSphere(p))
                                                      : render::latLongToSphere(p);
      const V3 L = skyRadiance(d);
      for (int c = 0; c < 3; ++c) img.rgb[(size_t(y) * w + x) * 3 + c] = L[c];
    }
  return img;
}

}  // namespace sph::test::environment
