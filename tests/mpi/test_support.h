// Test support of the distributed-layer tests: tests/support/support.h, and the comparison of
// two renders.
#pragma once
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "renderer/render.h"
#include "tests/support/support.h"

namespace sph::test::mpi {
inline std::filesystem::path tempDir() { return sph::test::support::tempDir("sph-mpi-"); }
using sph::test::support::readText;
using sph::test::support::scenePath;

// Runs `cmd` through the shell with stdout/stderr in dir/NAME.out|err; returns the exit status.
inline int run(const std::string& cmd, const std::filesystem::path& dir, const std::string& name) {
  const std::string full = cmd + " > '" + (dir / (name + ".out")).string() + "' 2> '" + (dir / (name + ".err")).string() + "'";
  const int st = std::system(full.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// Pixels (image and variance) identical bit for bit, metadata identical except timing and the
// rank count.
inline void expectSameExr(const std::string& a, const std::string& b) {
  std::map<std::string, std::string> ma, mb;
  const render::Image ia = render::readExr(a, &ma), ib = render::readExr(b, &mb);
  ASSERT_EQ(ia.width, ib.width);
  ASSERT_EQ(ia.height, ib.height);
  ASSERT_EQ(ia.rgb.size(), ib.rgb.size());
  size_t diff = 0;
  for (size_t i = 0; i < ia.rgb.size(); ++i) diff += std::memcmp(&ia.rgb[i], &ib.rgb[i], sizeof(float)) != 0;
  EXPECT_EQ(diff, 0u) << a << " vs " << b << ": values that differ in some bit";
  for (const char* k : {"renderSeconds", "renderCpuSeconds", "ranks"}) ma.erase(k), mb.erase(k);
  EXPECT_EQ(ma, mb) << a << " vs " << b;
}

}  // namespace sph::test::mpi
