// Processor-in-the-loop test image (Cortex-M7, QEMU mps2-an500), two modes:
//
//   -append "in=INPUT out=OUTPUT"   reads a host file of input records through semihosting, runs
//                                   the kernel of pil_kernel.hpp on every record, writes the
//                                   results to another host file (the PIL transport);
//   -append "steps"                 runs every kernel of test/timing/step_kernels.hpp N+1 and 1
//                                   times and prints the SysTick ticks of each run.
//
//   qemu-system-arm -M mps2-an500 -nographic -monitor none -semihosting-config enable=on,target=native
//     -icount shift=0 -kernel semihosting-echo.elf -append "in=INPUT out=OUTPUT"
//
// Under QEMU's -icount shift=S every instruction advances virtual time by 2^S ns and SysTick
// runs at the core clock, so ticks count the Thumb-2 instructions executed (25 MHz: one tick per
// 40 instructions at S = 0); only the kernels are timed, not the file transfers.
// test/target/run_pil_echo.py does the conversion; docs/timing.md uses the counts.
#include <cstddef>
#include <cstdint>

#include "cmdline.hpp"
#include "pil_kernel.hpp"
#include "registers.hpp"
#include "semihosting.hpp"
#include "step_kernels.hpp"
#include "text.hpp"

namespace {

namespace sh = visforce::board::semihosting;
namespace cm7 = visforce::board::cm7;
using visforce::board::Text;

constexpr std::uint32_t kCpuHz = 25'000'000;  // mps2-an500 SYSCLK (hal/board/mps2_an500/board.cpp)
constexpr std::size_t kChunk = 32;            // records per semihosting transfer
constexpr std::uint32_t kSysTickMask = 0x00FF'FFFFu;

double g_in[kChunk * visforce::pil::kInputsPerRecord];
double g_out[kChunk * visforce::pil::kOutputsPerRecord];
char g_cmdline[512];
visforce::pil::ForceKernel g_kernel;

[[noreturn]] void fail(const char* what) {
  Text<200> line;
  line << "semihosting-echo: FAILED: " << what << "\n";
  sh::write0(line.c_str());
  sh::exit(false);
}

std::uint32_t systick() { return cm7::reg(cm7::kSysTickVal) & kSysTickMask; }

/// SysTick as a free-running 24-bit down-counter at the core clock, no interrupt.
void start_systick() {
  cm7::reg(cm7::kSysTickLoad) = kSysTickMask;
  cm7::reg(cm7::kSysTickVal) = 0;
  cm7::reg(cm7::kSysTickCtrl) = cm7::kSysTickEnable | cm7::kSysTickClkSourceCpu;
}

/// Ticks of one run of `k` with `n` iterations (well below one 24-bit wrap: 671 M instructions).
std::uint32_t ticks_of(visforce::timing::StepKernel k, long n, double& sink) {
  const std::uint32_t t0 = systick();
  sink += visforce::timing::run_kernel(k, n);
  return (t0 - systick()) & kSysTickMask;
}

[[noreturn]] void count_steps() {
  using visforce::timing::StepKernel;
  constexpr long kN = 50;
  start_systick();
  double sink = 0.0;
  for (int i = 0; i < static_cast<int>(StepKernel::count); ++i) {
    const auto k = static_cast<StepKernel>(i);
    const std::uint32_t many = ticks_of(k, kN + 1, sink);
    const std::uint32_t one = ticks_of(k, 1, sink);
    Text<160> line;
    line << "step " << visforce::timing::to_string(k) << " n=" << static_cast<std::uint32_t>(kN)
         << " ticks_n1=" << many << " ticks_1=" << one << "\n";
    sh::write0(line.c_str());
  }
  Text<80> end;
  end << "semihosting-echo: steps done, cpu_hz=" << kCpuHz << (sink == 0.0 ? " (zero checksum)" : "") << "\n";
  sh::write0(end.c_str());
  sh::exit(true);
}

}  // namespace

int main() {
  if (sh::get_cmdline(g_cmdline, sizeof g_cmdline) < 0) fail("no semihosting command line");
  if (visforce::board::cmdline_has_word(g_cmdline, "steps")) count_steps();
  char in_path[240];
  char out_path[240];
  if (!visforce::board::cmdline_argument(g_cmdline, "in=", in_path, sizeof in_path) ||
      !visforce::board::cmdline_argument(g_cmdline, "out=", out_path, sizeof out_path)) {
    fail("usage: -append \"in=INPUT out=OUTPUT\"");
  }
  const int in = sh::open(in_path, sh::OpenMode::read_binary);
  if (in < 0) fail("cannot open the input file");
  const long length = sh::file_length(in);
  constexpr long kRecordBytes = visforce::pil::kInputsPerRecord * sizeof(double);
  if (length <= 0 || length % kRecordBytes != 0) fail("input length is not a whole number of records");
  const int out = sh::open(out_path, sh::OpenMode::write_binary);
  if (out < 0) fail("cannot create the output file");

  start_systick();

  const long records = length / kRecordBytes;
  std::uint64_t ticks = 0;
  std::uint32_t refused = 0;
  for (long done = 0; done < records;) {
    const std::size_t n = static_cast<std::size_t>(records - done < static_cast<long>(kChunk) ? records - done : kChunk);
    const std::size_t bytes = n * kRecordBytes;
    auto* bytes_in = reinterpret_cast<unsigned char*>(g_in);
    for (std::size_t got = 0; got < bytes;) {
      const std::size_t r = sh::read(in, bytes_in + got, bytes - got);
      if (r == 0) fail("short read");
      got += r;
    }
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t t0 = systick();
      const bool ok = g_kernel.step(&g_in[k * visforce::pil::kInputsPerRecord],
                                    &g_out[k * visforce::pil::kOutputsPerRecord]);
      const std::uint32_t t1 = systick();
      ticks += (t0 - t1) & kSysTickMask;  // a down-counter; one record takes far less than a wrap
      if (!ok) ++refused;
    }
    const std::size_t out_bytes = n * visforce::pil::kOutputsPerRecord * sizeof(double);
    if (sh::write(out, g_out, out_bytes) != out_bytes) fail("short write");
    done += static_cast<long>(n);
  }
  cm7::reg(cm7::kSysTickCtrl) = 0;
  sh::close(in);
  if (!sh::close(out)) fail("closing the output file");

  Text<200> line;
  line << "semihosting-echo: records=" << static_cast<std::uint32_t>(records) << " refused=" << refused
       << " kernel_ticks=" << ticks << " cpu_hz=" << kCpuHz << "\n";
  sh::write0(line.c_str());
  sh::exit(true);
}
