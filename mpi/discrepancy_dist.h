// Distributed discrepancy: the engine's row tasks (samplers/discrepancy.h) are shared out over
// the ranks and their accumulators combined on rank 0 in task order, so the value is the
// one-process value bit for bit.
#pragma once
#include <span>

#include "mpi/distributed.h"
#include "discrepancy/discrepancy.h"

namespace sph::mpi {

// Collective: every rank passes the same points and gets the same value.
double discrepancyKernelSum(std::span<const Vec3> points, const DiscrepancyOptions& opt = {});
double discrepancy(std::span<const Vec3> points, const DiscrepancyOptions& opt = {});

}  // namespace sph::mpi
