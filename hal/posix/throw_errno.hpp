#pragma once
// The POSIX backends report a failed system call as std::system_error carrying errno.

#include <cerrno>
#include <string>
#include <system_error>

namespace visforce::hal::posix {

/// Throws std::system_error(errno) with `what` naming the call that failed.
[[noreturn]] inline void throw_errno(const std::string& what) {
  throw std::system_error(errno, std::generic_category(), what);
}

}  // namespace visforce::hal::posix
