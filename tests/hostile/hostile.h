// Shared by the hostile-input tests: temporary folders, files with exact bytes, running the tools.
#pragma once
#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "renderer/render.h"

namespace sph::test::hostile {
namespace fs = std::filesystem;

inline std::string sourcePath(const std::string& rel) { return std::string(SPH_SOURCE_DIR) + "/" + rel; }

// A fresh temporary folder per test, removed when the test ends.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("sph-hostile-" + std::string(info->test_suite_name()) + "-" + info->name() + "-" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  fs::path operator/(const std::string& name) const { return path_ / name; }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

inline void writeBytes(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  ASSERT_TRUE(bool(out)) << p;
}

// The message of loadScene's exception ("" if it loaded).
inline std::string loadError(const fs::path& p) {
  try {
    (void)render::loadScene(p.string());
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

inline bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A triangle OBJ using material "m" from e.mtl; `head` goes before the mtllib line.
inline std::string triangleObj(const std::string& head = "") {
  return head + "mtllib e.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nusemtl m\nf 1 2 3\n";
}

// A minimal valid scene; `extra` is spliced into the top-level object.
inline std::string sceneJson(const std::string& extra = "") {
  return "{\n\"camera\": {\"position\": [0, 0, 3], \"look_at\": [0, 0, 0]},\n"
         "\"materials\": {\"w\": {\"diffuse\": 0.5}},\n"
         "\"meshes\": [{\"material\": \"w\", \"vertices\": [[-1,-1,0],[1,-1,0],[1,1,0]], \"triangles\": [[0,1,2]]}]" +
         extra + "\n}\n";
}

struct ToolRun {
  int status = -1;       // exit code, or -1 if killed by a signal
  int signal = 0;        // the signal that ended it, if any
  std::string out;       // stdout + stderr
  long maxRssKb = 0;     // peak resident memory of the process
  double seconds = 0;
};

// AddressSanitizer reserves terabytes of shadow memory and doubles resident memory: limits of the
// address space and peak-memory bounds do not apply to a sanitized build.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kAddressSanitizer = true;
#else
inline constexpr bool kAddressSanitizer = false;
#endif
#else
inline constexpr bool kAddressSanitizer = false;
#endif

// Runs argv[0] with the arguments (no shell), stdout and stderr to one capture; with
// addressSpaceBytes > 0 under that limit of virtual memory (as `ulimit -v`).
inline ToolRun runArgs(const std::vector<std::string>& argv, uint64_t addressSpaceBytes = 0) {
  const auto t0 = std::chrono::steady_clock::now();
  ToolRun r;
  const std::string outFile = (fs::temp_directory_path() / ("sph-hostile-out-" + std::to_string(::getpid()))).string();
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(outFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    ::dup2(fd, 1), ::dup2(fd, 2);
    if (addressSpaceBytes > 0) {
      const rlimit lim{rlim_t(addressSpaceBytes), rlim_t(addressSpaceBytes)};
      ::setrlimit(RLIMIT_AS, &lim);
    }
    std::vector<char*> a;
    for (const std::string& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    ::execv(a[0], a.data());
    ::_exit(127);
  }
  int st = 0;
  rusage ru{};
  ::wait4(pid, &st, 0, &ru);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.maxRssKb = ru.ru_maxrss;
  if (WIFEXITED(st)) r.status = WEXITSTATUS(st);
  if (WIFSIGNALED(st)) r.signal = WTERMSIG(st);
  std::ifstream in(outFile, std::ios::binary);
  r.out.assign(std::istreambuf_iterator<char>(in), {});
  fs::remove(outFile);
  return r;
}

// Splits a test's argument string at spaces (test-made paths contain none).
inline std::vector<std::string> splitArgs(const std::string& exe, const std::string& args) {
  std::vector<std::string> v{exe};
  std::istringstream in(args);
  std::string a;
  while (in >> a) v.push_back(a);
  return v;
}

inline ToolRun render(const std::string& args) { return runArgs(splitArgs(SPH_RENDER_EXE, args)); }
#ifdef SPH_CONVERGENCE_EXE
inline ToolRun convergence(const std::string& args) { return runArgs(splitArgs(SPH_CONVERGENCE_EXE, args)); }
#endif

}  // namespace sph::test::hostile
