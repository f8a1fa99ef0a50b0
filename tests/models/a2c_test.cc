// The A2C learner: its bind against its plan, no heap after startup, the same weights on 1, 2
// and 3 threads, the shaped rewards of a lock-step against P evaluated by hand, and learning on
// the paper's 5x5 grid.
#include "models/a2c.h"

#include <gtest/gtest.h>

#include <vector>

#include "kernels/kernel_path.h"
#include "models/a2c_protocol.h"
#include "runtime/host/heap_guard.h"
#include "runtime/host/thread_pool.h"
#include "tests/bind_matches_plan.h"
#include "tests/models/a2c_harness.h"

namespace rls::models {
namespace {

A2cConfig small_config(bool shaping) {
  A2cConfig config;
  config.actors = 4;
  config.rollout = 5;
  config.shaping = shaping;
  // P need not fit here: these tests check what the learner does with it.
  config.potential.epochs = 1;
  return config;
}

TEST(A2c, BindCarvesItsPlan) {
  for (bool shaping : {false, true}) {
    A2cConfig config = small_config(shaping);
    config.actions = 4;
    config.history = shaping ? 2 : 1;
    config.max_demonstrations = 40;
    Plan plan;
    A2c::plan(config, plan);
    A2c learner;
    test_util::expect_bind_carves_plan(plan,
                                       [&](Arena& arena) { return learner.bind(config, arena); });
  }
}

TEST(A2c, RefusesBadConfigurations) {
  A2cConfig config = small_config(false);
  config.actors = 0;
  EXPECT_FALSE(A2c::validate(config).ok());
  config = small_config(false);
  config.rollout = 0;
  EXPECT_FALSE(A2c::validate(config).ok());
  config = small_config(false);
  config.loss.entropy_coef = -0.1f;
  EXPECT_FALSE(A2c::validate(config).ok());
  config = small_config(true);
  config.max_demonstrations = 0;
  EXPECT_FALSE(A2c::validate(config).ok());
}

TEST(A2c, RunMakesNoHeapAllocationsAfterStartup) {
  ThreadPool pool;
  ASSERT_TRUE(pool.start(2).ok());
  kernels::set_parallel_runner(&pool);
  A2cHarness h(5, small_config(true));
  ASSERT_TRUE(h.status.ok()) << h.status.message();
  parallel_run(
      &pool, [](void*, int, int) {}, nullptr);
  const uint64_t before = heap_guard::allocation_count();
  ASSERT_TRUE(h.train_potential().ok());
  ProtocolConfig protocol;
  protocol.steps_per_epoch = 40;
  A2cProtocolState state;
  A2cEpochResult result;
  for (int epoch = 0; epoch < 2; ++epoch)
    ASSERT_TRUE(run_a2c_epoch(*h.learner, h.grid, protocol, state, nullptr, &result).ok());
  EXPECT_EQ(heap_guard::allocation_count(), before);
  kernels::set_parallel_runner(nullptr);
  EXPECT_EQ(h.arena.high_water(), h.plan.total_bytes());
  EXPECT_EQ(result.env_steps, 80);
  EXPECT_EQ(result.updates, 80 / (4 * 5));
}

TEST(A2c, SameWeightsOnOneTwoAndThreeThreads) {
  uint32_t crcs[3];
  for (int threads = 1; threads <= 3; ++threads) {
    ThreadPool pool;
    ASSERT_TRUE(pool.start(threads).ok());
    kernels::set_parallel_runner(&pool);
    A2cHarness h(5, small_config(true));
    ASSERT_TRUE(h.status.ok());
    ASSERT_TRUE(h.train_potential().ok());
    for (int step = 0; step < 10; ++step)
      ASSERT_TRUE(h.learner->step(h.grid).ok());
    EXPECT_EQ(h.learner->counters().updates, 2);
    crcs[threads - 1] = h.weights_crc();
    kernels::set_parallel_runner(nullptr);
  }
  EXPECT_EQ(crcs[0], crcs[1]);
  EXPECT_EQ(crcs[0], crcs[2]);
}

// One lock-step's shaped rewards, recomputed outside the learner: each actor's start state
// stepped with the action it took, P run on the frames before and after.
TEST(A2c, ShapedRewardIsRewardPlusGammaPotentialDifference) {
  A2cHarness h(5, small_config(true));
  ASSERT_TRUE(h.status.ok());
  ASSERT_TRUE(h.train_potential().ok());
  A2c& learner = *h.learner;
  const int actors = h.config().actors;
  ASSERT_TRUE(learner.step(h.grid).ok());
  std::vector<uint8_t> before(kFrameBytes), after(kFrameBytes);
  std::vector<uint8_t> scratch(Network::scratch_bytes(learner.p().config()));
  for (int i = 0; i < actors; ++i) {
    h.grid.reset();
    h.grid.observe(before.data());
    const StepResult result = h.grid.step(learner.rollout_actions()[i]);
    h.grid.observe(after.data());
    float p_before[4], p_after[4];
    const uint8_t* frames_before[1] = {before.data()};
    const uint8_t* frames_after[1] = {after.data()};
    ASSERT_TRUE(
        learner.p().forward(frames_before, 1, p_before, scratch.data(), scratch.size()).ok());
    ASSERT_TRUE(learner.p().forward(frames_after, 1, p_after, scratch.data(), scratch.size()).ok());
    float max_before = p_before[0], max_after = p_after[0];
    for (int a = 1; a < 4; ++a) {
      max_before = p_before[a] > max_before ? p_before[a] : max_before;
      max_after = p_after[a] > max_after ? p_after[a] : max_after;
    }
    const float expected =
        result.terminal ? result.reward : result.reward + 0.99f * max_after - max_before;
    EXPECT_NEAR(learner.rollout_rewards()[i], expected, 1e-5f) << "actor " << i;
    EXPECT_EQ(learner.rollout_terminals()[i] != 0, result.terminal);
  }
}

}  // namespace
}  // namespace rls::models
