// A plan with phases: blocks of phases that never meet share bytes, blocks that do never overlap,
// the total is the highest end (here the persistent blocks plus the largest phase), a plan with
// one mask is the plain bump layout, a layout keeps its offsets inside a larger plan, and an
// arena following a layout carves each block where the plan put it.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "runtime/arena.h"
#include "runtime/plan.h"

namespace rls {
namespace {

bool overlap(const PlanBlock& a, const PlanBlock& b) {
  return a.bytes != 0 && b.bytes != 0 && a.offset < b.offset + b.bytes &&
         b.offset < a.offset + a.bytes;
}

// Every pair of blocks whose phases meet is disjoint; returns how many pairs that do not meet
// share bytes.
int check_pairs(const Plan& plan) {
  int shared = 0;
  for (int i = 0; i < plan.block_count(); ++i) {
    for (int j = i + 1; j < plan.block_count(); ++j) {
      const PlanBlock& a = plan.block(i);
      const PlanBlock& b = plan.block(j);
      if ((a.phases & b.phases) != 0) {
        EXPECT_FALSE(overlap(a, b)) << a.name << " and " << b.name;
      } else if (overlap(a, b)) {
        ++shared;
      }
    }
  }
  return shared;
}

// Two phases: persistent "w" (1000 B), startup-only "s1" (600) and "s2" (300), learning-only "l1"
// (500) and "l2" (700), a persistent tail "t" (64).
Plan two_phase_plan() {
  Plan plan;
  const uint32_t startup = plan.phase("startup");
  const uint32_t learning = plan.phase("learning");
  EXPECT_EQ(startup, 1u);
  EXPECT_EQ(learning, 2u);
  EXPECT_EQ(plan.phase("startup"), startup);  // the same name, the same bit
  plan.add("w", 1000);
  plan.set_phases(learning);
  plan.add("l1", 500);
  plan.add("l2", 700);
  plan.set_phases(startup);
  plan.add("s1", 600);
  plan.add("s2", 300);
  plan.set_phases(Plan::kAllPhases);
  plan.add("t", 64);
  return plan;
}

TEST(PlanPhases, BlocksOfDisjointPhasesShareBytesAndNoOthersDo) {
  const Plan plan = two_phase_plan();
  ASSERT_TRUE(plan.status().ok()) << plan.status().message();
  EXPECT_GT(check_pairs(plan), 0);
  // By hand: w [0, 1000); l1 at 1024, l2 at 1536 (end 2236); s1 at 1024 under l1 and l2, s2 at
  // 1664 after s1 (blocks of one mask keep their order); t past everything at 2240.
  EXPECT_EQ(plan.block(1).offset, 1024u);
  EXPECT_EQ(plan.block(2).offset, 1536u);
  EXPECT_EQ(plan.block(3).offset, 1024u);
  EXPECT_EQ(plan.block(4).offset, 1664u);
  EXPECT_EQ(plan.block(5).offset, 2240u);
  EXPECT_EQ(plan.total_bytes(), 2304u);
  EXPECT_EQ(plan.persistent_bytes(), 1064u);
  EXPECT_EQ(plan.phase_bytes(1), 1000u + 600 + 300 + 64);
  EXPECT_EQ(plan.phase_bytes(2), 1000u + 500 + 700 + 64);
  // Laid end to end: 1000, 1024+500, 1536+700, 2240+600, 2880+300, 3200+64.
  EXPECT_EQ(plan.unphased_bytes(), 3264u);
}

TEST(PlanPhases, OneMaskIsTheBumpLayout) {
  const size_t sizes[] = {1, 63, 64, 65, 1000, 7, 4096, 3};
  const size_t aligns[] = {64, 4, 16, 64, 8, 1, 64, 2};
  Plan plain;
  Plan phased;
  const uint32_t only = phased.phase("only");
  phased.set_phases(only);
  size_t end = 0;
  for (int i = 0; i < 8; ++i) {
    plain.add("b", sizes[i], aligns[i]);
    phased.add("b", sizes[i], aligns[i]);
    const size_t offset = (end + aligns[i] - 1) / aligns[i] * aligns[i];
    EXPECT_EQ(plain.block(i).offset, offset);
    EXPECT_EQ(phased.block(i).offset, offset);
    end = offset + sizes[i];
  }
  EXPECT_EQ(plain.total_bytes(), end);
  EXPECT_EQ(phased.total_bytes(), end);
  EXPECT_EQ(plain.unphased_bytes(), end);
  EXPECT_EQ(check_pairs(phased), 0);
}

TEST(PlanPhases, ManyBlocksNeverOverlapWhenTheirPhasesMeet) {
  // Pseudo-random sizes, alignments and masks over three phases: the pairwise rule holds and
  // the total is the highest end.
  Plan plan;
  for (const char* name : {"a", "b", "c"})
    plan.phase(name);
  uint32_t x = 12345;
  for (int i = 0; i < 120; ++i) {
    x = x * 1103515245u + 12345u;
    const uint32_t mask = (x >> 8) % 8;
    plan.set_phases(mask == 0 ? Plan::kAllPhases : mask);
    plan.add("x", (x >> 12) % 5000, size_t{1} << ((x >> 4) % 7));
  }
  ASSERT_TRUE(plan.status().ok());
  EXPECT_GT(check_pairs(plan), 0);
  size_t end = 0;
  for (int i = 0; i < plan.block_count(); ++i) {
    const PlanBlock& b = plan.block(i);
    EXPECT_EQ(b.offset % b.alignment, 0u);
    if (b.offset + b.bytes > end) end = b.offset + b.bytes;
  }
  EXPECT_EQ(plan.total_bytes(), end);
  EXPECT_LT(plan.total_bytes(), plan.unphased_bytes());
  for (uint32_t bit : {1u, 2u, 4u})
    EXPECT_LE(plan.phase_bytes(bit), plan.total_bytes());
}

TEST(PlanPhases, ALayoutKeepsItsOffsetsAndLaterBlocksFollowIt) {
  const Plan layout = two_phase_plan();
  Plan plan;
  plan.add("before", 10);
  const uint32_t other = plan.phase("other");  // bit 0 here; the layout's phases come after
  plan.add_layout(layout);
  plan.add("after", 8);
  ASSERT_TRUE(plan.status().ok()) << plan.status().message();
  ASSERT_EQ(plan.block_count(), 1 + layout.block_count() + 1);
  EXPECT_EQ(other, 1u);
  EXPECT_EQ(plan.phase_count(), 3);
  for (int i = 0; i < layout.block_count(); ++i) {
    EXPECT_STREQ(plan.block(1 + i).name, layout.block(i).name);
    EXPECT_EQ(plan.block(1 + i).offset, 64 + layout.block(i).offset);
  }
  EXPECT_EQ(plan.block(1 + 1).phases, 4u);  // l1: "learning", bit 2 in this plan
  EXPECT_EQ(plan.block(1 + 3).phases, 2u);  // s1: "startup", bit 1
  EXPECT_EQ(plan.block(1).phases, Plan::kAllPhases);
  EXPECT_EQ(plan.block(plan.block_count() - 1).offset, 64 + layout.total_bytes());
  EXPECT_EQ(plan.total_bytes(), 64 + layout.total_bytes() + 8);
}

struct Free {
  void operator()(void* p) const { std::free(p); }
};

TEST(PlanPhases, AnArenaFollowingALayoutCarvesWhereThePlanPlaced) {
  const Plan layout = two_phase_plan();
  Plan plan;
  plan.add("before", 10);
  plan.add_layout(layout);
  plan.add("after", 8);
  std::unique_ptr<void, Free> region(std::aligned_alloc(64, 4096));
  std::memset(region.get(), 0, 4096);
  uint8_t* base = static_cast<uint8_t*>(region.get());
  Arena arena(base, plan.total_bytes());
  void* p = nullptr;
  ASSERT_TRUE(arena.allocate("before", 10, 64, &p).ok());
  ASSERT_TRUE(arena.begin_layout(layout).ok());
  void* addresses[8] = {};
  for (int i = 0; i < layout.block_count(); ++i) {
    const PlanBlock& b = layout.block(i);
    ASSERT_TRUE(arena.allocate(b.name, b.bytes, b.alignment, &addresses[i]).ok()) << b.name;
    EXPECT_EQ(static_cast<uint8_t*>(addresses[i]) - base,
              static_cast<ptrdiff_t>(plan.block(1 + i).offset));
  }
  ASSERT_TRUE(arena.end_layout().ok());
  ASSERT_TRUE(arena.allocate("after", 8, 64, &p).ok());
  EXPECT_EQ(static_cast<uint8_t*>(p) - base, static_cast<ptrdiff_t>(plan.block(7).offset));
  EXPECT_EQ(arena.high_water(), plan.total_bytes());
  EXPECT_EQ(arena.remaining(), 0u);
  // s1 is the bytes of l1: what the startup wrote, the learning sees.
  EXPECT_EQ(addresses[3], addresses[1]);
}

TEST(PlanPhases, AnArenaRefusesWhatTheLayoutDoesNotList) {
  const Plan layout = two_phase_plan();
  std::unique_ptr<void, Free> region(std::aligned_alloc(64, 8192));
  void* p = nullptr;
  {
    Arena arena(region.get(), 8192);
    ASSERT_TRUE(arena.begin_layout(layout).ok());
    ASSERT_TRUE(arena.allocate("w", 1000, 64, &p).ok());
    const Status wrong = arena.allocate("l1", 501, 64, &p);
    EXPECT_EQ(wrong.code(), StatusCode::kFailedPrecondition);
    EXPECT_NE(std::strstr(wrong.message(), "l1"), nullptr) << wrong.message();
    EXPECT_EQ(p, nullptr);
  }
  {
    Arena arena(region.get(), 8192);
    ASSERT_TRUE(arena.begin_layout(layout).ok());
    ASSERT_TRUE(arena.allocate("w", 1000, 64, &p).ok());
    EXPECT_EQ(arena.end_layout().code(), StatusCode::kFailedPrecondition);  // five not carved
  }
  {
    Arena arena(region.get(), layout.total_bytes() - 1);
    EXPECT_EQ(arena.begin_layout(layout).code(), StatusCode::kOutOfMemory);
  }
}

TEST(PlanPhases, WithoutTheOverlayALayoutIsCarvedEndToEnd) {
  const Plan layout = two_phase_plan();
  std::unique_ptr<void, Free> region(std::aligned_alloc(64, 8192));
  uint8_t* base = static_cast<uint8_t*>(region.get());
  Arena arena(base, layout.unphased_bytes());
  arena.set_overlay(false);
  ASSERT_TRUE(arena.begin_layout(layout).ok());
  const size_t end_to_end[] = {0, 1024, 1536, 2240, 2880, 3200};
  for (int i = 0; i < layout.block_count(); ++i) {
    const PlanBlock& b = layout.block(i);
    void* p = nullptr;
    ASSERT_TRUE(arena.allocate(b.name, b.bytes, b.alignment, &p).ok());
    EXPECT_EQ(static_cast<uint8_t*>(p) - base, static_cast<ptrdiff_t>(end_to_end[i]));
  }
  ASSERT_TRUE(arena.end_layout().ok());
  EXPECT_EQ(arena.high_water(), layout.unphased_bytes());
}

}  // namespace
}  // namespace rls
