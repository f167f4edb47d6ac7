// Distributed render: the image's row bands are rendered by whichever rank is free and gathered on
// rank 0, which alone gets the full image (see docs/mpi.md, "Distributed runs").
#pragma once
#include <atomic>
#include <functional>
#include <string>

#include "mpi/distributed.h"
#include "renderer/render.h"

namespace sph::mpi {

// Rows per band: fixed, so the bands (and a checkpoint's records) do not depend on the rank count.
inline constexpr int kBandRows = 8;

// Collective over all ranks: the same image as render::render(scene, st) bit for bit, for any rank
// and thread count. On rank 0 the output is complete (metadata as one process writes it, plus
// "ranks"); on other ranks only stats.partial is meaningful. `checkpoint` (may be empty): a file
// where rank 0 appends every finished band, keyed by a hash of the settings and the scene; a later
// call with the same file renders only the missing bands. A checkpoint of other settings throws
// std::runtime_error. With `cancel` set (Ctrl-C, SIGTERM) the result is partial on every rank.
// everywhere: every rank gets rank 0's complete output (a reference the ranks then all use).
render::RenderOutput renderDistributed(const render::Scene& scene, const render::RenderSettings& st,
                                       const std::atomic<bool>* cancel, std::function<void(double)> progress,
                                       const std::string& checkpoint, bool everywhere = false);

}  // namespace sph::mpi
