#pragma once
// ARM semihosting (the "Semihosting for AArch32 and AArch64" specification): console output,
// command line, host files and exit through a debugger or QEMU (-semihosting). On a board
// without a debugger attached a semihosting call faults, so production builds use the UART
// console. The file calls carry recorded inputs in and results out for processor-in-the-loop
// runs under QEMU (test/target/semihosting_echo.cpp); host paths are relative to QEMU's working
// directory.

#include <cstddef>
#include <cstdint>

namespace visforce::board::semihosting {

/// Writes a NUL-terminated string to the host console (SYS_WRITE0).
void write0(const char* text);

/// Copies the command line (QEMU's -append) into `buffer`; returns its length, or -1.
int get_cmdline(char* buffer, std::size_t capacity);

/// How a host file is opened (SYS_OPEN's mode numbers, the fopen modes "rb", "wb", "ab").
enum class OpenMode : std::uint32_t {
  read_binary = 1,
  write_binary = 5,    ///< created or truncated
  append_binary = 9,
};

/// Opens a host file (SYS_OPEN). Returns a handle (>= 0), or -1.
int open(const char* path, OpenMode mode);

/// Closes a handle (SYS_CLOSE). False on failure.
bool close(int handle);

/// Writes `count` bytes (SYS_WRITE). Returns the number of bytes written.
std::size_t write(int handle, const void* data, std::size_t count);

/// Reads up to `count` bytes (SYS_READ). Returns the number read; fewer than `count` at the end
/// of the file, 0 at the end or on error.
std::size_t read(int handle, void* data, std::size_t count);

/// Length of an open file in bytes (SYS_FLEN), or -1.
long file_length(int handle);

/// Ends the program (SYS_EXIT). QEMU exits with status 0 when `success`, 1 otherwise.
[[noreturn]] void exit(bool success);

}  // namespace visforce::board::semihosting
