// P, its trainer and the kernel scratch carved from one region sized by one plan, and the
// teacher's demonstrations to train it on: shared by the potential trainer's tests and its slow
// 30x30 run.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "env/grid_demonstrations.h"
#include "env/grid_nav.h"
#include "models/network.h"
#include "models/potential_trainer.h"
#include "runtime/arena.h"
#include "runtime/environment.h"
#include "runtime/host/heap_guard.h"
#include "runtime/plan.h"
#include "runtime/rng.h"

namespace rls::models::potential_rig {

constexpr int kActions = 4;

struct Demonstrations {
  std::vector<uint8_t> frames;
  std::vector<int32_t> actions;
  int32_t count = 0;
};

inline Demonstrations collect(int grid) {
  GridNav env;
  EXPECT_TRUE(GridNav::create(GridConfig::paper(grid), &env).ok());
  Demonstrations demos;
  const int64_t pairs = demonstration_pair_count(env, 5);
  demos.frames.resize(static_cast<size_t>(pairs) * kFrameBytes);
  demos.actions.resize(static_cast<size_t>(pairs));
  EXPECT_TRUE(collect_demonstrations(env, 5, demos.frames.data(), demos.actions.data(),
                                     static_cast<int32_t>(pairs), &demos.count)
                  .ok());
  EXPECT_EQ(demos.count, 5 * (2 * grid - 3));
  return demos;
}

struct TrainingRig {
  TrainingRig(const PotentialTrainingConfig& config, int max_samples, bool trainable = true)
      : network_config{config.batch > 32 ? config.batch : 32, kActions, trainable} {
    Plan plan;
    Network::plan(network_config, "p", plan);
    PotentialTrainer::plan(config, max_samples, kActions, 1, plan);
    scratch_bytes = Network::scratch_bytes(network_config);
    plan.add("p.scratch", scratch_bytes);
    plan_status = plan.status();
    planned = plan.total_bytes();
    memory = static_cast<uint8_t*>(std::aligned_alloc(64, (planned + 64) / 64 * 64));
    arena = Arena(memory, planned);
    bind_status = p.bind(network_config, "p", arena);
    if (bind_status.ok()) bind_status = trainer.bind(config, max_samples, kActions, 1, arena);
    if (bind_status.ok()) bind_status = arena.allocate("p.scratch", scratch_bytes, 64, &scratch);
  }
  ~TrainingRig() { std::free(memory); }
  TrainingRig(const TrainingRig&) = delete;
  TrainingRig& operator=(const TrainingRig&) = delete;

  Status train(const Demonstrations& demos, uint64_t seed, PotentialReport* report) {
    Rng init(seed, 1);
    p.initialise(init);
    Rng shuffle(seed, 2);
    return trainer.train(p, demos.frames.data(), nullptr, demos.actions.data(), demos.count,
                         shuffle, scratch, scratch_bytes, report);
  }

  NetworkConfig network_config;
  uint8_t* memory = nullptr;
  size_t planned = 0;
  Arena arena;
  Network p;
  PotentialTrainer trainer;
  void* scratch = nullptr;
  size_t scratch_bytes = 0;
  Status plan_status;
  Status bind_status;
};

// Trains P with the reference settings on the N x N grid's demonstrations and checks that it
// learnt the teacher (and allocated nothing while training).
inline void train_and_check(int grid) {
  const Demonstrations demos = collect(grid);
  const PotentialTrainingConfig config;  // the reference: 50 epochs, batch 32, Nesterov 0.01/0.9
  TrainingRig setup(config, demos.count);
  ASSERT_TRUE(setup.plan_status.ok()) << setup.plan_status.message();
  ASSERT_TRUE(setup.bind_status.ok()) << setup.bind_status.message();
  EXPECT_EQ(setup.arena.high_water(), setup.planned);

  PotentialReport report;
  const uint64_t allocations = heap_guard::allocation_count();
  const auto start = std::chrono::steady_clock::now();
  const Status status = setup.train(demos, 1, &report);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(heap_guard::allocation_count(), allocations);  // training allocates nothing

  std::printf(
      "P on %dx%d: %d samples, %d epochs, %llu updates, final loss %.6f (last epoch "
      "%.6f), agreement %.4f, %.2f s\n",
      grid, grid, report.samples, report.epochs, static_cast<unsigned long long>(report.updates),
      report.final_loss, report.last_epoch_loss, report.teacher_agreement, seconds);
  EXPECT_EQ(report.samples, demos.count);
  EXPECT_EQ(report.epochs, 50);
  const uint64_t batches = static_cast<uint64_t>((demos.count + 31) / 32);
  EXPECT_EQ(report.updates, 50u * batches);  // partial last batches are trained on too
  EXPECT_EQ(report.teacher_agreement, 1.0f);
  // One-hot MSE at the untrained output (q ~ 0.01) is ~0.25; a trained P is far below it.
  EXPECT_LT(report.final_loss, 0.1f);
  EXPECT_TRUE(std::isfinite(report.last_epoch_loss));
}

}  // namespace rls::models::potential_rig
