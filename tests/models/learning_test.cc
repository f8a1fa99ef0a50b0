// The bounded learning test: with shaping on the paper's 5x5 grid, DQN learns a greedy policy that
// reaches the goal. Budget: at most 12 epochs of 1,000 steps (epsilon decays over 4,000 steps from a
// replay start of 200); in the runs measured while writing it, seeds 1 and 2 first succeeded after
// 6,000 and 1,500 steps. No assertion on time.
#include <gtest/gtest.h>

#include "models/protocol.h"
#include "tests/models/agent_harness.h"

namespace rls::models {
namespace {

TEST(Learning, ShapedDqnReachesTheGoalOn5x5) {
  AgentConfig config = small_agent_config(5);
  config.replay_start = 200;
  config.epsilon_decay_steps = 4000;
  config.seed = 1;
  AgentHarness h(5, config);
  ASSERT_TRUE(h.status.ok()) << h.status.message();
  PotentialReport report;
  ASSERT_TRUE(h.train_potential(&report).ok());
  EXPECT_EQ(report.teacher_agreement, 1.0f);

  ProtocolConfig protocol;
  protocol.steps_per_epoch = 1000;
  protocol.test_steps = 100;
  ProtocolState state;
  EpochResult result;
  for (int epoch = 0; epoch < 12 && state.score == 0; ++epoch) {
    ASSERT_TRUE(run_epoch(*h.agent, h.grid, protocol, state, nullptr, &result).ok());
  }
  ASSERT_EQ(state.score, 1) << "no greedy test session reached the goal in 12 epochs";
  // A success can never be shorter than the shortest route (2N - 3 = 7 moves).
  EXPECT_GE(result.test_steps, 7);
  EXPECT_LE(result.test_steps, 100);
  // Replaying the greedy policy from the start must reach the goal again (the network is fixed).
  bool success = false;
  int steps = 0;
  ASSERT_TRUE(h.agent->test_session(h.grid, 100, &success, &steps).ok());
  EXPECT_TRUE(success);
  EXPECT_EQ(steps, result.test_steps);
}

}  // namespace
}  // namespace rls::models
