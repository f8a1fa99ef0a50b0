#include "runtime/heap_guard.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <vector>

namespace rls {
namespace {

// Keeps the optimiser from removing an allocation whose result is unused.
void* volatile g_sink;

TEST(HeapGuard, CountsNewMallocAndVectorGrowth) {
  ASSERT_TRUE(heap_guard::active());
  const uint64_t before = heap_guard::allocation_count();
  int* p = new int(3);
  g_sink = p;
  delete p;
  void* m = std::malloc(10);
  g_sink = m;
  std::free(m);
  std::vector<int> v;
  v.push_back(1);
  EXPECT_GE(heap_guard::allocation_count() - before, 3u);
}

TEST(HeapGuard, CatchesAPlantedAllocationAfterStartup) {
  heap_guard::mark_startup_done();
  EXPECT_TRUE(heap_guard::startup_done());
  EXPECT_EQ(heap_guard::allocations_since_startup(), 0u);
  int sum = 0;
  for (int i = 0; i < 100; ++i) sum += i;  // no allocation
  EXPECT_EQ(heap_guard::allocations_since_startup(), 0u);
  auto planted = std::make_unique<int[]>(16);
  g_sink = planted.get();
  EXPECT_EQ(heap_guard::allocations_since_startup(), 1u);
  EXPECT_EQ(sum, 4950);
}

}  // namespace
}  // namespace rls
