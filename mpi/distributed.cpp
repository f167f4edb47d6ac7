#include "mpi/distributed.h"

#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <thread>

#ifdef SPH_WITH_MPI
#include <mpi.h>
#endif

namespace sph::mpi {

namespace {

int g_rank = 0, g_size = 1;
bool g_active = false;  // MPI initialised by Session
std::atomic<uint64_t> g_bytes{0};  // message bytes this rank sent or received
std::atomic<bool> g_termPending{false};  // SIGTERM seen before a tool named its cancel flag
std::atomic<bool>* g_termFlag = nullptr;

extern "C" void onSigterm(int) {
  g_termPending.store(true);
  if (g_termFlag) g_termFlag->store(true);
  std::signal(SIGTERM, SIG_DFL);
}


// Local part of the farm: take tasks from the shared queue until it is empty or cancelled.
struct Queue {
  std::mutex mu;
  std::deque<int64_t> tasks;
  bool popFront(int64_t& t, const std::atomic<bool>* cancel) {
    std::lock_guard<std::mutex> lock(mu);
    if (tasks.empty() || (cancel && cancel->load())) return false;
    t = tasks.front();
    tasks.pop_front();
    return true;
  }
  bool popBack(int64_t& t, const std::atomic<bool>* cancel) {
    std::lock_guard<std::mutex> lock(mu);
    if (tasks.empty() || (cancel && cancel->load())) return false;
    t = tasks.back();
    tasks.pop_back();
    return true;
  }
};

#ifdef SPH_WITH_MPI
bool launchedByMpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

constexpr int kTagAssign = 11, kTagResult = 12, kTagCollective = 13;

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) {
    std::fprintf(stderr, "distributed: %s failed (MPI error %d); ending the job\n", what, rc);
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
}

// Open MPI's blocking calls busy-poll a core; a rank that waits (for a slow peer, for the end of
// the job) must leave the core to the ranks and threads still rendering.
void waitQuietly(MPI_Request& req) {
  int done = 0;
  for (auto pause = std::chrono::microseconds(20);; pause = std::min(pause * 2, std::chrono::microseconds(2000))) {
    check(MPI_Test(&req, &done, MPI_STATUS_IGNORE), "MPI_Test");
    if (done) return;
    std::this_thread::sleep_for(pause);
  }
}
void sendBytes(const std::string& b, int dest, int tag) {
  g_bytes += b.size();
  MPI_Request req;
  check(MPI_Isend(b.data(), int(b.size()), MPI_BYTE, dest, tag, MPI_COMM_WORLD, &req), "MPI_Isend");
  waitQuietly(req);
}
void sendTask(int64_t t, int dest) {
  g_bytes += sizeof t;
  MPI_Request req;
  check(MPI_Isend(&t, 1, MPI_INT64_T, dest, kTagAssign, MPI_COMM_WORLD, &req), "MPI_Isend");
  waitQuietly(req);
}
int64_t recvTask() {
  g_bytes += sizeof(int64_t);
  int64_t t = -1;
  MPI_Request req;
  check(MPI_Irecv(&t, 1, MPI_INT64_T, 0, kTagAssign, MPI_COMM_WORLD, &req), "MPI_Irecv");
  waitQuietly(req);
  return t;
}
// Waits for a message from `src` (or any source) with `tag` into `b` (and its sender); false if
// `stop` was set first.
bool recvBytesUnless(int src, int tag, const std::atomic<bool>& stop, std::string& b, int* from = nullptr) {
  MPI_Status st;
  int flag = 0;
  for (auto pause = std::chrono::microseconds(20);; pause = std::min(pause * 2, std::chrono::microseconds(1000))) {
    check(MPI_Iprobe(src, tag, MPI_COMM_WORLD, &flag, &st), "MPI_Iprobe");
    if (flag) break;
    if (stop.load()) return false;
    std::this_thread::sleep_for(pause);
  }
  int n = 0;
  MPI_Get_count(&st, MPI_BYTE, &n);
  b.assign(size_t(n), '\0');
  g_bytes += size_t(n);
  check(MPI_Recv(b.data(), n, MPI_BYTE, st.MPI_SOURCE, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
  if (from) *from = st.MPI_SOURCE;
  return true;
}
std::string recvBytes(int src, int tag) {
  static const std::atomic<bool> never{false};
  std::string b;
  recvBytesUnless(src, tag, never, b);
  return b;
}
#endif

}  // namespace

Session::Session(int& argc, char**& argv, bool cancellable) {
  (void)argc, (void)argv;
  // From the start, so that a job ended while it loads its inputs still ends cleanly.
  if (cancellable) std::signal(SIGTERM, onSigterm);
#ifdef SPH_WITH_MPI
  if (!launchedByMpi()) return;
  int provided = 0;
  // Rank 0 calls MPI from its farm thread while the main thread renders (never both at once).
  if (MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS) {
    std::fprintf(stderr, "distributed: MPI_Init_thread failed\n");
    std::exit(1);
  }
  g_active = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  if (provided < MPI_THREAD_SERIALIZED && g_size > 1) {
    std::fprintf(stderr, "distributed: this MPI library does not support MPI_THREAD_SERIALIZED\n");
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
#endif
}

Session::~Session() {
#ifdef SPH_WITH_MPI
  if (g_active) MPI_Finalize();
#endif
}

int Session::fail(int code) {
#ifdef SPH_WITH_MPI
  if (g_active && g_size > 1) {
    std::fprintf(stderr, "%sfailed; ending all %d ranks (no output is written)\n", who().c_str(), g_size);
    std::fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, code);
  }
#endif
  return code;
}

QuietOtherRanks::QuietOtherRanks() {
  if (g_rank == 0) return;
  std::fflush(stderr);
  const int null = ::open("/dev/null", O_WRONLY);
  if (null < 0) return;
  saved_ = ::dup(2);
  ::dup2(null, 2);
  ::close(null);
}
QuietOtherRanks::~QuietOtherRanks() {
  if (saved_ < 0) return;
  std::fflush(stderr);
  ::dup2(saved_, 2);
  ::close(saved_);
}

uint64_t bytesExchanged() { return g_bytes.load(); }
int rank() { return g_rank; }
int size() { return g_size; }
std::string who() {
  return g_size > 1 ? "rank " + std::to_string(g_rank) + " of " + std::to_string(g_size) + ": " : "";
}

void cancelOnSigterm(std::atomic<bool>* flag) {
  g_termFlag = flag;
  std::signal(SIGTERM, onSigterm);
  if (g_termPending.load()) flag->store(true);
}

#ifdef SPH_WITH_MPI
namespace {

using RunFn = std::function<std::string(int64_t)>;
using ResultFn = std::function<void(int64_t, const std::string&)>;

// Worker: run what arrives until the end marker; every result also asks for the next task.
void farmWorker(const RunFn& run, const std::atomic<bool>* cancel) {
  for (int64_t t; (t = recvTask()) >= 0;) {
    Writer w;
    w.put(t);
    const bool skip = cancel && cancel->load();
    w.put(uint8_t(skip));
    if (!skip) w.bytes += run(t);
    sendBytes(w.bytes, 0, kTagResult);
  }
}

// Rank 0: a server thread answers the other ranks at once and queues their results; the main
// thread runs tasks and hands every result to onResult, so run and onResult never race. Rank 0
// takes its tasks from the back of the order (the short end of a longest-first order), so it
// gets back to the queued results soon.
class RankZeroFarm {
 public:
  RankZeroFarm(Queue& q, const std::atomic<bool>* cancel) : q_(q), cancel_(cancel), serverDone_(g_size == 1) {
    if (g_size > 1) server_ = std::thread([this] { serve(); });
  }
  ~RankZeroFarm() { stop(); }
  // Hands every queued result to onResult; returns how many.
  size_t drain(const ResultFn& onResult) {
    size_t n = 0;
    std::unique_lock<std::mutex> lock(mu_);
    while (!results_.empty()) {
      auto [t, b] = std::move(results_.front());
      results_.pop_front();
      lock.unlock();
      onResult(t, b);
      ++n;
      lock.lock();
    }
    return n;
  }
  // Waits for the other ranks' results until the server has sent every end marker.
  size_t drainUntilDone(const ResultFn& onResult) {
    size_t n = 0;
    for (;;) {
      n += drain(onResult);
      std::unique_lock<std::mutex> lock(mu_);
      if (serverDone_ && results_.empty()) break;
      cv_.wait(lock, [&] { return serverDone_ || !results_.empty(); });
    }
    return n;
  }
  void stop() {
    stopServer_ = true;
    if (server_.joinable()) server_.join();
  }
  void join() {
    if (server_.joinable()) server_.join();
  }

 private:
  void feed(int w, std::vector<int>& outstanding, int& open) {
    int64_t t;
    if (q_.popFront(t, cancel_)) {
      sendTask(t, w);
      ++outstanding[size_t(w)];
    } else if (outstanding[size_t(w)] == 0) {
      sendTask(-1, w);
      --open;
    }
  }
  void serve() {
    std::vector<int> outstanding(size_t(g_size), 0);
    int open = g_size - 1;  // workers not yet sent the end marker
    // A first task for every rank, then the one queued ahead (few tasks: spread, not queued).
    for (int round = 0; round < 2; ++round)
      for (int w = 1; w < g_size; ++w)
        if (round == 0 || outstanding[size_t(w)] > 0) feed(w, outstanding, open);
    while (open > 0) {
      int from = 0;
      std::string b;
      if (!recvBytesUnless(MPI_ANY_SOURCE, kTagResult, stopServer_, b, &from)) break;
      Reader r(b);
      const auto t = r.get<int64_t>();
      const bool skipped = r.get<uint8_t>() != 0;
      --outstanding[size_t(from)];
      if (!skipped) {
        std::lock_guard<std::mutex> lock(mu_);
        results_.emplace_back(t, b.substr(sizeof(int64_t) + 1));
      }
      cv_.notify_one();
      feed(from, outstanding, open);
    }
    std::lock_guard<std::mutex> lock(mu_);
    serverDone_ = true;
    cv_.notify_one();
  }

  Queue& q_;
  const std::atomic<bool>* cancel_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<std::pair<int64_t, std::string>> results_;
  bool serverDone_;
  std::atomic<bool> stopServer_{false};
  std::thread server_;
};

}  // namespace
#endif

size_t farm(const std::vector<int64_t>& order, const std::function<std::string(int64_t)>& run,
            const std::function<void(int64_t, const std::string&)>& onResult, const std::atomic<bool>* cancel) {
#ifdef SPH_WITH_MPI
  if (g_size > 1 && g_rank != 0) {
    farmWorker(run, cancel);
    return 0;
  }
#endif
  Queue q;
  q.tasks.assign(order.begin(), order.end());
  size_t received = 0;
#ifdef SPH_WITH_MPI
  RankZeroFarm f(q, cancel);
  try {
    for (int64_t t; received += f.drain(onResult), q.popBack(t, cancel);) {
      const std::string b = run(t);
      onResult(t, b);
      ++received;
    }
    received += f.drainUntilDone(onResult);
  } catch (...) {
    // An interrupted or failed task on rank 0: keep what has arrived, stop serving, report.
    f.stop();
    try {
      f.drain(onResult);
    } catch (...) {
    }
    throw;
  }
  f.join();
#else
  for (int64_t t; q.popBack(t, cancel);) {
    const std::string b = run(t);
    onResult(t, b);
    ++received;
  }
#endif
  return received;
}

std::string broadcast(const std::string& bytes) {
#ifdef SPH_WITH_MPI
  if (g_size > 1) {
    if (g_rank == 0) {
      for (int r = 1; r < g_size; ++r) sendBytes(bytes, r, kTagCollective);
      return bytes;
    }
    return recvBytes(0, kTagCollective);
  }
#endif
  return bytes;
}

std::vector<std::string> gather(const std::string& bytes) {
  std::vector<std::string> all;
#ifdef SPH_WITH_MPI
  if (g_size > 1) {
    if (g_rank != 0) {
      sendBytes(bytes, 0, kTagCollective);
      return {};
    }
    all.push_back(bytes);
    for (int r = 1; r < g_size; ++r) all.push_back(recvBytes(r, kTagCollective));
    return all;
  }
#endif
  all.push_back(bytes);
  return all;
}

double sumInRankOrder(double v) {
  Writer w;
  w.put(v);
  const std::vector<std::string> all = gather(w.bytes);
  double s = 0;
  for (const std::string& b : all) s += Reader(b).get<double>();
  Writer o;
  o.put(s);
  return Reader(broadcast(isRoot() ? o.bytes : std::string())).get<double>();
}

void barrier() {
  (void)gather(std::string());
  (void)broadcast(std::string());
}

}  // namespace sph::mpi
