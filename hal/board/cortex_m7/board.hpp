#pragma once
// What the shared firmware entry point (firmware_main.cpp) needs from a board. Each board folder
// (hal/board/<name>/board.cpp) implements these; they are the whole board-specific surface of
// the run loop.

#include <cstdint>

namespace visforce::board {

/// Human-readable board name for the banner.
const char* name();
/// Core clock in Hz (SysTick runs from it).
std::uint32_t cpu_hz();
/// Clocks, console and any device the run loop needs; called first thing in main().
void init();
/// Writes a NUL-terminated string to the board console (UART).
void console_write(const char* text);
/// Control cycles to run before finish(); 0 runs forever. QEMU passes it on the command line.
std::uint32_t requested_control_cycles();
/// Ends a finite run: QEMU exits (status 0 when `success`); a real board halts in a safe state.
[[noreturn]] void finish(bool success);

}  // namespace visforce::board
