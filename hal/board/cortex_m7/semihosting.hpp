#pragma once
// ARM semihosting (the "Semihosting for AArch32 and AArch64" specification): console output,
// command line and exit through a debugger or QEMU (-semihosting). On a board without a
// debugger attached a semihosting call faults, so production builds use the UART console.

#include <cstddef>
#include <cstdint>

namespace visforce::board::semihosting {

/// Writes a NUL-terminated string to the host console (SYS_WRITE0).
void write0(const char* text);

/// Copies the command line (QEMU's -append) into `buffer`; returns its length, or -1.
int get_cmdline(char* buffer, std::size_t capacity);

/// Ends the program (SYS_EXIT). QEMU exits with status 0 when `success`, 1 otherwise.
[[noreturn]] void exit(bool success);

}  // namespace visforce::board::semihosting
