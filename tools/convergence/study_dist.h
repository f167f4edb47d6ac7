// Distributed convergence study: the pending runs are handed out over the ranks (longest first);
// rank 0 alone owns the CSV store, appends each row as it arrives and, at the end, rewrites the
// file in plan order, so the CSV and the report are those of one process (timing aside).
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "mpi/distributed.h"
#include "tools/study/store.h"  // tools/convergence

namespace sph::mpi {

// Opens the store on every rank: rank 0 first (it may create the file or drop a torn last line),
// then the others, read-only in effect; no rank goes on before all have loaded it.
conv::CsvStore openStore(const std::string& path);

// Collective replacement of conv::runPending. With one rank it is conv::runPending. With several,
// `run` executes on any rank (its pendingIndex is the number of runs finished so far on rank 0,
// 0 elsewhere); rank 0 appends every row as it arrives (so a killed job loses only the runs in
// progress) and calls remoteDone(key, finishedSoFar) for rows from other ranks; `weight` orders
// the hand-out, heaviest first. Returns, on rank 0, the number of runs executed.
size_t runPending(conv::CsvStore& store, const std::vector<conv::RunKey>& plan, const conv::RunFn& run,
                  const std::function<double(const conv::RunKey&)>& weight,
                  const std::function<void(const conv::RunKey&, size_t)>& remoteDone);

}  // namespace sph::mpi
