#include "runtime/host/heap_guard.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <vector>

namespace rls {
namespace {

// Every allocation a test makes publishes its pointer here. C++14 lets a compiler elide a
// new-expression whose result nothing observes (Clang does, for a std::vector that is never read);
// a pointer stored to a volatile escapes, so the allocation has to happen.
void* volatile g_sink;

// One allocation by each route the guard replaces or hooks, each counted exactly once: a count that
// stops (or doubles) on any one of them fails here, not just a total that stops moving.
TEST(HeapGuard, CountsNewMallocAndVectorGrowth) {
  ASSERT_TRUE(heap_guard::active());
  uint64_t before = heap_guard::allocation_count();
  int* p = new int(3);
  g_sink = p;
  EXPECT_EQ(heap_guard::allocation_count() - before, 1u) << "operator new";
  delete p;

  before = heap_guard::allocation_count();
  void* m = std::malloc(10);
  g_sink = m;
  EXPECT_EQ(heap_guard::allocation_count() - before, 1u) << "malloc";
  std::free(m);

  std::vector<int> v;
  before = heap_guard::allocation_count();
  v.push_back(1);
  g_sink = v.data();
  EXPECT_EQ(heap_guard::allocation_count() - before, 1u) << "std::vector growth";
}

TEST(HeapGuard, CatchesAPlantedAllocationAfterStartup) {
  heap_guard::mark_startup_done();
  EXPECT_TRUE(heap_guard::startup_done());
  EXPECT_EQ(heap_guard::allocations_since_startup(), 0u);
  int sum = 0;
  for (int i = 0; i < 100; ++i)
    sum += i;  // no allocation
  EXPECT_EQ(heap_guard::allocations_since_startup(), 0u);
  auto planted = std::make_unique<int[]>(16);
  g_sink = planted.get();
  EXPECT_EQ(heap_guard::allocations_since_startup(), 1u);
  EXPECT_EQ(sum, 4950);
}

}  // namespace
}  // namespace rls
