#pragma once
// Heap-allocation guard for tests: the partition and module tests wrap their steps in
// EXPECT_NO_ALLOCATION(...) to prove that nothing allocates at run time.
//
// It counts every malloc/calloc/realloc/aligned allocation (and so every operator new, which
// calls malloc) made by the current thread while a ScopedAllocationCount is alive. Without a
// sanitizer the C allocator is interposed (forwarding to glibc's __libc_* functions); under
// AddressSanitizer or ThreadSanitizer the sanitizer's allocator hooks are used instead.

#include <cstddef>

#include <gtest/gtest.h>

namespace visforce::test {

/// Counts this thread's heap allocations during its lifetime (nesting is allowed).
class ScopedAllocationCount {
 public:
  ScopedAllocationCount();
  ~ScopedAllocationCount();
  ScopedAllocationCount(const ScopedAllocationCount&) = delete;
  ScopedAllocationCount& operator=(const ScopedAllocationCount&) = delete;

  /// Allocations by this thread since construction.
  std::size_t count() const;

 private:
  std::size_t start_;
  bool was_counting_;
};

/// True when allocations are actually observed in this build (always, on glibc hosts).
bool allocation_tracking_available();

}  // namespace visforce::test

#define VF_NO_ALLOCATION_IMPL_(GTEST_CHECK, ...)                                            \
  do {                                                                                      \
    ::visforce::test::ScopedAllocationCount vf_allocation_count_;                           \
    __VA_ARGS__;                                                                            \
    GTEST_CHECK(vf_allocation_count_.count(), 0u) << "heap allocation(s) in: " #__VA_ARGS__; \
  } while (0)

/// Runs the statement(s) and fails the test if they allocated on the heap.
#define EXPECT_NO_ALLOCATION(...) VF_NO_ALLOCATION_IMPL_(EXPECT_EQ, __VA_ARGS__)
#define ASSERT_NO_ALLOCATION(...) VF_NO_ALLOCATION_IMPL_(ASSERT_EQ, __VA_ARGS__)
