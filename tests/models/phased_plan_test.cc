// The phased plans of the DQN agent and the A2C learner: P's training blocks share bytes with
// the learning's, and a run on that layout is bit-identical to the same run with every block in
// bytes of its own (Arena::set_overlay(false), the layout before phases), fresh and resumed from
// a checkpoint (where P is loaded, not trained). Both regions start filled with the same
// non-zero bytes, so a block read before it is written after P's training would differ.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "env/grid_demonstrations.h"
#include "env/grid_nav.h"
#include "models/a2c.h"
#include "models/a2c_checkpoint.h"
#include "models/agent.h"
#include "models/checkpoint.h"
#include "models/protocol.h"
#include "runtime/arena.h"
#include "runtime/byte_stream.h"
#include "runtime/crc32.h"
#include "runtime/plan.h"
#include "tests/models/agent_harness.h"

namespace rls::models {
namespace {

class VectorSink final : public ByteSink {
 public:
  Status write(const void* data, size_t bytes) override {
    const uint8_t* p = static_cast<const uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + bytes);
    return Status::Ok();
  }
  std::vector<uint8_t> bytes_;
};

struct Free {
  void operator()(void* p) const { std::free(p); }
};

// A region for `plan`, overlaid or end to end, filled with 0x5a.
struct Region {
  Region(const Plan& plan, bool overlay) {
    const size_t bytes = overlay ? plan.total_bytes() : plan.unphased_bytes();
    memory.reset(std::aligned_alloc(64, (bytes + 63) / 64 * 64));
    std::memset(memory.get(), 0x5a, bytes);
    arena = Arena(memory.get(), bytes);
    arena.set_overlay(overlay);
  }
  std::unique_ptr<void, Free> memory;
  Arena arena;
};

uint32_t network_crc(const Network& net, uint32_t crc = 0) {
  return crc32(net.parameters(), net.parameter_count() * sizeof(float), crc);
}
uint32_t optimizer_crc(const Optimizer& optimizer, uint32_t crc) {
  return crc32(optimizer.state(), optimizer.state_count() * sizeof(float), crc);
}

const CheckpointField kTask[] = {{"grid_size", 5}};

// --- A2C -----------------------------------------------------------------------------------

A2cConfig a2c_config(const GridNav& grid) {
  A2cConfig config;
  config.actions = grid.action_count();
  config.actors = 4;
  config.rollout = 5;
  config.potential.epochs = 5;
  config.max_demonstrations = static_cast<int32_t>(demonstration_pair_count(grid, 5));
  return config;
}

struct A2cRig {
  explicit A2cRig(bool overlay) {
    EXPECT_TRUE(GridNav::create(GridConfig::paper(5), &grid).ok());
    config = a2c_config(grid);
    A2c::plan(config, plan);
    EXPECT_TRUE(plan.status().ok());
    region = std::make_unique<Region>(plan, overlay);
    learner = std::make_unique<A2c>();
    EXPECT_TRUE(learner->bind(config, region->arena).ok());
    EXPECT_TRUE(learner->initialise(grid).ok());
  }
  void train_potential() {
    int32_t count = 0;
    ASSERT_TRUE(collect_demonstrations(grid, 5, learner->demonstration_frames(),
                                       learner->demonstration_actions(), config.max_demonstrations,
                                       &count)
                    .ok());
    PotentialReport report;
    ASSERT_TRUE(learner->train_potential(count, &report).ok());
  }
  void steps(int n) {
    for (int i = 0; i < n; ++i)
      ASSERT_TRUE(learner->step(grid).ok());
  }
  uint32_t crc() {
    uint32_t crc = network_crc(learner->net());
    crc = network_crc(learner->p(), crc);
    crc = optimizer_crc(learner->optimizer(), crc);
    const int rows = learner->rollout_step() * config.actors;
    return crc32(learner->rollout_rewards(), static_cast<size_t>(rows) * sizeof(float), crc);
  }
  GridNav grid;
  A2cConfig config;
  Plan plan;
  std::unique_ptr<Region> region;
  std::unique_ptr<A2c> learner;
};

TEST(PhasedPlan, A2cTrainingBlocksShareTheLearningsBytes) {
  A2cRig rig(true);
  const Plan& plan = rig.plan;
  EXPECT_LT(plan.total_bytes(), plan.unphased_bytes());
  // P's gradients and its optimiser's state lie in bytes the learner's update uses.
  auto find = [&](const char* name) -> const PlanBlock& {
    for (int i = 0; i < plan.block_count(); ++i) {
      if (std::strcmp(plan.block(i).name, name) == 0) return plan.block(i);
    }
    ADD_FAILURE() << name;
    return plan.block(0);
  };
  const PlanBlock& p_gradients = find("p.gradients");
  const PlanBlock& ac_gradients = find("ac.gradients");
  EXPECT_LT(p_gradients.offset, ac_gradients.offset + ac_gradients.bytes);
  EXPECT_LT(ac_gradients.offset, p_gradients.offset + p_gradients.bytes);
  EXPECT_EQ(find("ac.parameters").phases, Plan::kAllPhases);
  EXPECT_EQ(find("p.parameters").phases, Plan::kAllPhases);
  // The bound learner's arena is the plan's total and no more.
  EXPECT_EQ(rig.region->arena.high_water(), plan.total_bytes());
}

TEST(PhasedPlan, A2cRunIsBitIdenticalToTheLayoutWithoutOverlay) {
  A2cRig overlaid(true);
  A2cRig apart(false);
  overlaid.train_potential();
  apart.train_potential();
  EXPECT_EQ(overlaid.crc(), apart.crc());
  overlaid.steps(17);  // three updates and two steps into the fourth rollout
  apart.steps(17);
  EXPECT_EQ(overlaid.learner->counters().updates, 3);
  EXPECT_EQ(overlaid.crc(), apart.crc());
}

TEST(PhasedPlan, A2cResumedRunIsBitIdenticalToTheLayoutWithoutOverlay) {
  A2cRig apart(false);
  apart.train_potential();
  apart.steps(22);
  std::vector<uint8_t> saved;
  {
    A2cRig first(true);
    first.train_potential();
    first.steps(7);
    VectorSink sink;
    ASSERT_TRUE(save_a2c_checkpoint(*first.learner, A2cProtocolState(), kTask, 1, sink).ok());
    saved = sink.bytes_;
  }
  A2cRig resumed(true);  // P loaded, never trained here
  A2cProtocolState state;
  BufferSource source(saved.data(), saved.size());
  const Status status = load_a2c_checkpoint(*resumed.learner, &state, kTask, 1, source);
  ASSERT_TRUE(status.ok()) << status.message();
  resumed.steps(15);
  EXPECT_EQ(resumed.learner->counters().updates, 4);
  EXPECT_EQ(resumed.crc(), apart.crc());
}

TEST(PhasedPlan, A2cRefusesToTrainPAfterTheFirstStep) {
  A2cRig rig(true);
  rig.steps(1);
  int32_t count = 0;
  ASSERT_TRUE(collect_demonstrations(rig.grid, 5, rig.learner->demonstration_frames(),
                                     rig.learner->demonstration_actions(),
                                     rig.config.max_demonstrations, &count)
                  .ok());
  PotentialReport report;
  EXPECT_EQ(rig.learner->train_potential(count, &report).code(), StatusCode::kFailedPrecondition);
}

// --- DQN -----------------------------------------------------------------------------------

struct AgentRig {
  explicit AgentRig(bool overlay) {
    EXPECT_TRUE(GridNav::create(GridConfig::paper(5), &grid).ok());
    config = small_agent_config(5);
    config.max_demonstrations = static_cast<int32_t>(demonstration_pair_count(grid, 5));
    config.potential.epochs = 5;
    Agent::plan(config, plan);
    EXPECT_TRUE(plan.status().ok());
    region = std::make_unique<Region>(plan, overlay);
    agent = std::make_unique<Agent>();
    EXPECT_TRUE(agent->bind(config, region->arena).ok());
  }
  void train_potential() {
    int32_t count = 0;
    ASSERT_TRUE(collect_demonstrations(grid, 5, agent->demonstration_frames(),
                                       agent->demonstration_actions(), config.max_demonstrations,
                                       &count)
                    .ok());
    PotentialReport report;
    ASSERT_TRUE(agent->train_potential(count, &report).ok());
  }
  // Whole epochs of 100 steps, their scores and losses appended: gradient steps begin at step 64
  // (replay_start), so the checkpoint after epoch 1 comes 9 of them in.
  void epochs(int n, ProtocolState& state) {
    ProtocolConfig protocol;
    protocol.steps_per_epoch = 100;
    for (int e = 0; e < n; ++e) {
      EpochResult result;
      ASSERT_TRUE(run_epoch(*agent, grid, protocol, state, nullptr, &result).ok());
      scores.push_back(result.score);
      losses.push_back(result.mean_loss);
    }
  }
  uint32_t crc() const {
    uint32_t crc = network_crc(agent->q());
    crc = network_crc(agent->q_target(), crc);
    return optimizer_crc(agent->q_optimizer(), crc);
  }
  GridNav grid;
  AgentConfig config;
  Plan plan;
  std::unique_ptr<Region> region;
  std::unique_ptr<Agent> agent;
  std::vector<int64_t> scores;
  std::vector<float> losses;
};

TEST(PhasedPlan, DqnTrainingBlocksShareTheLearningsBytes) {
  AgentRig rig(true);
  EXPECT_LT(rig.plan.total_bytes(), rig.plan.unphased_bytes());
  EXPECT_EQ(rig.region->arena.high_water(), rig.plan.total_bytes());
  int shared = 0;
  for (int i = 0; i < rig.plan.block_count(); ++i) {
    for (int j = i + 1; j < rig.plan.block_count(); ++j) {
      const PlanBlock& a = rig.plan.block(i);
      const PlanBlock& b = rig.plan.block(j);
      const bool overlap = a.bytes != 0 && b.bytes != 0 && a.offset < b.offset + b.bytes &&
                           b.offset < a.offset + a.bytes;
      if (!overlap) continue;
      EXPECT_EQ(a.phases & b.phases, 0u) << a.name << " and " << b.name;
      ++shared;
    }
  }
  EXPECT_GT(shared, 0);
}

TEST(PhasedPlan, DqnRunIsBitIdenticalToTheLayoutWithoutOverlayFreshAndResumed) {
  AgentRig apart(false);
  apart.train_potential();
  ProtocolState apart_state;
  apart.epochs(3, apart_state);
  ASSERT_GT(apart.agent->counters().grad_steps, 0);

  AgentRig overlaid(true);
  overlaid.train_potential();
  ProtocolState state;
  overlaid.epochs(1, state);
  VectorSink sink;
  ASSERT_TRUE(save_checkpoint(*overlaid.agent, state, kTask, 1, sink).ok());
  overlaid.epochs(2, state);
  EXPECT_EQ(overlaid.crc(), apart.crc());
  EXPECT_EQ(overlaid.scores, apart.scores);
  EXPECT_EQ(overlaid.losses, apart.losses);

  AgentRig resumed(true);  // P loaded, never trained here
  ProtocolState resumed_state;
  BufferSource source(sink.bytes_.data(), sink.bytes_.size());
  const Status status = load_checkpoint(*resumed.agent, &resumed_state, kTask, 1, source);
  ASSERT_TRUE(status.ok()) << status.message();
  resumed.scores = {apart.scores[0]};
  resumed.losses = {apart.losses[0]};
  resumed.epochs(2, resumed_state);
  EXPECT_EQ(resumed.crc(), apart.crc());
  EXPECT_EQ(resumed.scores, apart.scores);
  EXPECT_EQ(resumed.losses, apart.losses);
}

}  // namespace
}  // namespace rls::models
