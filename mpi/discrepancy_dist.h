// Distributed discrepancy: the engine's row tasks (samplers/discrepancy.h) are shared out over
// the ranks and their accumulators combined on rank 0 in task order, so the value is the
// one-process value bit for bit.
#pragma once
#include <functional>
#include <span>

#include "mpi/distributed.h"
#include "discrepancy/discrepancy.h"

namespace sph::mpi {

// Collective: every rank passes the same points and gets the same value.
// With `progress`, rank 0 calls it with the fraction of the pair sum done (on one process the
// engine's row tasks are then summed in about 50 consecutive chunks, combined in task order as
// the engine does, so the value is the same bit for bit).
double discrepancyKernelSum(std::span<const Vec3> points, const DiscrepancyOptions& opt = {},
                            const std::function<void(double)>& progress = {});
double discrepancy(std::span<const Vec3> points, const DiscrepancyOptions& opt = {},
                   const std::function<void(double)>& progress = {});

}  // namespace sph::mpi
