// Test helper: an object's bind() must carve exactly what its plan() listed. The bind runs on an
// arena of exactly the plan's total over a 64-byte-aligned region while the arena records every
// allocation; then block by block the names, sizes, alignments and offsets must be the plan's, and
// the high-water mark its total. Of a plan with phases, no two carved blocks whose phases meet may
// share a byte.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <memory>

#include "runtime/arena.h"
#include "runtime/plan.h"
#include "runtime/status.h"

namespace rls::test_util {

// `bind` is called as bind(arena) and returns the Status of the object's bind.
template <typename Bind>
void expect_bind_carves_plan(const Plan& plan, Bind bind) {
  ASSERT_TRUE(plan.status().ok()) << plan.status().message();
  ASSERT_GT(plan.block_count(), 0);
  struct Free {
    void operator()(void* p) const { std::free(p); }
  };
  const size_t total = plan.total_bytes();
  std::unique_ptr<void, Free> region(std::aligned_alloc(64, (total + 64) / 64 * 64));
  Arena arena(region.get(), total);
  std::unique_ptr<PlanBlock[]> carved(new PlanBlock[Plan::kMaxBlocks]);
  AllocationRecord record;
  record.blocks = carved.get();
  record.capacity = Plan::kMaxBlocks;
  arena.record(&record);
  const Status status = bind(arena);
  arena.record(nullptr);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(record.count, plan.block_count());
  for (int i = 0; i < plan.block_count(); ++i) {
    const PlanBlock& planned = plan.block(i);
    const PlanBlock& got = carved[i];
    EXPECT_STREQ(got.name, planned.name) << "block " << i;
    EXPECT_EQ(got.bytes, planned.bytes) << planned.name;
    EXPECT_EQ(got.alignment, planned.alignment) << planned.name;
    EXPECT_EQ(got.offset, planned.offset) << planned.name;
  }
  EXPECT_EQ(arena.high_water(), total);
  for (int i = 0; i < plan.block_count(); ++i) {
    for (int j = i + 1; j < plan.block_count(); ++j) {
      const PlanBlock& a = carved[i];
      const PlanBlock& b = carved[j];
      if ((plan.block(i).phases & plan.block(j).phases) == 0 || a.bytes == 0 || b.bytes == 0) {
        continue;
      }
      EXPECT_TRUE(a.offset + a.bytes <= b.offset || b.offset + b.bytes <= a.offset)
          << a.name << " and " << b.name << " live in one phase and share bytes";
    }
  }
}

}  // namespace rls::test_util
