#include "runtime/plan.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "runtime/arena.h"

namespace rls {
namespace {

TEST(Plan, TotalFollowsAlignmentRules) {
  Plan plan;
  plan.add("a", 10, 64);
  plan.add("b", 100, 4);
  plan.add("c", 1, 64);
  ASSERT_TRUE(plan.status().ok());
  EXPECT_EQ(plan.block(0).offset, 0u);
  EXPECT_EQ(plan.block(1).offset, 12u);
  EXPECT_EQ(plan.block(2).offset, 128u);
  EXPECT_EQ(plan.total_bytes(), 129u);
}

TEST(Plan, ArenaHighWaterEqualsPlanAfterCarving) {
  Plan plan;
  const size_t sizes[] = {1, 63, 64, 65, 1000, 7, 4096, 3};
  const size_t aligns[] = {64, 4, 16, 64, 8, 1, 64, 2};
  for (int i = 0; i < 8; ++i) plan.add("block", sizes[i], aligns[i]);
  ASSERT_TRUE(plan.status().ok());
  void* region = std::aligned_alloc(64, (plan.total_bytes() + 63) / 64 * 64);
  Arena arena(region, plan.total_bytes());
  for (int i = 0; i < plan.block_count(); ++i) {
    void* p = nullptr;
    ASSERT_TRUE(arena.allocate(plan.block(i).name, plan.block(i).bytes, plan.block(i).alignment, &p)
                    .ok());
    EXPECT_EQ(static_cast<uint8_t*>(p) - static_cast<uint8_t*>(region),
              static_cast<ptrdiff_t>(plan.block(i).offset));
  }
  EXPECT_EQ(arena.high_water(), plan.total_bytes());
  EXPECT_EQ(arena.remaining(), 0u);
  std::free(region);
}

TEST(Plan, ErrorsAreKept) {
  Plan plan;
  plan.add("bad", 4, 3);
  plan.add("good", 4, 4);
  EXPECT_EQ(plan.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(plan.block_count(), 0);
  Plan overflow;
  overflow.add_array("big", SIZE_MAX / 2, 4);
  EXPECT_EQ(overflow.status().code(), StatusCode::kOutOfMemory);
}

TEST(Plan, TooManyBlocksIsAnError) {
  Plan plan;
  for (int i = 0; i <= Plan::kMaxBlocks; ++i) plan.add("x", 1, 1);
  EXPECT_EQ(plan.status().code(), StatusCode::kOutOfMemory);
}

TEST(Plan, PrintsEveryBlockAndTheTotal) {
  Plan plan;
  plan.add("replay.frames", 1234567);
  plan.add("q.parameters", 10);
  char buffer[4096] = {};
  std::FILE* out = fmemopen(buffer, sizeof(buffer) - 1, "w");
  ASSERT_NE(out, nullptr);
  plan.print(out);
  std::fclose(out);
  EXPECT_NE(std::strstr(buffer, "replay.frames"), nullptr);
  EXPECT_NE(std::strstr(buffer, "1,234,567"), nullptr);
  EXPECT_NE(std::strstr(buffer, "1,234,634"), nullptr);  // 1,234,624 (aligned) + 10
}

}  // namespace
}  // namespace rls
