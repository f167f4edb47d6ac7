#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "tools/study/store.h"
#include "tests/support/support.h"

namespace sph::test::convergence {
namespace fs = std::filesystem;
using namespace sph::conv;

namespace {

fs::path tempDir(const std::string& name) { return sph::test::support::tempDir("sph-conv-" + name + "-"); }

RunKey key(int spp, uint64_t seed, const std::string& sampler = "quad-sep") {
  RunKey k;
  k.sceneHash = "abc123";
  k.sampler = sampler;
  k.rng = "halton";
  k.spp = spp;
  k.seed = seed;
  k.width = 64;
  k.height = 48;
  k.maxDepth = 8;
  k.integrator = "mis";
  k.effects = "auto";
  k.reference = "ref-cosine-pcg32-4096";
  k.code = "0123456789abcdef";
  return k;
}

RunRow row(const RunKey& k) {
  RunRow r;
  r.key = k;
  r.scene = "scenes/cornell.json";
  r.threads = 2;
  r.mse = 0.01 / k.spp + 1e-3 * double(k.seed);
  r.rmse = std::sqrt(r.mse);
  r.relMse = 0.1 / 3.0;
  r.mean = 0.123456789012345678;
  r.seconds = 0.001 * k.spp;
  r.cpuSeconds = 0.0019 * k.spp;
  r.paths = 3072u * k.spp;
  r.rays = 4 * r.paths;
  r.pathsPerSec = r.paths / r.seconds;
  r.dn = 0.0123;
  r.dnN = 12 * ((k.spp + 11) / 12);
  r.dnDomain = "hemisphere";
  r.image = "runs/x.exr";
  return r;
}

std::vector<RunKey> plan() {
  std::vector<RunKey> p;
  for (int spp : {1, 4, 16, 64})
    for (uint64_t seed = 0; seed < 3; ++seed) p.push_back(key(spp, seed));
  return p;
}

std::string readAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(ConvergenceStore, RowsRoundTripThroughTheFile) {
  const fs::path d = tempDir("roundtrip");
  RunRow a = row(key(4, 1));
  a.scene = "odd, \"name\".json";  // needs CSV quoting
  {
    CsvStore s((d / "runs.csv").string());
    EXPECT_TRUE(s.rows().empty());
    s.append(a);
    s.append(row(key(16, 2)));
    EXPECT_THROW(s.append(a), std::invalid_argument);
  }
  CsvStore s((d / "runs.csv").string());
  ASSERT_EQ(s.rows().size(), 2u);
  const RunRow& b = s.rows()[0];
  EXPECT_EQ(b.key.str(), a.key.str());
  EXPECT_EQ(b.scene, a.scene);
  EXPECT_EQ(b.mse, a.mse);  // %.17g round-trips exactly
  EXPECT_EQ(b.mean, a.mean);
  EXPECT_EQ(b.cpuSeconds, a.cpuSeconds);
  EXPECT_EQ(b.paths, a.paths);
  EXPECT_EQ(b.dnN, a.dnN);
  EXPECT_EQ(b.image, a.image);
  EXPECT_TRUE(s.has(a.key.str()));
  fs::remove_all(d);
}

// The acceptance test: an interrupted study resumes without repeating finished runs.
TEST(ConvergenceStore, ResumeDoesNotRepeatFinishedRuns) {
  const fs::path d = tempDir("resume");
  const std::string path = (d / "runs.csv").string();
  const std::vector<RunKey> p = plan();
  struct Interrupted {};
  std::vector<std::string> firstPass;
  {
    CsvStore s(path);
    EXPECT_THROW(runPending(s, p, [&](const RunKey& k, size_t i, size_t n) {
                   EXPECT_EQ(n, p.size());
                   if (i == 5) throw Interrupted{};  // Ctrl-C during the 6th run
                   firstPass.push_back(k.str());
                   return row(k);
                 }),
                 Interrupted);
    EXPECT_EQ(s.rows().size(), 5u);
  }
  std::vector<std::string> secondPass;
  {
    CsvStore s(path);  // a new process
    ASSERT_EQ(s.rows().size(), 5u);
    const size_t ran = runPending(s, p, [&](const RunKey& k, size_t, size_t n) {
      EXPECT_EQ(n, p.size() - 5);
      secondPass.push_back(k.str());
      return row(k);
    });
    EXPECT_EQ(ran, p.size() - 5);
  }
  std::set<std::string> first(firstPass.begin(), firstPass.end());
  for (const std::string& k : secondPass) EXPECT_EQ(first.count(k), 0u) << "repeated " << k;
  EXPECT_EQ(first.size() + secondPass.size(), p.size());
  {
    CsvStore s(path);
    EXPECT_EQ(s.rows().size(), p.size());
    size_t calls = 0;
    EXPECT_EQ(runPending(s, p, [&](const RunKey& k, size_t, size_t) {
                ++calls;
                return row(k);
              }),
              0u);
    EXPECT_EQ(calls, 0u);
    // Widening the study (more seeds) runs only the new keys.
    std::vector<RunKey> wider = p;
    wider.push_back(key(64, 3));
    wider.push_back(key(64, 3));  // listed twice, runs once
    EXPECT_EQ(runPending(s, wider, [&](const RunKey& k, size_t, size_t) { return row(k); }), 1u);
  }
  // One row per run in the file: header + 13 lines.
  const std::string text = readAll(path);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1 + 13);
  fs::remove_all(d);
}

TEST(ConvergenceStore, TornLastLineIsDroppedAndTheRunRedone) {
  const fs::path d = tempDir("torn");
  const std::string path = (d / "runs.csv").string();
  {
    CsvStore s(path);
    s.append(row(key(1, 0)));
    s.append(row(key(4, 0)));
  }
  const std::string torn = toCsvLine(row(key(16, 0)));
  {
    std::ofstream out(path, std::ios::app);
    out << torn.substr(0, torn.size() / 2);  // a crash in the middle of a write
  }
  {
    CsvStore s(path);
    EXPECT_EQ(s.droppedTorn(), 1u);
    EXPECT_EQ(s.rows().size(), 2u);
    EXPECT_FALSE(s.has(key(16, 0).str()));
    size_t calls = 0;
    runPending(s, {key(1, 0), key(4, 0), key(16, 0)}, [&](const RunKey& k, size_t, size_t) {
      ++calls;
      return row(k);
    });
    EXPECT_EQ(calls, 1u);
  }
  CsvStore s(path);
  EXPECT_EQ(s.droppedTorn(), 0u);
  EXPECT_EQ(s.rows().size(), 3u);
  fs::remove_all(d);
}

TEST(ConvergenceStore, MalformedFilesAreClearErrors) {
  const fs::path d = tempDir("malformed");
  const std::string path = (d / "runs.csv").string();
  { CsvStore s(path); s.append(row(key(1, 0))); }
  {
    std::ofstream out(path, std::ios::app);
    std::string bad = toCsvLine(row(key(4, 0)));
    bad.replace(bad.find(",4,"), 3, ",four,");  // the spp column
    out << bad;
  }
  try {
    CsvStore s(path);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("runs.csv:3"), std::string::npos) << m;
  }
  {
    std::ofstream out(path, std::ios::trunc);
    out << "key,some,other,layout\n";
  }
  try {
    CsvStore s(path);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("header"), std::string::npos) << e.what();
  }
  fs::remove_all(d);
}

TEST(ConvergenceStore, KeyCoversEverySettingButThreads) {
  const RunKey a = key(16, 1);
  for (int field = 0; field < 12; ++field) {
    RunKey b = a;
    switch (field) {
      case 0: b.sceneHash = "other"; break;
      case 1: b.sampler = "tri-sep"; break;
      case 2: b.rng = "mt19937"; break;
      case 3: b.spp = 32; break;
      case 4: b.seed = 2; break;
      case 5: b.width = 32; break;
      case 6: b.height = 32; break;
      case 7: b.maxDepth = 4; break;
      case 8: b.integrator = "bsdf"; break;
      case 9: b.effects = "sphere"; break;
      case 10: b.reference = "other-ref"; break;
      case 11: b.code = "fedcba9876543210"; break;
    }
    EXPECT_NE(a.str(), b.str()) << "field " << field;
  }
}

TEST(ConvergenceStore, SplitCsvLineHandlesQuotes) {
  EXPECT_EQ(splitCsvLine("a,\"b,c\",\"d\"\"e\",", "t"), (std::vector<std::string>{"a", "b,c", "d\"e", ""}));
  EXPECT_THROW(splitCsvLine("a,\"b", "t"), std::invalid_argument);
  EXPECT_THROW(splitCsvLine("a,\"b\"x", "t"), std::invalid_argument);
}

}  // namespace sph::test::convergence
