// SIGINT / SIGTERM handling shared by the tools, and the list of temporary files a signal removes.
//
// After installInterruptHandlers(): the first SIGINT only sets interruptRequested() (long work
// stops at its next check and reports what it has); a second SIGINT, or a SIGTERM, removes every
// registered temporary file and then ends the process with that signal's default action, so no
// half-written ".NAME.tmpPID.EXT" is left behind. SIGKILL cannot be caught: removeStaleTemporaries()
// (files.h) cleans up after it on the next run.
#pragma once
#include <atomic>
#include <string>

namespace sph {

void installInterruptHandlers();
// From now on a SIGINT ends the process at once, as a SIGTERM does (temporaries are still removed):
// for the short final phase of a tool, where there is nothing left to stop gracefully. SIGTERM
// again removes the temporaries and ends the process, even if it was made a cancel request.
void stopCatchingInterrupts();
// The flag the first SIGINT sets; pass it to work that can be cancelled.
std::atomic<bool>& interruptRequested();

// Registers a temporary file for removal by the handlers; returns a slot for
// unregisterTemporary(), or -1 if all slots are taken (the file is then not removed by a signal).
// The path is copied into static storage, so the handlers read it without allocating.
int registerTemporary(const std::string& path);
void unregisterTemporary(int slot);

}  // namespace sph
