// The common layer (common/): string splitting, formatting, hashing, the CPU clock, all-or-nothing
// output files, stale temporaries, signal clean-up, and the rule that no output aliases an input.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "common/clock.h"
#include "common/files.h"
#include "common/hash.h"
#include "common/signals.h"
#include "common/strings.h"
#include "tests/support/support.h"

namespace sph::test::common {
namespace fs = std::filesystem;
using namespace sph;

namespace {

void put(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// Names in `dir` that look like temporaries of this layer.
std::vector<std::string> temporariesIn(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.find(".tmp") != std::string::npos) out.push_back(e.path().string());
  }
  return out;
}

class CommonFiles : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() / ("sph-common-" + std::to_string(::getpid()) + "-" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
};

// A PID that certainly names no running process: a child that has exited and been reaped.
pid_t deadPid() {
  const pid_t p = ::fork();
  if (p == 0) ::_exit(0);
  int st = 0;
  ::waitpid(p, &st, 0);
  return p;
}

}  // namespace

TEST(CommonStrings, SplitTrimmedKeepsOrDropsEmptyFields) {
  using V = std::vector<std::string>;
  EXPECT_EQ(splitTrimmed("", ',', EmptyFields::Keep), V{});
  EXPECT_EQ(splitTrimmed(" a , b\t,c\r", ',', EmptyFields::Keep), (V{"a", "b", "c"}));
  EXPECT_EQ(splitTrimmed("a,,b,", ',', EmptyFields::Keep), (V{"a", "", "b", ""}));
  EXPECT_EQ(splitTrimmed("a,, ,b,", ',', EmptyFields::Drop), (V{"a", "b"}));
  EXPECT_EQ(splitTrimmed(",", ',', EmptyFields::Keep), (V{"", ""}));
  EXPECT_EQ(splitTrimmed("x|y", '|', EmptyFields::Drop), (V{"x", "y"}));
  EXPECT_EQ(trimBlanks(" \t x y \r"), "x y");
}

TEST(CommonStrings, FmtDoubleRoundTripsAndHonoursPrecision) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 1000; ++i) {
    double v;
    const uint64_t bits = rng();
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v)) continue;
    EXPECT_EQ(std::strtod(fmtDouble(v).c_str(), nullptr), v) << fmtDouble(v);
  }
  EXPECT_EQ(fmtDouble(0.1, 6), "0.1");
  EXPECT_EQ(fmtDouble(1.0 / 3.0, 6), "0.333333");
  EXPECT_EQ(hex64(0xabcull), "0000000000000abc");
  EXPECT_EQ(hex64(0x1234567890abcdefull, 8), "90abcdef");
}

TEST(CommonHash, Fnv1a64MatchesPublishedValues) {
  // Test vectors of the FNV reference (Fowler, Noll, Vo).
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ull);
  EXPECT_EQ(fnv1a64("bar", fnv1a64("foo")), fnv1a64("foobar"));  // continues a digest
  EXPECT_EQ(fnv1a64Bytes("foobar", 6), fnv1a64("foobar"));
}

// The wide digest: every byte and the length matter (in the 32-byte blocks and in the tail), and
// a seed continues it.
TEST(CommonHash, WideDigestSeesEveryByteAndTheLength) {
  EXPECT_EQ(wideDigest64("", 0), wideDigest64("", 0));
  std::string s(100, 'x');
  const uint64_t base = wideDigest64(s.data(), s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    std::string t = s;
    t[i] ^= 1;
    EXPECT_NE(wideDigest64(t.data(), t.size()), base) << "byte " << i;
  }
  EXPECT_NE(wideDigest64(s.data(), 99), base);
  EXPECT_NE(wideDigest64(std::string(101, 'x').data(), 101), base);
  EXPECT_NE(wideDigest64(s.data(), s.size(), 1), base);
  const std::string zeros(64, '\0');
  EXPECT_NE(wideDigest64(zeros.data(), 32), wideDigest64(zeros.data(), 64));  // zero words still count
}

TEST(CommonClock, ProcessCpuSecondsGrowsWithWork) {
  const double t0 = processCpuSeconds();
  volatile double x = 0;
  while (processCpuSeconds() - t0 < 0.02) x = x + std::sqrt(x + 1.0);
  const double t1 = processCpuSeconds();
  EXPECT_GE(t0, 0.0);
  EXPECT_GE(t1 - t0, 0.02);
  EXPECT_LT(t1 - t0, 5.0);
}

TEST_F(CommonFiles, WriteFileAtomicallyReplacesAndLeavesNoTemporary) {
  const fs::path f = dir / "a.txt";
  put(f, "old");
  writeFileAtomically(f.string(), "new contents");
  EXPECT_EQ(sph::test::support::readText(f), "new contents");
  EXPECT_TRUE(temporariesIn(dir).empty());
}

TEST_F(CommonFiles, OneFailingOutputLeavesEveryTargetUntouched) {
  const fs::path good = dir / "good.exr", other = dir / "other.csv";
  put(good, "GOOD");
  put(other, "OTHER");
  {
    OutputSet out;
    out.stageText(good.string(), "replacement");
    out.stageText(other.string(), "replacement");
    EXPECT_THROW(out.stage((dir / "bad.png").string(),
                           [](const std::string& tmp) {
                             put(tmp, "half");
                             throw std::runtime_error("disk full");
                           }),
                 std::runtime_error);
    // Not committed: the set goes out of scope.
  }
  EXPECT_EQ(sph::test::support::readText(good), "GOOD");
  EXPECT_EQ(sph::test::support::readText(other), "OTHER");
  EXPECT_FALSE(fs::exists(dir / "bad.png"));
  EXPECT_TRUE(temporariesIn(dir).empty());
  // The same outputs committed together: all replaced.
  OutputSet out;
  out.stageText(good.string(), "g2");
  out.stageText(other.string(), "o2");
  EXPECT_EQ(sph::test::support::readText(good), "GOOD");  // nothing renamed before commit()
  out.commit();
  EXPECT_EQ(sph::test::support::readText(good), "g2");
  EXPECT_EQ(sph::test::support::readText(other), "o2");
  EXPECT_TRUE(temporariesIn(dir).empty());
}

TEST_F(CommonFiles, AnOutputInAnUnwritablePlaceFailsTheWholeSet) {
  const fs::path good = dir / "good.txt";
  put(good, "GOOD");
  {
    OutputSet out;
    out.stageText(good.string(), "new");
    // /proc refuses new files even to root.
    EXPECT_THROW(out.stageText("/proc/sph-common-test.txt", "x"), std::runtime_error);
  }
  EXPECT_EQ(sph::test::support::readText(good), "GOOD");
  EXPECT_TRUE(temporariesIn(dir).empty());
}

TEST_F(CommonFiles, AFailedRenameReportsTheSystemsReason) {
  const fs::path target = dir / "t.txt";
  OutputSet out;
  out.stageText(target.string(), "x");
  // After staging, the target becomes a non-empty directory: rename(2) fails with EISDIR.
  fs::create_directories(target / "inner");
  try {
    out.commit();
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(std::strerror(EISDIR)), std::string::npos) << m;
    EXPECT_EQ(m.find("Success"), std::string::npos) << m;
  }
  EXPECT_TRUE(temporariesIn(dir).empty());
}

TEST_F(CommonFiles, ADirectoryAsOutputIsAClearErrorAndLeavesNothing) {
  fs::create_directories(dir / "out");
  try {
    writeFileAtomically((dir / "out").string(), "x");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(temporariesIn(dir).empty());
  EXPECT_FALSE(fs::exists(dir / "out.tmp"));
  EXPECT_THROW(checkOutputPath("-o", (dir / "missing" / "x.exr").string()), std::runtime_error);
  EXPECT_THROW(checkOutputPath("-o", ""), std::runtime_error);
  EXPECT_NO_THROW(checkOutputPath("-o", (dir / "x.exr").string()));
}

TEST_F(CommonFiles, StaleTemporariesOfDeadProcessesAreRemovedOthersKept) {
  const std::string target = (dir / "img.exr").string();
  const pid_t dead = deadPid();
  const fs::path stale = dir / (".img.tmp" + std::to_string(dead) + ".exr");
  const fs::path alive = dir / (".img.tmp" + std::to_string(::getppid()) + ".exr");  // our parent runs
  const fs::path otherName = dir / (".other.tmp" + std::to_string(dead) + ".exr");
  const fs::path notPid = dir / ".img.tmpabc.exr";
  for (const fs::path& p : {stale, alive, otherName, notPid}) put(p, "x");
  EXPECT_EQ(removeStaleTemporaries(target), 1);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(alive));
  EXPECT_TRUE(fs::exists(otherName));
  EXPECT_TRUE(fs::exists(notPid));
  // Writing the output cleans up after a killed earlier run by itself.
  put(stale, "x");
  writeFileAtomically(target, "data");
  EXPECT_FALSE(fs::exists(stale));
}

TEST_F(CommonFiles, SigtermInTheWriteWindowRemovesTheTemporary) {
  const fs::path target = dir / "out.exr";
  put(target, "OLD");
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  if (child == 0) {
    installInterruptHandlers();
    OutputSet out;
    out.stage(target.string(), [&](const std::string& tmp) {
      put(tmp, "partial");
      const char c = 'r';
      (void)!::write(ready[1], &c, 1);
      for (;;) ::pause();  // killed here, in the write window
    });
    ::_exit(0);
  }
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  EXPECT_FALSE(temporariesIn(dir).empty());
  ::kill(child, SIGTERM);
  int st = 0;
  ::waitpid(child, &st, 0);
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGTERM) << st;
  EXPECT_TRUE(temporariesIn(dir).empty());
  EXPECT_EQ(sph::test::support::readText(target), "OLD");
}

TEST(CommonSignals, FirstSigintOnlyRequestsAStop) {
  const pid_t child = ::fork();
  if (child == 0) {
    installInterruptHandlers();
    if (interruptRequested().load()) ::_exit(3);
    ::raise(SIGINT);
    ::_exit(interruptRequested().load() ? 0 : 4);
  }
  int st = 0;
  ::waitpid(child, &st, 0);
  ASSERT_TRUE(WIFEXITED(st)) << st;
  EXPECT_EQ(WEXITSTATUS(st), 0);
  // The second one ends the process.
  const pid_t c2 = ::fork();
  if (c2 == 0) {
    installInterruptHandlers();
    ::raise(SIGINT);
    ::raise(SIGINT);
    ::_exit(0);
  }
  ::waitpid(c2, &st, 0);
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGINT) << st;
  // After stopCatchingInterrupts() the first one does.
  const pid_t c3 = ::fork();
  if (c3 == 0) {
    installInterruptHandlers();
    stopCatchingInterrupts();
    ::raise(SIGINT);
    ::_exit(0);
  }
  ::waitpid(c3, &st, 0);
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGINT) << st;
}

TEST_F(CommonFiles, AliasingThroughSymlinksDotsAndHardLinksIsFound) {
  put(dir / "R.exr", "ref");
  fs::create_directories(dir / "sub");
  fs::create_symlink(dir / "R.exr", dir / "link.exr");
  fs::create_directory_symlink(dir / "sub", dir / "subl");
  fs::create_hard_link(dir / "R.exr", dir / "hard.exr");
  const std::string R = (dir / "R.exr").string();
  for (const fs::path& o : {dir / "R.exr", dir / "sub" / ".." / "R.exr", dir / "link.exr", dir / "hard.exr",
                            dir / "subl" / ".." / "R.exr"})
    EXPECT_THROW(checkNoAliasing({{"--reference", R}}, {{"-o", o.string()}}), std::runtime_error) << o;
  EXPECT_NO_THROW(checkNoAliasing({{"--reference", R}}, {{"-o", (dir / "S.exr").string()}}));
  try {
    checkNoAliasing({{"--reference", R}}, {{"-o", (dir / "S.exr").string()}, {"--variance", (dir / "subl" / ".." / "S.exr").string()}});
    // dir/subl/.. is dir (subl -> dir/sub, whose parent is dir): the two outputs are one file.
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("--variance"), std::string::npos) << m;
    EXPECT_NE(m.find("-o"), std::string::npos) << m;
  }
  EXPECT_NO_THROW(checkNoAliasing({{"--reference", ""}}, {{"-o", R + ".new"}, {"--preview", ""}}));
}

// Property: over random file layouts and spellings (absolute, "./", "x/..", directory and file
// symlinks, hard links), checkNoAliasing refuses exactly the sets where an output is the same file
// as an input or another output, and whenever it accepts, writing all outputs leaves every input
// intact. Ground truth is the construction itself, not the function under test.
TEST_F(CommonFiles, PropertyNoOutputEverAliasesAnInput) {
  std::mt19937_64 rng(20261215);
  auto pick = [&](size_t n) { return size_t(rng() % n); };
  fs::create_directories(dir / "a" / "deep");
  fs::create_directories(dir / "b");
  fs::create_directory_symlink(dir / "a", dir / "la");   // la -> a
  fs::create_directory_symlink(dir / "b", dir / "a" / "lb");  // a/lb -> b
  // Files by identity: 0..3 exist (inputs), 4..7 do not exist yet (new outputs).
  const std::vector<fs::path> home = {dir / "a" / "f0", dir / "b" / "f1", dir / "a" / "deep" / "f2", dir / "f3",
                                      dir / "a" / "n4", dir / "b" / "n5", dir / "n6", dir / "a" / "deep" / "n7"};
  // Every spelling of each identity.
  std::vector<std::vector<fs::path>> spell(home.size());
  for (size_t i = 0; i < home.size(); ++i) {
    const fs::path& h = home[i];
    spell[i].push_back(h);
    spell[i].push_back(h.parent_path() / "." / h.filename());
    spell[i].push_back(h.parent_path() / ".." / h.parent_path().filename() / h.filename());
  }
  spell[0].push_back(dir / "la" / "f0");
  spell[2].push_back(dir / "la" / "deep" / "f2");
  spell[1].push_back(dir / "a" / "lb" / "f1");
  spell[1].push_back(dir / "la" / "lb" / "f1");
  spell[4].push_back(dir / "la" / "n4");
  spell[5].push_back(dir / "la" / "lb" / "n5");
  spell[7].push_back(dir / "la" / "deep" / ".." / "deep" / "n7");
  // File symlinks and a hard link onto existing identities (an output written through one
  // replaces the link itself, so every trial lays them anew).
  auto reset = [&] {
    for (size_t i = 0; i < home.size(); ++i) {
      fs::remove(home[i]);
      if (i < 4) put(home[i], "input " + std::to_string(i));
    }
    for (const fs::path& l : {dir / "b" / "h1", dir / "s0", dir / "b" / "s3"}) fs::remove(l);
    fs::create_hard_link(home[1], dir / "b" / "h1");
    fs::create_symlink(home[0], dir / "s0");
    fs::create_symlink(home[3], dir / "b" / "s3");
  };
  reset();
  spell[1].push_back(dir / "b" / "h1");
  spell[0].push_back(dir / "s0");
  spell[3].push_back(dir / "b" / "s3");

  int refused = 0, accepted = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<PathParam> in, out;
    std::vector<size_t> inId, outId;
    const size_t nIn = 1 + pick(3), nOut = 1 + pick(3);
    for (size_t k = 0; k < nIn; ++k) {
      const size_t id = pick(4);
      inId.push_back(id);
      in.push_back({"--in" + std::to_string(k), spell[id][pick(spell[id].size())].string()});
    }
    for (size_t k = 0; k < nOut; ++k) {
      const size_t id = pick(home.size());
      outId.push_back(id);
      out.push_back({"--out" + std::to_string(k), spell[id][pick(spell[id].size())].string()});
    }
    bool alias = false;
    for (size_t k = 0; k < nOut; ++k) {
      for (size_t j : inId) alias |= outId[k] == j;
      for (size_t j = 0; j < k; ++j) alias |= outId[k] == outId[j];
    }
    bool threw = false;
    try {
      checkNoAliasing(in, out);
    } catch (const std::runtime_error&) {
      threw = true;
    }
    ASSERT_EQ(threw, alias) << "trial " << trial;
    if (threw) {
      ++refused;
      continue;
    }
    ++accepted;
    OutputSet files;
    for (size_t k = 0; k < nOut; ++k) files.stageText(out[k].path, "output " + std::to_string(k));
    files.commit();
    for (size_t k = 0; k < nIn; ++k) ASSERT_EQ(sph::test::support::readText(home[inId[k]]), "input " + std::to_string(inId[k])) << trial;
    for (size_t k = 0; k < nOut; ++k) ASSERT_EQ(sph::test::support::readText(out[k].path), "output " + std::to_string(k)) << trial;
    reset();
  }
  // Both outcomes occur often enough for the property to mean something.
  EXPECT_GT(refused, 50);
  EXPECT_GT(accepted, 50);
}

#ifdef DISCREPANCY_EXE
TEST_F(CommonFiles, DiscrepancyPointsIntoADirectoryIsAClearError) {
  fs::create_directories(dir / "D");
  const std::string log = (dir / "log.txt").string();
  const int st = std::system((std::string(DISCREPANCY_EXE) + " points --method cosine --rng mt19937 --n 4 -o " +
                              (dir / "D").string() + " > " + log + " 2>&1")
                                 .c_str());
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_NE(WEXITSTATUS(st), 0);
  const std::string out = sph::test::support::readText(log);
  EXPECT_NE(out.find("is a directory"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "D.tmp"));
  EXPECT_TRUE(fs::is_empty(dir / "D"));
  EXPECT_EQ(temporariesIn(dir).size(), 0u);
}
#endif

}  // namespace sph::test::common
