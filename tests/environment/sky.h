// The analytic skies of the bundled environment scenes (scenes/env-sky), as radiance in a world
// direction (y up). skyRadiance: a blue gradient above the horizon, a grey ground, and a small sun
// disc 50 times brighter than the sky. softSkyRadiance: continuous everywhere (a broad glow instead
// of the sun disc, the ground blending into the horizon), so that maps of two different mappings
// agree to far below render noise: the textured twin scenes of two formats use it. skyMap() bakes
// either into a map of any mapping, at the texels' positions (cell centres; grid points for
// mitsuba-latlong).
#pragma once
#include <algorithm>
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

inline V3 softSkyRadiance(V3 d) {
  const V3 glowAxis = render::normalize(V3(-0.5f, 0.6f, 0.6f));
  const float c = std::max(0.0f, render::dot(d, glowAxis));
  const V3 glow = V3(3.0f, 2.7f, 2.1f) * std::pow(c, 8.0f);
  const V3 horizon(0.55f, 0.65f, 0.9f);
  if (d.y >= 0) return V3(0.3f, 0.5f, 1.0f) * (0.5f + 0.5f * d.y) + V3(0.4f) * (1.0f - d.y) + glow;
  return horizon * (1.0f + d.y) + V3(0.2f, 0.18f, 0.15f) * -d.y + glow;
}

// The equal-area map's frame has z up (pbrt-v4); the bundled scene's to_world turns it to y up.
inline render::Frame zUpToYUp() {
  render::Frame f;
  f.t = {1, 0, 0}, f.b = {0, 0, -1}, f.n = {0, 1, 0};
  return f;
}

inline image::Image skyMap(render::EnvMapping m, int w, int h, V3 (*radiance)(V3) = skyRadiance) {
  image::Image img;
  img.width = w, img.height = h;
  img.rgb.resize(img.values());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // Mitsuba's lookup puts texels at grid points, the first and last rows at the poles.
      const render::Uv p{(x + 0.5f) / w, m == render::EnvMapping::MitsubaLatLong ? float(y) / float(h - 1) : (y + 0.5f) / h};
      const V3 d = m == render::EnvMapping::EqualArea ? zUpToYUp().toWorld(render::equalAreaSquareToSphere(p))
                                                      : render::latLongToSphere(p);
      const V3 L = radiance(d);
      for (int c = 0; c < 3; ++c) img.rgb[(size_t(y) * w + x) * 3 + c] = L[c];
    }
  return img;
}

}  // namespace sph::test::environment
