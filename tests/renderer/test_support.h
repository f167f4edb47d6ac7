// Test support of the renderer tests: tests/support/support.h, and small renders.
#pragma once
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

#include "renderer/render.h"
#include "tests/support/support.h"

namespace sph::test::renderer {
using namespace sph::render;
inline std::filesystem::path tempDir() { return sph::test::support::tempDir("sph-render-"); }
using sph::test::support::CommandResult;
using sph::test::support::floatHash;
using sph::test::support::readText;
using sph::test::support::runCommand;
using sph::test::support::scenePath;

inline void writeText(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

inline RenderSettings tiny(int w = 24, int h = 24, int spp = 4) {
  RenderSettings s;
  s.width = w, s.height = h, s.spp = spp, s.threads = 2;
  return s;
}

struct Mean {
  double value = 0, sigma = 0;  // mean over pixels and channels, and its standard error
};
// Mean of the image and its standard error from the per-pixel variance of the pixel means.
inline Mean imageMean(const RenderOutput& r) {
  const size_t n = r.image.rgb.size();
  double s = 0, v = 0;
  for (size_t i = 0; i < n; ++i) s += r.image.rgb[i], v += r.variance.rgb[i];
  return {s / double(n), std::sqrt(v) / double(n)};
}

}  // namespace sph::test::renderer
