// QEMU mps2-an500: Cortex-M7 at 25 MHz (the MPS2 SYSCLK), console on UART0, command line and
// exit through semihosting (QEMU must run with -semihosting).

#include "board.hpp"

#include "semihosting.hpp"
#include "uart_cmsdk.hpp"

namespace visforce::board {
namespace {
constexpr std::uint32_t kSysClkHz = 25'000'000;
constexpr mps2::CmsdkUart kUart0{0x40004000};

// Parses "cycles=N" from the semihosting command line; 0 (run forever) when absent.
std::uint32_t parse_cycles(const char* s) {
  const char* key = "cycles=";
  for (; *s; ++s) {
    const char* a = s;
    const char* k = key;
    while (*k && *a == *k) {
      ++a;
      ++k;
    }
    if (*k == '\0') {
      std::uint32_t n = 0;
      while (*a >= '0' && *a <= '9') n = n * 10u + static_cast<std::uint32_t>(*a++ - '0');
      return n;
    }
  }
  return 0;
}
}  // namespace

const char* name() { return "mps2-an500 (Cortex-M7, QEMU)"; }
std::uint32_t cpu_hz() { return kSysClkHz; }
void init() { kUart0.init(kSysClkHz, 115200); }
void console_write(const char* text) { kUart0.write(text); }

std::uint32_t requested_control_cycles() {
  static char cmdline[128];
  if (semihosting::get_cmdline(cmdline, sizeof cmdline) < 0) return 0;
  return parse_cycles(cmdline);
}

void finish(bool success) { semihosting::exit(success); }

}  // namespace visforce::board
