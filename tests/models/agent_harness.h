// Test helper: an agent on the grid in its own exactly-planned region, with P trained on the
// teacher's demonstrations when the configuration uses P.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>

#include "env/grid_demonstrations.h"
#include "env/grid_nav.h"
#include "models/agent.h"
#include "runtime/arena.h"
#include "runtime/crc32.h"
#include "runtime/plan.h"

namespace rls::models {

// Small, fast defaults for tests: the paper's values except for a short epsilon decay and replay.
inline AgentConfig small_agent_config(int grid_size) {
  AgentConfig config;
  config.replay.capacity = 20000;
  config.replay.frame_capacity = grid_size * grid_size;
  config.replay_start = 64;
  config.epsilon_decay_steps = 2000;
  config.potential.epochs = 50;
  return config;
}

class AgentHarness {
 public:
  AgentHarness(int grid_size, AgentConfig config) : config_(config) {
    EXPECT_TRUE(GridNav::create(GridConfig::paper(grid_size), &grid).ok());
    if (uses_potential(config_)) {
      config_.max_demonstrations = static_cast<int32_t>(demonstration_pair_count(grid, 5));
    }
    Agent::plan(config_, plan);
    EXPECT_TRUE(plan.status().ok()) << plan.status().message();
    region_.reset(
        static_cast<uint8_t*>(std::aligned_alloc(64, (plan.total_bytes() + 63) / 64 * 64)));
    arena = Arena(region_.get(), plan.total_bytes());
    agent = std::make_unique<Agent>();
    status = agent->bind(config_, arena);
  }

  // Collects the teacher's demonstrations and trains P.
  Status train_potential(PotentialReport* report = nullptr) {
    int32_t count = 0;
    RLS_RETURN_IF_ERROR(collect_demonstrations(grid, 5, agent->demonstration_frames(),
                                               agent->demonstration_actions(),
                                               config_.max_demonstrations, &count));
    PotentialReport local;
    return agent->train_potential(count, report != nullptr ? report : &local);
  }

  uint32_t weights_crc() {
    const size_t bytes = agent->q().parameter_count() * sizeof(float);
    uint32_t crc = crc32(agent->q().parameters(), bytes);
    return crc32(agent->q_target().parameters(), bytes, crc);
  }

  const AgentConfig& config() const { return config_; }

  GridNav grid;
  Plan plan;
  Arena arena;
  std::unique_ptr<Agent> agent;
  Status status;

 private:
  struct Free {
    void operator()(uint8_t* p) const { std::free(p); }
  };
  AgentConfig config_;
  std::unique_ptr<uint8_t, Free> region_;
};

}  // namespace rls::models
