// Resource limits of a render, checked before anything large is allocated: the thread cap and a
// memory estimate of the big buffers against a limit (--max-memory). Documented in
// docs/renderer.md, "Input limits".
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "common/memory.h"
#include "renderer/render.h"

namespace sph::render {

inline constexpr int kMaxThreads = 4096;
// Largest point set whose D(N) a render or a study computes as a diagnostic: the cost grows as N^2
// (about 5 s at this size on 2 cores) and no subsample can estimate it, since D(N) of a good set is
// the small remainder of N^2 terms that nearly cancel. Larger sets: tools/discrepancy.
inline constexpr int kMaxDiagnosticDiscrepancyN = 65536;

// The memory limit (--max-memory) and the estimate checked against it live in common/memory.h,
// shared with the tools that decode images; named here for the renderer's callers.
using sph::availableMemoryBytes;
using sph::defaultMemoryLimit;
using sph::formatBytes;
using sph::MemoryEstimate;
using sph::parseMemoryLimit;

// Throws std::runtime_error if `path` exists (after symlinks) and is not a regular file: a
// directory, FIFO, device or socket given as an input image is refused by what it is, before
// any reader could block on it or read without end (a missing file is left to the reader's own
// error). `what` names the option ("--reference").
void checkRegularFile(const std::string& path, const std::string& what);

// The buffers render() allocates for these settings on this scene: per-pixel accumulators and the
// image and variance outputs (76 B per pixel), and the per-thread direction sets of the sampler
// (spp x max(maxDepth, 1) points of 20 B each per worker, none in stream mode). Mirrors the
// allocations in integrator.cpp.
void addRenderMemory(MemoryEstimate& e, const Scene& scene, const RenderSettings& st, const std::string& label = "");

}  // namespace sph::render
