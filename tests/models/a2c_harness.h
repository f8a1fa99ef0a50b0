// Test helper: an A2C learner on the paper's grid in its own exactly-planned region, with P
// trained on the teacher's demonstrations when shaping is on.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>

#include "env/grid_demonstrations.h"
#include "env/grid_nav.h"
#include "models/a2c.h"
#include "runtime/arena.h"
#include "runtime/crc32.h"
#include "runtime/plan.h"

namespace rls::models {

class A2cHarness {
 public:
  A2cHarness(int grid_size, A2cConfig config) : config_(config) {
    EXPECT_TRUE(GridNav::create(GridConfig::paper(grid_size), &grid).ok());
    config_.actions = grid.action_count();
    if (config_.shaping) {
      config_.max_demonstrations = static_cast<int32_t>(demonstration_pair_count(grid, 5));
    }
    A2c::plan(config_, plan);
    EXPECT_TRUE(plan.status().ok()) << plan.status().message();
    region_.reset(
        static_cast<uint8_t*>(std::aligned_alloc(64, (plan.total_bytes() + 63) / 64 * 64)));
    arena = Arena(region_.get(), plan.total_bytes());
    learner = std::make_unique<A2c>();
    status = learner->bind(config_, arena);
    if (status.ok()) status = learner->initialise(grid);
  }

  Status train_potential(PotentialReport* report = nullptr) {
    int32_t count = 0;
    RLS_RETURN_IF_ERROR(collect_demonstrations(grid, 5, learner->demonstration_frames(),
                                               learner->demonstration_actions(),
                                               config_.max_demonstrations, &count));
    PotentialReport local;
    return learner->train_potential(count, report != nullptr ? report : &local);
  }

  uint32_t weights_crc() const {
    return crc32(learner->net().parameters(), learner->net().parameter_count() * sizeof(float));
  }

  const A2cConfig& config() const { return config_; }

  GridNav grid;
  Plan plan;
  Arena arena;
  std::unique_ptr<A2c> learner;
  Status status;

 private:
  struct Free {
    void operator()(uint8_t* p) const { std::free(p); }
  };
  A2cConfig config_;
  std::unique_ptr<uint8_t, Free> region_;
};

}  // namespace rls::models
