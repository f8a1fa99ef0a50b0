// BlockList: one list, planned and carved alike; and the arena's record of what it carved.
#include "runtime/block_list.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

#include "runtime/arena.h"
#include "runtime/plan.h"

namespace rls {
namespace {

struct Holder {
  float* weights = nullptr;
  uint8_t* frames = nullptr;
  const uint8_t** pointers = nullptr;
  void* scratch = nullptr;
};

void list(Holder& h, BlockList& blocks) {
  blocks.add("weights", 10, &h.weights);             // 40 B at 0
  blocks.add("frames", 3, &h.frames, 7);             // 21 B at 64
  blocks.add("pointers", 2, &h.pointers, 8, 8);      // 16 B at 88 (8-aligned)
  blocks.add_bytes("scratch", 100, &h.scratch, 32);  // 100 B at 128
}

TEST(BlockList, PlanNamesSizesAndAlignsEveryBlock) {
  Holder h;
  BlockList blocks("net");
  list(h, blocks);
  EXPECT_EQ(blocks.size(), 4);
  Plan plan;
  blocks.plan(plan);
  ASSERT_TRUE(plan.status().ok()) << plan.status().message();
  ASSERT_EQ(plan.block_count(), 4);
  const char* names[4] = {"net.weights", "net.frames", "net.pointers", "net.scratch"};
  const size_t bytes[4] = {40, 21, 16, 100};
  const size_t alignment[4] = {64, 64, 8, 32};
  const size_t offset[4] = {0, 64, 88, 128};
  for (int i = 0; i < 4; ++i) {
    EXPECT_STREQ(plan.block(i).name, names[i]);
    EXPECT_EQ(plan.block(i).bytes, bytes[i]) << names[i];
    EXPECT_EQ(plan.block(i).alignment, alignment[i]) << names[i];
    EXPECT_EQ(plan.block(i).offset, offset[i]) << names[i];
  }
  EXPECT_EQ(plan.total_bytes(), 228u);
  EXPECT_EQ(h.weights, nullptr);  // planning carves nothing
}

TEST(BlockList, BindCarvesThePlannedOffsetsAndRecordsThem) {
  Holder h;
  BlockList blocks("net");
  list(h, blocks);
  alignas(64) uint8_t region[228];
  Arena arena(region, sizeof(region));
  PlanBlock carved[3];
  AllocationRecord record;
  record.blocks = carved;
  record.capacity = 3;  // one fewer than carved: the count goes on
  arena.record(&record);
  ASSERT_TRUE(blocks.bind(arena).ok());
  arena.record(nullptr);
  EXPECT_EQ(reinterpret_cast<uint8_t*>(h.weights), region);
  EXPECT_EQ(h.frames, region + 64);
  EXPECT_EQ(reinterpret_cast<uint8_t*>(h.pointers), region + 88);
  EXPECT_EQ(static_cast<uint8_t*>(h.scratch), region + 128);
  EXPECT_EQ(arena.high_water(), 228u);
  EXPECT_EQ(record.count, 4);
  EXPECT_STREQ(carved[1].name, "net.frames");
  EXPECT_EQ(carved[1].bytes, 21u);
  EXPECT_EQ(carved[1].alignment, 64u);
  EXPECT_EQ(carved[1].offset, 64u);
  EXPECT_STREQ(carved[2].name, "net.pointers");
  EXPECT_EQ(carved[2].offset, 88u);
  // Stopped: later allocations are not written down.
  void* later = nullptr;
  ASSERT_TRUE(arena.allocate("later", 0, 1, &later).ok());
  EXPECT_EQ(record.count, 4);
}

TEST(BlockList, WithoutPrefixTheNameIsTheBlocks) {
  float* x = nullptr;
  BlockList blocks;
  blocks.add("replay.frames", 4, &x);
  Plan plan;
  blocks.plan(plan);
  EXPECT_STREQ(plan.block(0).name, "replay.frames");
}

TEST(BlockList, ShortArenaFailsNamingTheBlockAndLeavesItNull) {
  Holder h;
  BlockList blocks("net");
  list(h, blocks);
  alignas(64) uint8_t region[100];
  Arena arena(region, sizeof(region));
  const Status status = blocks.bind(arena);
  EXPECT_EQ(status.code(), StatusCode::kOutOfMemory);
  EXPECT_NE(std::strstr(status.message(), "net.pointers"), nullptr) << status.message();
  EXPECT_NE(h.weights, nullptr);
  EXPECT_NE(h.frames, nullptr);
  EXPECT_EQ(h.pointers, nullptr);
  EXPECT_EQ(h.scratch, nullptr);
}

TEST(BlockList, SizeOverflowFailsPlanAndBind) {
  float* x = nullptr;
  BlockList blocks("big");
  blocks.add("x", SIZE_MAX / 2, &x);
  Plan plan;
  blocks.plan(plan);
  EXPECT_FALSE(plan.status().ok());
  EXPECT_NE(std::strstr(plan.status().message(), "big.x"), nullptr) << plan.status().message();
  alignas(64) uint8_t region[64];
  Arena arena(region, sizeof(region));
  const Status status = blocks.bind(arena);
  EXPECT_EQ(status.code(), StatusCode::kOutOfMemory);
  EXPECT_NE(std::strstr(status.message(), "big.x"), nullptr) << status.message();
  EXPECT_EQ(arena.used(), 0u);
}

TEST(BlockList, MoreBlocksThanItHoldsFailPlanAndBind) {
  float* x[BlockList::kMaxBlocks + 1] = {};
  BlockList blocks("many");
  for (int i = 0; i <= BlockList::kMaxBlocks; ++i)
    blocks.add("x", 1, &x[i]);
  EXPECT_EQ(blocks.size(), BlockList::kMaxBlocks);
  Plan plan;
  blocks.plan(plan);
  EXPECT_FALSE(plan.status().ok());
  EXPECT_NE(std::strstr(plan.status().message(), "many."), nullptr) << plan.status().message();
  alignas(64) uint8_t region[4096];
  Arena arena(region, sizeof(region));
  const Status status = blocks.bind(arena);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(std::strstr(status.message(), "many"), nullptr) << status.message();
  EXPECT_EQ(arena.used(), 0u);
}

}  // namespace
}  // namespace rls
