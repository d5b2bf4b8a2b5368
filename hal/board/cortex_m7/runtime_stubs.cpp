// C and C++ run-time hooks for a firmware that never exits, never allocates and has no
// exceptions. Defining them here keeps newlib's versions (which can pull in malloc and stdio)
// out of the image; tools/scripts/check_elf_symbols.py verifies that nothing else does.

#include <cstdint>

extern "C" {

int __cxa_atexit(void (*)(void*), void*, void*);
int __aeabi_atexit(void*, void (*)(void*), void*);
void __cxa_pure_virtual();
void __assert_func(const char*, int, const char*, const char*);

void* __dso_handle = nullptr;

// Static destructors never run: the firmware does not exit. Registering them is a no-op.
int __cxa_atexit(void (*)(void*), void*, void*) { return 0; }
int __aeabi_atexit(void*, void (*)(void*), void*) { return 0; }

// Called for a pure virtual call (a programming error). Stop here for the debugger.
void __cxa_pure_virtual() {
  for (;;) {
  }
}

// assert() (only when NDEBUG is not set): stop without touching stdio.
void __assert_func(const char*, int, const char*, const char*) {
  for (;;) {
  }
}

}  // extern "C"
