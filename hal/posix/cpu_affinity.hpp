#pragma once
// Which CPUs this process may run on (sched_getaffinity), for pinning the real-time emulation's
// threads to one of them (docs/timing.md, "One CPU, as on the board").

#include <vector>

namespace visforce::hal::posix {

/// The CPUs the calling thread may run on, ascending (empty if the mask cannot be read).
std::vector<int> allowed_cpus();

}  // namespace visforce::hal::posix
