#include "semihosting.hpp"

namespace visforce::board::semihosting {
namespace {

constexpr std::uint32_t kSysWrite0 = 0x04;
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

}  // namespace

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
