#include "no_allocation.hpp"

#include <cerrno>
#include <cstdint>
#include <cstdlib>

namespace {

// Initial-exec TLS of the main executable: reading these never allocates.
thread_local bool t_counting = false;
thread_local std::size_t t_allocations = 0;

inline void note_allocation() {
  if (t_counting) ++t_allocations;
}

}  // namespace

// Under a sanitizer the runtime owns the allocator (operator new included) and offers hooks;
// GCC says so with __SANITIZE_*__, clang with __has_feature.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define VISFORCE_SANITIZER_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define VISFORCE_SANITIZER_ALLOCATOR 1
#endif
#endif

#if defined(VISFORCE_SANITIZER_ALLOCATOR)

extern "C" int __sanitizer_install_malloc_and_free_hooks(
    void (*malloc_hook)(const volatile void*, std::size_t), void (*free_hook)(const volatile void*));

namespace {
void on_malloc(const volatile void*, std::size_t) { note_allocation(); }
void on_free(const volatile void*) {}
const bool g_hooks_installed = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free) != 0;
}  // namespace

namespace visforce::test {
bool allocation_tracking_available() { return g_hooks_installed; }
}  // namespace visforce::test

#else  // interpose the C allocator

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  note_allocation();
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  note_allocation();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  note_allocation();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t alignment, std::size_t n) {
  note_allocation();
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  note_allocation();
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  note_allocation();
  if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}  // extern "C"

namespace visforce::test {
bool allocation_tracking_available() { return true; }
}  // namespace visforce::test

#endif

namespace visforce::test {

ScopedAllocationCount::ScopedAllocationCount() : start_(t_allocations), was_counting_(t_counting) {
  t_counting = true;
}

ScopedAllocationCount::~ScopedAllocationCount() { t_counting = was_counting_; }

std::size_t ScopedAllocationCount::count() const { return t_allocations - start_; }

}  // namespace visforce::test
