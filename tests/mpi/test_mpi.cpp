// The tools under mpirun (2 and 3 ranks on the same machine, oversubscribed), compared bit for bit
// with one process; a killed rank; an interrupted job; checkpoints across rank counts.
#include <signal.h>

#include <chrono>
#include <set>
#include <vector>
#include <thread>

#include "tests/mpi/test_support.h"

namespace sph::test::mpi {
namespace {

namespace fs = std::filesystem;

std::string mpirun(int ranks) {
  return std::string(SPH_MPIEXEC) + " --allow-run-as-root --oversubscribe -np " + std::to_string(ranks) + " ";
}
std::string tool(const char* name) { return std::string(SPH_BIN_DIR) + "/" + name; }
std::string renderCmd(const std::string& args) {
  return tool("render") + " " + scenePath("cornell-box/cornell-box.json") + " --width 40 --height 30 --spp 8 " + args;
}

TEST(MpiRender, TwoAndThreeRanksGiveTheOneProcessImage) {
  const auto d = tempDir();
  ASSERT_EQ(run(renderCmd("--threads 2 -o " + (d / "one.exr").string()), d, "one"), 0);
  ASSERT_EQ(run(mpirun(2) + renderCmd("--threads 1 -o " + (d / "two.exr").string() + " --variance " +
                                      (d / "two-var.exr").string()),
                d, "two"),
            0)
      << readText(d / "two.err");
  ASSERT_EQ(run(mpirun(3) + renderCmd("--threads 2 -o " + (d / "three.exr").string()), d, "three"), 0)
      << readText(d / "three.err");
  expectSameExr((d / "one.exr").string(), (d / "two.exr").string());
  expectSameExr((d / "one.exr").string(), (d / "three.exr").string());
  std::map<std::string, std::string> md;
  (void)render::readExr((d / "three.exr").string(), &md);
  EXPECT_EQ(md["ranks"], "3");
  // Only rank 0 reports.
  const std::string out = readText(d / "three.out");
  EXPECT_EQ(out.find("render: "), out.rfind("render: ")) << out;
}

TEST(MpiRender, CheckpointResumesUnderAnotherRankCount) {
  const auto d = tempDir();
  const std::string ck = (d / "ref.ckpt").string();
  ASSERT_EQ(run(renderCmd("-o " + (d / "one.exr").string()), d, "one"), 0);
  ASSERT_EQ(run(mpirun(2) + renderCmd("--threads 1 --checkpoint " + ck + " -o " + (d / "a.exr").string()), d, "a"), 0)
      << readText(d / "a.err");
  // Keep the first half of the records (a job ended by a time limit), resume on 3 ranks.
  fs::resize_file(ck, fs::file_size(ck) / 2);
  ASSERT_EQ(run(mpirun(3) + renderCmd("--threads 1 --checkpoint " + ck + " -o " + (d / "b.exr").string()), d, "b"), 0)
      << readText(d / "b.err");
  EXPECT_NE(readText(d / "b.err").find("bands already done"), std::string::npos) << readText(d / "b.err");
  expectSameExr((d / "one.exr").string(), (d / "a.exr").string());
  expectSameExr((d / "one.exr").string(), (d / "b.exr").string());
}

TEST(MpiRender, MismatchedCheckpointEndsTheJobWithoutOutput) {
  const auto d = tempDir();
  const std::string ck = (d / "ref.ckpt").string();
  ASSERT_EQ(run(renderCmd("--checkpoint " + ck + " -o " + (d / "a.exr").string()), d, "a"), 0);
  const std::string out = (d / "b.exr").string();
  EXPECT_NE(run(mpirun(2) + renderCmd("--seed 7 --checkpoint " + ck + " -o " + out), d, "b"), 0);
  const std::string err = readText(d / "b.err");
  EXPECT_NE(err.find("made for other settings or another scene"), std::string::npos) << err;
  EXPECT_NE(err.find("rank 0 of 2: failed; ending all 2 ranks"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out));
}

// Starts `cmd` (through the shell, replaced by it) in the background; returns its pid.
pid_t spawn(const std::string& cmd, const fs::path& dir, const std::string& name) {
  const std::string full = "exec " + cmd + " > '" + (dir / (name + ".out")).string() + "' 2> '" +
                           (dir / (name + ".err")).string() + "'";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::execl("/bin/sh", "sh", "-c", full.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

// The pid of the child of `parent` that runs MPI rank `rank` (0 if none yet).
pid_t rankPid(pid_t parent, int rank) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string line;
    std::getline(stat, line);
    const size_t close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    char state;
    int ppid = 0;
    rest >> state >> ppid;
    if (ppid != parent) continue;
    const std::string env = readText(e.path() / "environ");
    const std::string want = std::string("OMPI_COMM_WORLD_RANK=") + std::to_string(rank);
    for (size_t p = 0; (p = env.find(want, p)) != std::string::npos; ++p)
      if ((p == 0 || env[p - 1] == '\0') && (p + want.size() == env.size() || env[p + want.size()] == '\0'))
        return pid_t(std::stoi(name));
  }
  return 0;
}

int waitExit(pid_t pid) {
  int st = 0;
  ::waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

// Waits until rank `rank` of the job `job` runs, lets it work `ms`, returns its pid.
pid_t rankRunning(pid_t job, int rank, int ms) {
  pid_t p = 0;
  for (int i = 0; i < 400 && !(p = rankPid(job, rank)); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(25));
  std::this_thread::sleep_for(std::chrono::milliseconds(ms));
  return p;
}

TEST(MpiRender, KilledRankEndsTheJobWithAClearMessageAndNoOutput) {
  const auto d = tempDir();
  const std::string out = (d / "a.exr").string();
  // Long enough (about 10 s of work) that the kill lands mid-render.
  const pid_t job = spawn(mpirun(2) + tool("render") + " " + scenePath("cornell-box/cornell-box.json") +
                              " --width 64 --height 48 --spp 8192 --threads 1 -o " + out,
                          d, "a");
  const pid_t victim = rankRunning(job, 1, 500);
  ASSERT_GT(victim, 0) << "rank 1 not found";
  ::kill(victim, SIGKILL);
  EXPECT_NE(waitExit(job), 0);
  const std::string err = readText(d / "a.err");
  EXPECT_NE(err.find("rank 1"), std::string::npos) << err;
  EXPECT_NE(err.find("signal 9"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(d))  // nor a temporary of it
    EXPECT_NE(e.path().extension(), ".exr") << e.path();
}

TEST(MpiRender, InterruptWritesAPartialImageAsOneProcessDoes) {
  const auto d = tempDir();
  const std::string out = (d / "a.exr").string();
  const pid_t job = spawn(mpirun(2) + tool("render") + " " + scenePath("cornell-box/cornell-box.json") +
                              " --width 64 --height 48 --spp 8192 --threads 1 -o " + out,
                          d, "a");
  ASSERT_GT(rankRunning(job, 1, 1500), 0);
  ::kill(job, SIGINT);  // what Ctrl-C on the terminal sends mpirun
  EXPECT_NE(waitExit(job), 0);
  const std::string err = readText(d / "a.err");
  EXPECT_NE(err.find("interrupted: partial image written to"), std::string::npos) << err;
  ASSERT_TRUE(fs::exists(out)) << err;
  std::map<std::string, std::string> md;
  (void)render::readExr(out, &md);
  EXPECT_EQ(md["partial"], "true");
  EXPECT_EQ(md["ranks"], "2");
}


// CSV text without the named columns (the timing columns differ between any two runs).
std::vector<std::vector<std::string>> csvWithout(const fs::path& p, const std::set<std::string>& drop) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(p);
  std::string line;
  std::vector<bool> keep;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::string cur;
    bool q = false;
    for (char c : line) {
      if (c == '"') q = !q;
      if (c == ',' && !q) f.push_back(cur), cur.clear();
      else cur += c;
    }
    f.push_back(cur);
    if (keep.empty())
      for (const std::string& h : f) keep.push_back(!drop.count(h));
    std::vector<std::string> k;
    for (size_t i = 0; i < f.size() && i < keep.size(); ++i)
      if (keep[i]) k.push_back(f[i]);
    rows.push_back(k);
  }
  return rows;
}

const std::set<std::string> kRunTiming = {"seconds", "cpu_seconds", "paths_per_s"};
const std::set<std::string> kSummaryTiming = {"seconds", "paths_per_s", "efficiency", "wall_seconds", "cpu_seconds"};

std::string studyCmd(const fs::path& out, const std::string& spp = "1,4,16", int seeds = 2) {
  return tool("convergence") + " " + scenePath("cornell-box/cornell-box.json") +
         " --width 16 --height 12 --max-depth 3 --no-plots --samplers cosine,quad-sep --rngs mt19937,halton --spp " +
         spp + " --seeds " + std::to_string(seeds) + " --reference-spp 256 --threads 1 --out " + out.string();
}

void expectSameStudy(const fs::path& a, const fs::path& b) {
  const auto ra = csvWithout(a / "runs.csv", kRunTiming), rb = csvWithout(b / "runs.csv", kRunTiming);
  EXPECT_GT(ra.size(), 1u);
  EXPECT_EQ(ra, rb) << a << " vs " << b;
  EXPECT_EQ(csvWithout(a / "summary.csv", kSummaryTiming), csvWithout(b / "summary.csv", kSummaryTiming));
  EXPECT_TRUE(fs::exists(b / "report.md"));
  size_t images = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (e.path().extension() != ".exr") continue;
    const fs::path rel = fs::relative(e.path(), a);
    ASSERT_TRUE(fs::exists(b / rel)) << rel;
    expectSameExr(e.path().string(), (b / rel).string());
    ++images;
  }
  EXPECT_GT(images, 2u);
}

TEST(MpiStudy, TwoAndThreeRanksGiveTheOneProcessStudy) {
  const auto d = tempDir();
  ASSERT_EQ(run(studyCmd(d / "one"), d, "one"), 0) << readText(d / "one.err");
  ASSERT_EQ(run(mpirun(2) + studyCmd(d / "two"), d, "two"), 0) << readText(d / "two.err");
  ASSERT_EQ(run(mpirun(3) + studyCmd(d / "three"), d, "three"), 0) << readText(d / "three.err");
  expectSameStudy(d / "one", d / "two");
  expectSameStudy(d / "one", d / "three");
}

size_t lineCount(const fs::path& p) {
  std::ifstream in(p);
  size_t n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

TEST(MpiStudy, KilledJobResumesToTheOneProcessStudy) {
  const auto d = tempDir();
  const std::string spp = "1..256";
  ASSERT_EQ(run(studyCmd(d / "one", spp, 3), d, "one"), 0) << readText(d / "one.err");
  const size_t total = lineCount(d / "one" / "runs.csv");
  // Kill rank 1 once a few runs are stored.
  const pid_t job = spawn(mpirun(2) + studyCmd(d / "two", spp, 3), d, "a");
  const pid_t victim = rankRunning(job, 1, 0);
  ASSERT_GT(victim, 0);
  for (int i = 0; i < 4000 && lineCount(d / "two" / "runs.csv") < 6; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(victim, SIGKILL);
  EXPECT_NE(waitExit(job), 0);
  const size_t kept = lineCount(d / "two" / "runs.csv");
  EXPECT_LT(kept, total) << "the job finished before the kill; the test proves nothing";
  EXPECT_FALSE(fs::exists(d / "two" / "report.md"));
  // Resume on another rank count.
  ASSERT_EQ(run(mpirun(3) + studyCmd(d / "two", spp, 3), d, "b"), 0) << readText(d / "b.err");
  EXPECT_NE(readText(d / "b.err").find("already in"), std::string::npos);
  expectSameStudy(d / "one", d / "two");
}

TEST(MpiDiscrepancy, EvalOnTwoAndThreeRanksEqualsOneProcess) {
  const auto d = tempDir();
  const std::string pts = (d / "p.csv").string();
  ASSERT_EQ(run(tool("discrepancy") + " points --method fibonacci --rng halton --n 5000 -o " + pts, d, "p"), 0);
  ASSERT_EQ(run(tool("discrepancy") + " eval " + pts, d, "one"), 0);
  ASSERT_EQ(run(mpirun(2) + tool("discrepancy") + " eval " + pts, d, "two"), 0) << readText(d / "two.err");
  ASSERT_EQ(run(mpirun(3) + tool("discrepancy") + " eval " + pts, d, "three"), 0) << readText(d / "three.err");
  const std::string one = readText(d / "one.out");
  ASSERT_NE(one.find("D 0."), std::string::npos) << one;
  // All 17 digits: the engine's task accumulators are combined in the same order.
  EXPECT_EQ(readText(d / "two.out"), one);
  EXPECT_EQ(readText(d / "three.out"), one);
}

// Standard input reaches rank 0 only, and every rank reads the point file itself: under MPI '-' is
// refused with a message that says so (rank 1 used to report "<stdin>: no points").
TEST(MpiDiscrepancy, StandardInputIsRefusedUnderMpi) {
  const auto d = tempDir();
  const std::string pts = (d / "p.csv").string();
  ASSERT_EQ(run(tool("discrepancy") + " points --method fibonacci --rng halton --n 500 -o " + pts, d, "p"), 0);
  ASSERT_EQ(run(tool("discrepancy") + " eval - < " + pts, d, "one"), 0) << readText(d / "one.err");
  EXPECT_NE(run(mpirun(2) + tool("discrepancy") + " eval - < " + pts, d, "two"), 0);
  const std::string err = readText(d / "two.err");
  EXPECT_NE(err.find("standard input ('-') cannot be read by the 2 MPI ranks"), std::string::npos) << err;
  EXPECT_EQ(err.find("no points"), std::string::npos) << err;
}

}  // namespace
}  // namespace sph::test::mpi
