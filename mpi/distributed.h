// The distributed layer: one process per MPI rank (Open MPI), or a single process when the program
// was not started by an MPI launcher or was built without MPI. Everything here also works with one
// process, so the tools call it unconditionally; see docs/mpi.md.
#pragma once
#include <atomic>
#include <cstring>
#include <stdexcept>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace sph::mpi {

// Initialises MPI for the lifetime of main() when the process was started by mpirun / srun
// (OMPI_COMM_WORLD_SIZE, PMIX_RANK or PMI_RANK in the environment); otherwise, and in a build
// without MPI, it is a single rank and MPI is never touched.
// cancellable: the tool calls cancelOnSigterm() later; a SIGTERM that arrives before then is kept
// for it (otherwise SIGTERM keeps its default action).
class Session {
 public:
  Session(int& argc, char**& argv, bool cancellable = false);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  // Called from main's error path: with more than one rank, ends the whole job (MPI_Abort) after
  // naming this rank, so no rank waits for a peer that has given up; otherwise returns `code`.
  int fail(int code);
};

// While alive, stderr of ranks other than 0 goes to /dev/null (their progress lines and notes
// would repeat rank 0's). Scope it inside the tool's try block, so that an error a rank reports
// after it is shown.
class QuietOtherRanks {
 public:
  QuietOtherRanks();
  ~QuietOtherRanks();
  QuietOtherRanks(const QuietOtherRanks&) = delete;
  QuietOtherRanks& operator=(const QuietOtherRanks&) = delete;

 private:
  int saved_ = -1;
};

int rank();
// Message bytes this rank has sent and received so far (payloads; MPI's headers not counted).
uint64_t bytesExchanged();
int size();
inline bool isRoot() { return rank() == 0; }
// "rank 2 of 4: " with several ranks, "" with one (prefix for messages of a single rank).
std::string who();

// SIGTERM (what mpirun sends every rank on Ctrl-C, and Slurm at a time limit) sets *flag, as
// SIGINT does in the tools; a second SIGTERM ends the process.
void cancelOnSigterm(std::atomic<bool>* flag);

// Collective dynamic task farm over all ranks. Tasks are handed out in `order` (longest first is
// the caller's choice) one at a time, with one task queued ahead on every rank other than 0, so a
// rank never waits for its next task. Rank 0 works too, taking tasks from the back of `order`,
// while a second thread serves the other ranks. `run(task)` executes on whichever rank got the
// task and returns its result as bytes; `onResult(task, bytes)` runs on rank 0 only, on its main
// thread (between its own tasks, so never concurrently with `run`). Once `*cancel` is set on a
// rank it starts no further task (tasks already running see the flag themselves). An exception
// from `run` on rank 0 stops the serving, delivers what has arrived and propagates; on another
// rank it propagates (the caller ends the job). Returns, on rank 0, the number of results
// delivered; elsewhere 0. A rank that dies leaves rank 0 waiting for its results until the
// launcher ends the job, so an incomplete result is never returned as complete.
size_t farm(const std::vector<int64_t>& order, const std::function<std::string(int64_t)>& run,
            const std::function<void(int64_t, const std::string&)>& onResult, const std::atomic<bool>* cancel);

// Rank 0's `bytes` on every rank (collective).
std::string broadcast(const std::string& bytes);
// Sum of `v` over all ranks, added in rank order (collective; the same on every rank).
double sumInRankOrder(double v);
// Every rank's `bytes`, on rank 0, in rank order (collective; elsewhere empty).
std::vector<std::string> gather(const std::string& bytes);
// Waits for every rank without spinning a core (collective).
void barrier();

// Byte (de)serialisation of plain values for the messages.
class Writer {
 public:
  template <class T>
  Writer& put(const T& v) {
    bytes.append(reinterpret_cast<const char*>(&v), sizeof v);
    return *this;
  }
  Writer& putBytes(const void* p, size_t n) {
    put(uint64_t(n));
    bytes.append(static_cast<const char*>(p), n);
    return *this;
  }
  Writer& putString(const std::string& s) { return putBytes(s.data(), s.size()); }
  std::string bytes;
};
class Reader {
 public:
  explicit Reader(const std::string& b) : b_(b) {}
  template <class T>
  T get() {
    T v;
    need(sizeof v);
    std::memcpy(&v, b_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  std::string getString() {
    const auto n = size_t(get<uint64_t>());
    need(n);
    std::string s = b_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  template <class T>
  std::vector<T> getVector() {
    const std::string s = getString();
    if (s.size() % sizeof(T)) throw std::runtime_error("distributed message: bad array length");
    std::vector<T> v(s.size() / sizeof(T));
    std::memcpy(v.data(), s.data(), s.size());
    return v;
  }
  bool done() const { return pos_ == b_.size(); }

 private:
  void need(size_t n) const {
    if (pos_ + n > b_.size()) throw std::runtime_error("distributed message: truncated");
  }
  const std::string& b_;
  size_t pos_ = 0;
};

}  // namespace sph::mpi
