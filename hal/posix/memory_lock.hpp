#pragma once
// Real-time runs on a general-purpose host: lock the process's memory (mlockall) before the
// periodic threads start. Without it a SCHED_FIFO thread that touches a page not yet mapped waits
// in the kernel for the address-space lock, which an ordinary thread of the same process (the log
// writer) may hold while the scheduler has it off the CPU for a busy process. The stalls that
// remain with the lock are the host's own (a virtual CPU descheduled): see pausable_time.hpp and
// docs/timing.md, "Host stalls".

#include <string>

namespace visforce::hal::posix {

/// mlockall(MCL_CURRENT | MCL_FUTURE) when it is safe: not under a sanitizer (their shadow
/// memory is terabytes of reserved address space), and with the right to lock without a limit
/// (RLIMIT_MEMLOCK unlimited, or running as root); otherwise nothing. Returns what it did
/// ("locked (mlockall current and future)", or "not locked: <why>").
std::string lock_memory_for_realtime();

}  // namespace visforce::hal::posix
