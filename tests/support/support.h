// Test support shared by every test folder: the bundled scenes, shell commands, temporary
// folders, whole files, pi and the bit-exact hash of an image's floats.
#pragma once
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <numbers>
#include <string>
#include <vector>

namespace sph::test::support {
inline constexpr double kPi = std::numbers::pi;

#ifdef SPH_SOURCE_DIR
// A bundled scene: SPH_SOURCE_DIR/scenes/REL (the test target defines SPH_SOURCE_DIR).
inline std::string scenePath(const std::string& rel) { return std::string(SPH_SOURCE_DIR) + "/scenes/" + rel; }
#endif

struct CommandResult {
  int status = -1;  // exit code, -1 if killed by a signal or not started
  std::string out;  // standard output (and standard error if the command redirects it)
};

// Runs `cmd` through the shell (append " 2>&1" to capture errors too).
inline CommandResult runCommand(const std::string& cmd) {
  CommandResult r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return {-1, "popen failed: " + cmd};
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// A fresh temporary folder named after the running test (and the process, so parallel ctest runs
// of one binary do not collide).
inline std::filesystem::path tempDir(const std::string& prefix) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  auto d = std::filesystem::temp_directory_path() / (prefix + std::string(info->test_suite_name()) + "-" +
                                                     info->name() + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// The whole file ("" when it cannot be read: the test's comparison then fails and names it).
inline std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// FNV-1a over the bit patterns of the floats: equal hashes mean bit-identical images.
inline uint64_t floatHash(const std::vector<float>& v) {
  uint64_t h = 0xcbf29ce484222325ull;
  const auto* b = reinterpret_cast<const unsigned char*>(v.data());
  for (size_t i = 0; i < v.size() * sizeof(float); ++i) h = (h ^ b[i]) * 0x100000001b3ull;
  return h;
}

}  // namespace sph::test::support
