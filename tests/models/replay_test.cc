#include "models/replay.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <set>
#include <vector>

namespace rls::models {
namespace {

// A replay over its own exactly-planned region.
struct ReplayFixture {
  explicit ReplayFixture(ReplayConfig config) {
    Plan plan;
    Replay::plan(config, plan);
    EXPECT_TRUE(plan.status().ok());
    region.reset(
        static_cast<uint8_t*>(std::aligned_alloc(64, (plan.total_bytes() + 63) / 64 * 64)));
    arena = Arena(region.get(), plan.total_bytes());
    status = replay.bind(config, arena);
    planned = plan.total_bytes();
  }
  struct Free {
    void operator()(uint8_t* p) const { std::free(p); }
  };
  std::unique_ptr<uint8_t, Free> region;
  Arena arena;
  Replay replay;
  Status status;
  size_t planned = 0;
};

std::vector<uint8_t> make_frame(int id) {
  std::vector<uint8_t> frame(kFrameBytes, 255);
  // Distinct frames that differ in one byte only, to make the byte compare matter.
  frame[static_cast<size_t>(id) % kFrameBytes] = static_cast<uint8_t>(id / kFrameBytes);
  frame[kFrameBytes - 1] = static_cast<uint8_t>(id & 0xFF);
  return frame;
}

TEST(Replay, HighWaterEqualsPlan) {
  ReplayFixture f({1000, 50});
  ASSERT_TRUE(f.status.ok()) << f.status.message();
  EXPECT_EQ(f.arena.high_water(), f.planned);
}

TEST(Replay, IdenticalFramesAreStoredOnce) {
  ReplayFixture f({100, 10});
  ASSERT_TRUE(f.status.ok());
  const auto a = make_frame(1);
  const auto b = make_frame(2);
  uint32_t sa = 0, sa2 = 0, sb = 0;
  bool is_new = false;
  ASSERT_TRUE(f.replay.acquire_frame(a.data(), &sa, &is_new).ok());
  EXPECT_TRUE(is_new);
  ASSERT_TRUE(f.replay.acquire_frame(b.data(), &sb, &is_new).ok());
  EXPECT_TRUE(is_new);
  ASSERT_TRUE(f.replay.acquire_frame(a.data(), &sa2, &is_new).ok());
  EXPECT_FALSE(is_new);
  EXPECT_EQ(sa, sa2);
  EXPECT_NE(sa, sb);
  EXPECT_EQ(f.replay.frames_in_use(), 2);
  EXPECT_EQ(std::memcmp(f.replay.frame(sb), b.data(), kFrameBytes), 0);
}

TEST(Replay, FramesAreFreedWhenTheLastTransitionGoes) {
  ReplayFixture f({2, 10});
  ASSERT_TRUE(f.status.ok());
  uint32_t slots[4];
  bool is_new = false;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(f.replay.acquire_frame(make_frame(i).data(), &slots[i], &is_new).ok());
  }
  f.replay.add(slots[0], 0, 0.0f, false, slots[1]);
  f.replay.add(slots[1], 1, 0.0f, false, slots[2]);
  for (int i = 0; i < 3; ++i)
    f.replay.release_frame(slots[i]);               // only transitions hold them now
  EXPECT_EQ(f.replay.frames_in_use(), 4);           // slot 3 is still pinned by us
  f.replay.add(slots[2], 2, 1.0f, true, slots[3]);  // overwrites (0 -> 1): frame 0 unused
  EXPECT_EQ(f.replay.size(), 2);
  EXPECT_EQ(f.replay.frames_in_use(), 3);
  // Frame 0 is gone: acquiring it again stores it anew.
  uint32_t again = 0;
  ASSERT_TRUE(f.replay.acquire_frame(make_frame(0).data(), &again, &is_new).ok());
  EXPECT_TRUE(is_new);
}

TEST(Replay, FullFrameStoreIsAnErrorWithNumbers) {
  ReplayFixture f({10, 2});
  ASSERT_TRUE(f.status.ok());
  uint32_t slot = 0;
  bool is_new = false;
  ASSERT_TRUE(f.replay.acquire_frame(make_frame(0).data(), &slot, &is_new).ok());
  ASSERT_TRUE(f.replay.acquire_frame(make_frame(1).data(), &slot, &is_new).ok());
  Status status = f.replay.acquire_frame(make_frame(2).data(), &slot, &is_new);
  EXPECT_EQ(status.code(), StatusCode::kOutOfMemory);
  EXPECT_NE(std::strstr(status.message(), "2 frame slots"), nullptr) << status.message();
}

TEST(Replay, SampleReturnsStoredTransitionsWithPotentials) {
  ReplayFixture f({50, 8});
  ASSERT_TRUE(f.status.ok());
  uint32_t slots[5];
  bool is_new = false;
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(f.replay.acquire_frame(make_frame(i).data(), &slots[i], &is_new).ok());
    f.replay.set_potential(slots[i], 0.25f * static_cast<float>(i));
  }
  for (int i = 0; i < 4; ++i)
    f.replay.add(slots[i], i, i == 3 ? 1.0f : -1.0f, i == 3, slots[i + 1]);
  Rng rng(3, 1);
  TransitionBatch batch;
  ASSERT_TRUE(f.replay.sample(32, rng, &batch).ok());
  std::set<int> seen;
  for (int b = 0; b < 32; ++b) {
    const int i = batch.actions[b];  // action i was stored with frames i -> i+1
    seen.insert(i);
    EXPECT_EQ(std::memcmp(batch.frames[b], make_frame(i).data(), kFrameBytes), 0);
    EXPECT_EQ(std::memcmp(batch.next_frames[b], make_frame(i + 1).data(), kFrameBytes), 0);
    EXPECT_EQ(batch.potentials[b], 0.25f * static_cast<float>(i));
    EXPECT_EQ(batch.next_potentials[b], 0.25f * static_cast<float>(i + 1));
    EXPECT_EQ(batch.terminals[b], i == 3 ? 1 : 0);
    EXPECT_EQ(batch.rewards[b], i == 3 ? 1.0f : -1.0f);
  }
  EXPECT_EQ(seen.size(), 4u);  // 32 draws over 4 transitions miss one with p < 1e-3
}

TEST(Replay, SampleRejectsBadBatchAndEmptyReplay) {
  ReplayFixture f({50, 8});
  ASSERT_TRUE(f.status.ok());
  Rng rng(1, 1);
  TransitionBatch batch;
  EXPECT_EQ(f.replay.sample(32, rng, &batch).code(), StatusCode::kFailedPrecondition);
  EXPECT_EQ(f.replay.sample(0, rng, &batch).code(), StatusCode::kOutOfRange);
  EXPECT_EQ(f.replay.sample(TransitionBatch::kMaxBatch + 1, rng, &batch).code(),
            StatusCode::kOutOfRange);
}

TEST(Replay, BadConfigIsRejected) {
  EXPECT_FALSE(Replay::validate({0, 10}).ok());
  EXPECT_FALSE(Replay::validate({10, 1}).ok());
}

// Random traffic against a naive model (a map from content to reference count): the index with
// backward-shift deletion must never lose or duplicate a frame.
TEST(Replay, RandomTrafficMatchesANaiveModel) {
  const int kFrames = 40;
  ReplayFixture f({25, 64});
  ASSERT_TRUE(f.status.ok());
  Rng rng(17, 2);
  std::map<int, int> refs;                // frame id -> references held by transitions
  std::vector<std::pair<int, int>> ring;  // (s, s') ids of live transitions, oldest first
  int current = static_cast<int>(rng.uniform_below(kFrames));
  uint32_t current_slot = 0;
  bool is_new = false;
  ASSERT_TRUE(f.replay.acquire_frame(make_frame(current).data(), &current_slot, &is_new).ok());
  for (int step = 0; step < 3000; ++step) {
    const int next = static_cast<int>(rng.uniform_below(kFrames));
    uint32_t next_slot = 0;
    ASSERT_TRUE(f.replay.acquire_frame(make_frame(next).data(), &next_slot, &is_new).ok());
    // A frame is new exactly when nothing (transition or pin) references it.
    const bool expected_new = refs[next] == 0 && next != current;
    ASSERT_EQ(is_new, expected_new) << "step " << step;
    f.replay.add(current_slot, step % 4, 0.0f, false, next_slot);
    ring.emplace_back(current, next);
    ++refs[current];
    ++refs[next];
    if (ring.size() > 25) {
      --refs[ring.front().first];
      --refs[ring.front().second];
      ring.erase(ring.begin());
    }
    f.replay.release_frame(current_slot);
    current = next;
    current_slot = next_slot;
    int live = 0;
    for (const auto& [id, count] : refs)
      live += (count > 0 || id == current) ? 1 : 0;
    ASSERT_EQ(f.replay.frames_in_use(), live) << "step " << step;
  }
}

TEST(Replay, RestoreRebuildsTheIndex) {
  ReplayFixture f({10, 8});
  ASSERT_TRUE(f.status.ok());
  uint32_t s0 = 0, s1 = 0;
  bool is_new = false;
  ASSERT_TRUE(f.replay.acquire_frame(make_frame(0).data(), &s0, &is_new).ok());
  ASSERT_TRUE(f.replay.acquire_frame(make_frame(1).data(), &s1, &is_new).ok());
  f.replay.add(s0, 1, 0.0f, false, s1);
  f.replay.release_frame(s0);
  f.replay.release_frame(s1);
  ASSERT_TRUE(f.replay.restore(1, 1).ok());
  uint32_t again = 0;
  ASSERT_TRUE(f.replay.acquire_frame(make_frame(1).data(), &again, &is_new).ok());
  EXPECT_FALSE(is_new);
  EXPECT_EQ(again, s1);
  EXPECT_FALSE(f.replay.restore(11, 0).ok());
  EXPECT_FALSE(f.replay.restore(3, 1).ok());  // not full, so head must equal size
}

}  // namespace
}  // namespace rls::models
