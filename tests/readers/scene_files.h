// The scene files the reader tests write, the message a scene's load fails with, and the
// comparison of two scenes (twins in two formats) that must render the same image.
#pragma once
#include <gtest/gtest.h>

#include <cstdint>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "renderer/render.h"
#include "tools/imgcheck/imgcheck.h"

namespace sph::test::readers {
using namespace sph::render;
using sph::render::render;  // the function, not the namespace
// Writes `text` to dir/name (bytes as given); returns the path.
inline std::string write(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir / name, std::ios::binary) << text;
  return (dir / name).string();
}

// The message loadScene(path) throws, or "" if it loads.
inline std::string errorOf(const std::string& path) {
  try {
    loadScene(path);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// Renders a at seedA and b at seedB with the same settings: imgcheck's per-pixel z-test of the two
// means with both variances passes (its defaults: alpha = 0.01 per pixel, 99 % of the pixels), and
// the image means agree within meanTolerance (a scale error shows there even where noise hides it
// per pixel). Returns a's render.
inline RenderOutput expectSameImage(const Scene& a, const Scene& b, RenderSettings st, uint64_t seedA, uint64_t seedB,
                                    double meanTolerance) {
  st.seed = seedA;
  RenderOutput ra = render(a, st);
  st.seed = seedB;
  const RenderOutput rb = render(b, st);
  const imgcheck::Result r = imgcheck::compare(ra.image, rb.image, rb.variance, &ra.variance, imgcheck::Options{});
  EXPECT_TRUE(r.ok) << "pass fraction " << r.passFraction() << ", max |z| " << r.maxAbsZ;
  double sumA = 0, sumB = 0;
  for (size_t i = 0; i < ra.image.rgb.size(); ++i) sumA += ra.image.rgb[i], sumB += rb.image.rgb[i];
  EXPECT_GT(sumA, 0);
  EXPECT_NEAR(sumA / sumB, 1, meanTolerance) << "mean pixel values differ";
  return ra;
}

}  // namespace sph::test::readers
