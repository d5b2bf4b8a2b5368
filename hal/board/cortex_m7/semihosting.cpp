#include "semihosting.hpp"

namespace visforce::board::semihosting {
namespace {

constexpr std::uint32_t kSysOpen = 0x01;
constexpr std::uint32_t kSysClose = 0x02;
constexpr std::uint32_t kSysWrite0 = 0x04;
constexpr std::uint32_t kSysWrite = 0x05;
constexpr std::uint32_t kSysRead = 0x06;
constexpr std::uint32_t kSysFlen = 0x0C;
constexpr std::uint32_t kSysGetCmdline = 0x15;
constexpr std::uint32_t kSysExit = 0x18;
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;
constexpr std::uint32_t kAdpStoppedRunTimeErrorUnknown = 0x20023;

std::int32_t call(std::uint32_t op, const void* arg) {
  register std::uint32_t r0 __asm("r0") = op;
  register const void* r1 __asm("r1") = arg;
  __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return static_cast<std::int32_t>(r0);
}

std::size_t length_of(const char* s) {
  std::size_t n = 0;
  while (s[n] != '\0') ++n;
  return n;
}

/// SYS_READ and SYS_WRITE: the parameter block is {handle, buffer, count}; the call returns the
/// number of bytes NOT transferred.
std::size_t transfer(std::uint32_t op, int handle, const void* data, std::size_t count) {
  if (handle < 0) return 0;
  const struct {
    std::uint32_t handle;
    const void* buffer;
    std::uint32_t count;
  } block{static_cast<std::uint32_t>(handle), data, static_cast<std::uint32_t>(count)};
  const std::int32_t left = call(op, &block);
  if (left < 0 || static_cast<std::size_t>(left) > count) return 0;
  return count - static_cast<std::size_t>(left);
}

}  // namespace

int open(const char* path, OpenMode mode) {
  // The block holds the name, the mode number and the name's length without its NUL.
  const struct {
    const char* name;
    std::uint32_t mode;
    std::uint32_t length;
  } block{path, static_cast<std::uint32_t>(mode), static_cast<std::uint32_t>(length_of(path))};
  const std::int32_t h = call(kSysOpen, &block);
  return h < 0 ? -1 : static_cast<int>(h);
}

bool close(int handle) {
  if (handle < 0) return false;
  const std::uint32_t block = static_cast<std::uint32_t>(handle);
  return call(kSysClose, &block) == 0;
}

std::size_t write(int handle, const void* data, std::size_t count) {
  return transfer(kSysWrite, handle, data, count);
}

std::size_t read(int handle, void* data, std::size_t count) {
  return transfer(kSysRead, handle, data, count);
}

long file_length(int handle) {
  if (handle < 0) return -1;
  const std::uint32_t block = static_cast<std::uint32_t>(handle);
  const std::int32_t n = call(kSysFlen, &block);
  return n < 0 ? -1 : static_cast<long>(n);
}

void write0(const char* text) { call(kSysWrite0, text); }

int get_cmdline(char* buffer, std::size_t capacity) {
  struct {
    char* buffer;
    std::uint32_t length;
  } block{buffer, static_cast<std::uint32_t>(capacity)};
  if (call(kSysGetCmdline, &block) != 0) return -1;
  return static_cast<int>(block.length);
}

void exit(bool success) {
  // On AArch32 the reason code is passed by value in r1.
  const std::uint32_t reason = success ? kAdpStoppedApplicationExit : kAdpStoppedRunTimeErrorUnknown;
  call(kSysExit, reinterpret_cast<const void*>(static_cast<std::uintptr_t>(reason)));
  for (;;) {
  }
}

}  // namespace visforce::board::semihosting
