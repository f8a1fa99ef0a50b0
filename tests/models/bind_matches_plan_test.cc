// Every planned object of models/ carves, when bound, exactly the blocks its plan lists: the same
// names in the same order, the same sizes, alignments and offsets, and the arena's high-water mark
// after bind() is the plan's total. Each configuration switches blocks on or off.
#include <gtest/gtest.h>

#include "models/agent.h"
#include "models/network.h"
#include "models/optimizer.h"
#include "models/potential_trainer.h"
#include "models/replay.h"
#include "runtime/arena.h"
#include "runtime/plan.h"
#include "tests/bind_matches_plan.h"
#include "tests/models/agent_harness.h"

namespace rls::models {
namespace {

using test_util::expect_bind_carves_plan;

TEST(BindMatchesPlan, Replay) {
  for (const ReplayConfig config : {ReplayConfig{1000, 25}, ReplayConfig{7, 900}}) {
    SCOPED_TRACE(config.capacity);
    Plan plan;
    Replay::plan(config, plan);
    EXPECT_EQ(plan.block_count(), 11);
    Replay replay;
    expect_bind_carves_plan(plan, [&](Arena& arena) { return replay.bind(config, arena); });
  }
}

TEST(BindMatchesPlan, Optimizer) {
  for (const OptimizerConfig config :
       {centred_rmsprop_defaults(), nesterov_sgd_defaults(), adam_defaults()}) {
    SCOPED_TRACE(static_cast<int>(config.kind));
    Plan plan;
    Optimizer::plan(config, 1001, "q.optimizer", plan);
    EXPECT_EQ(plan.block_count(), 1);
    Optimizer optimizer;
    expect_bind_carves_plan(
        plan, [&](Arena& arena) { return optimizer.bind(config, 1001, "q.optimizer", arena); });
  }
}

TEST(BindMatchesPlan, PotentialTrainer) {
  PotentialTrainingConfig config;
  config.batch = 7;
  Plan plan;
  PotentialTrainer::plan(config, 35, 4, 1, plan);
  EXPECT_EQ(plan.block_count(), 5);  // the optimiser's state and four of its own
  PotentialTrainer trainer;
  expect_bind_carves_plan(plan,
                          [&](Arena& arena) { return trainer.bind(config, 35, 4, 1, arena); });
}

TEST(BindMatchesPlan, Network) {
  for (const bool trainable : {true, false}) {
    SCOPED_TRACE(trainable ? "trainable" : "inference");
    const NetworkConfig config{5, 3, trainable};
    Plan plan;
    Network::plan(config, "p", plan);
    EXPECT_EQ(plan.block_count(), trainable ? 9 : 3);
    Network network;
    expect_bind_carves_plan(plan, [&](Arena& arena) { return network.bind(config, "p", arena); });
  }
}

TEST(BindMatchesPlan, AgentInEveryConfiguration) {
  struct Variant {
    bool shaping, init_q_from_p, merge, cache;
  };
  for (const Variant v : {Variant{true, false, true, true}, Variant{false, false, true, true},
                          Variant{false, true, false, false}, Variant{true, false, false, true},
                          Variant{false, false, true, false}}) {
    SCOPED_TRACE(testing::Message()
                 << "shaping " << v.shaping << " init_q_from_p " << v.init_q_from_p << " merge "
                 << v.merge << " cache " << v.cache);
    AgentConfig config = small_agent_config(5);
    config.replay.capacity = 500;
    config.shaping = v.shaping;
    config.init_q_from_p = v.init_q_from_p;
    config.merge_repeated_frames = v.merge;
    config.cache_target_values = v.cache;
    config.max_demonstrations = 35;
    Plan plan;
    Agent::plan(config, plan);
    Agent agent;
    expect_bind_carves_plan(plan, [&](Arena& arena) { return agent.bind(config, arena); });
  }
}

}  // namespace
}  // namespace rls::models
