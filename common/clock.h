#pragma once

namespace sph {

// CPU seconds of the whole process (all threads, user + system) since it started. Robust to other
// load on the machine, unlike wall time; differences of two calls time a piece of work.
double processCpuSeconds();

}  // namespace sph
