#include "runtime/arena.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

namespace rls {
namespace {

alignas(64) uint8_t g_region[4096];

TEST(Arena, AllocationsAreAlignedAndDisjoint) {
  Arena arena(g_region, sizeof(g_region));
  void* a = nullptr;
  void* b = nullptr;
  ASSERT_TRUE(arena.allocate("a", 10, 64, &a).ok());
  ASSERT_TRUE(arena.allocate("b", 100, 32, &b).ok());
  EXPECT_EQ(reinterpret_cast<uintptr_t>(a) % 64, 0u);
  EXPECT_EQ(reinterpret_cast<uintptr_t>(b) % 32, 0u);
  EXPECT_GE(static_cast<uint8_t*>(b), static_cast<uint8_t*>(a) + 10);
  EXPECT_EQ(arena.used(), 32u + 100u);  // b starts at the first 32-aligned offset after 10
}

TEST(Arena, UnalignedBaseStillGivesAlignedBlocks) {
  Arena arena(g_region + 3, 1000);
  void* p = nullptr;
  ASSERT_TRUE(arena.allocate("p", 8, 64, &p).ok());
  EXPECT_EQ(reinterpret_cast<uintptr_t>(p) % 64, 0u);
  EXPECT_EQ(arena.used(), 61u + 8u);
}

TEST(Arena, ExhaustionNamesTheBlockAndTheNumbers) {
  Arena arena(g_region, 1000);
  void* p = nullptr;
  ASSERT_TRUE(arena.allocate("first", 640, 64, &p).ok());
  Status status = arena.allocate("replay.frames", 1234567, 64, &p);
  EXPECT_EQ(status.code(), StatusCode::kOutOfMemory);
  EXPECT_EQ(p, nullptr);
  EXPECT_STREQ(status.message(), "arena: need 1,234,567 B for replay.frames, 360 B left");
  EXPECT_EQ(arena.used(), 640u);  // a failed request changes nothing
}

TEST(Arena, PaddingCountsTowardsTheNeed) {
  Arena arena(g_region, 130);
  void* p = nullptr;
  ASSERT_TRUE(arena.allocate("a", 1, 1, &p).ok());
  ASSERT_TRUE(arena.allocate("fits", 66, 64, &p).ok());  // 63 B padding + 66 = the 129 B left
  arena.release(1);
  Status status = arena.allocate("b", 67, 64, &p);  // 63 B padding + 67 > 129 left
  EXPECT_STREQ(status.message(), "arena: need 67 B (+63 B alignment) for b, 129 B left");
  EXPECT_FALSE(status.ok());
}

TEST(Arena, BadAlignmentIsAnError) {
  Arena arena(g_region, 100);
  void* p = nullptr;
  EXPECT_EQ(arena.allocate("x", 4, 3, &p).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(arena.allocate("x", 4, 0, &p).code(), StatusCode::kInvalidArgument);
}

TEST(Arena, MarksReleaseScratchAndHighWaterRemembers) {
  Arena arena(g_region, sizeof(g_region));
  void* p = nullptr;
  ASSERT_TRUE(arena.allocate("persistent", 128, 64, &p).ok());
  const size_t mark = arena.mark();
  {
    ArenaScope scope(arena);
    ASSERT_TRUE(arena.allocate("scratch", 1024, 64, &p).ok());
    EXPECT_EQ(arena.used(), 128u + 1024u);
  }
  EXPECT_EQ(arena.used(), mark);
  EXPECT_EQ(arena.high_water(), 128u + 1024u);
  ASSERT_TRUE(arena.allocate("scratch2", 64, 64, &p).ok());
  EXPECT_EQ(arena.high_water(), 128u + 1024u);
}

TEST(Arena, ArrayOverflowIsCaught) {
  Arena arena(g_region, 100);
  double* p = nullptr;
  EXPECT_EQ(arena.allocate_array("huge", SIZE_MAX / 4, &p).code(), StatusCode::kOutOfMemory);
  EXPECT_EQ(p, nullptr);
}

TEST(Arena, NullRegionHasNoCapacity) {
  Arena arena(nullptr, 1000);
  void* p = nullptr;
  EXPECT_FALSE(arena.allocate("a", 1, 1, &p).ok());
}

}  // namespace
}  // namespace rls
