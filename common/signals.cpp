#include "common/signals.h"

#include <limits.h>
#include <unistd.h>

#include <csignal>
#include <cstring>

namespace sph {
namespace {

constexpr int kSlots = 32;
// state: 0 free, 1 being written, 2 holds a path the handlers may remove.
struct Slot {
  std::atomic<int> state{0};
  char path[PATH_MAX];
};
Slot gSlots[kSlots];
std::atomic<bool> gInterrupt{false};
std::atomic<bool> gInterruptEnds{false};

void removeTemporaries() {  // async-signal-safe: atomics and unlink only
  for (Slot& s : gSlots)
    if (s.state.load() == 2) ::unlink(s.path);
}

extern "C" void onSignal(int sig) {
  // The first Ctrl-C asks the work to stop.
  if (sig == SIGINT && !gInterruptEnds.load() && !gInterrupt.exchange(true)) return;
  removeTemporaries();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

std::atomic<bool>& interruptRequested() { return gInterrupt; }

void installInterruptHandlers() {
  gInterrupt.store(false);
  gInterruptEnds.store(false);
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
}

void stopCatchingInterrupts() {
  gInterruptEnds.store(true);
  // A tool may have turned SIGTERM into a cancel request for its long phase (mpi/: mpirun and
  // Slurm stop jobs with SIGTERM); in the final phase it removes the temporaries again.
  struct sigaction sa {};
  sa.sa_handler = onSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  ::sigaction(SIGTERM, &sa, nullptr);
}

int registerTemporary(const std::string& path) {
  if (path.size() >= PATH_MAX) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (gSlots[i].state.compare_exchange_strong(expected, 1)) {
      std::memcpy(gSlots[i].path, path.c_str(), path.size() + 1);
      gSlots[i].state.store(2);
      return i;
    }
  }
  return -1;
}

void unregisterTemporary(int slot) {
  if (slot >= 0 && slot < kSlots) gSlots[slot].state.store(0);
}

}  // namespace sph
