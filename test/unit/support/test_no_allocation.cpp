// The no-allocation guard must see every kind of heap allocation, or the partition tests that
// rely on it prove nothing.
#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "no_allocation.hpp"

namespace {

void* volatile g_sink = nullptr;  // keeps the optimiser from removing the allocations

TEST(NoAllocation, TrackingIsAvailable) { EXPECT_TRUE(visforce::test::allocation_tracking_available()); }

TEST(NoAllocation, SeesMalloc) {
  visforce::test::ScopedAllocationCount c;
  g_sink = std::malloc(24);
  std::free(g_sink);
  EXPECT_EQ(c.count(), 1u);
}

TEST(NoAllocation, SeesOperatorNew) {
  visforce::test::ScopedAllocationCount c;
  auto* p = new int(3);
  g_sink = p;
  delete p;
  EXPECT_GE(c.count(), 1u);
}

TEST(NoAllocation, SeesStandardContainers) {
  visforce::test::ScopedAllocationCount c;
  std::vector<double> v(100, 1.0);
  g_sink = v.data();
  std::string s(64, 'x');
  g_sink = s.data();
  EXPECT_GE(c.count(), 2u);
}

TEST(NoAllocation, IgnoresStackWork) {
  visforce::test::ScopedAllocationCount c;
  std::array<double, 64> a{};
  for (std::size_t i = 0; i < a.size(); ++i) a[i] = static_cast<double>(i) * 0.5;
  g_sink = a.data();
  EXPECT_EQ(c.count(), 0u);
}

TEST(NoAllocation, CountsOnlyTheCurrentThread) {
  visforce::test::ScopedAllocationCount c;
  std::size_t before = c.count();  // starting the thread allocates on this thread
  std::thread t([] {
    auto v = std::make_unique<std::array<char, 256>>();
    g_sink = v.get();
  });
  before = c.count();
  t.join();
  EXPECT_EQ(c.count(), before);
}

TEST(NoAllocation, MacroFailsWhenTheStatementAllocates) {
  EXPECT_NONFATAL_FAILURE(EXPECT_NO_ALLOCATION(g_sink = std::malloc(8); std::free(g_sink)),
                          "heap allocation");
  EXPECT_NO_ALLOCATION(g_sink = nullptr);
}

}  // namespace
