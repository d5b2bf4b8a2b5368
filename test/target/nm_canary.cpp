// Deliberately breaks the core's rules so that test/target can show the ELF symbol check
// catching it. Never part of the firmware.
#include <cstdlib>

int* volatile g_leak = nullptr;

int main() {
  g_leak = new int(42);
  if (*g_leak == 7) throw 1;
  return 0;
}

extern "C" void _start() { std::exit(main()); }
extern "C" {
void* __dso_handle = nullptr;
}
