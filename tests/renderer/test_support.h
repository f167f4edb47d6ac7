// Test support shared by the renderer tests: scenes, temporary folders, commands.
#pragma once
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>

#include "renderer/render.h"

namespace sph::render::test {

inline std::string scenePath(const std::string& rel) { return std::string(SPH_SOURCE_DIR) + "/scenes/" + rel; }

// A fresh temporary folder per test.
inline std::filesystem::path tempDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto d = std::filesystem::temp_directory_path() /
           ("sph-render-" + std::string(info->test_suite_name()) + "-" + info->name() + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

struct CommandResult {
  int status = -1;  // exit code, -1 if killed by a signal
  std::string out;  // standard output and error
};
// Runs `cmd` through the shell (append " 2>&1" to capture errors too).
inline CommandResult runCommand(const std::string& cmd) {
  CommandResult r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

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

}  // namespace sph::render::test
