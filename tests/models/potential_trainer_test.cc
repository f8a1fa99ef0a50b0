// P trained on the teacher's demonstrations (env/) must pick the teacher's action on every
// demonstration state; the loss and its gradient scale are checked against a hand computation.
#include "models/potential_trainer.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "env/demonstrations.h"
#include "env/grid_nav.h"
#include "models/network.h"
#include "models/optimizer.h"
#include "runtime/arena.h"
#include "runtime/environment.h"
#include "runtime/heap_guard.h"
#include "runtime/plan.h"
#include "runtime/rng.h"

namespace rls::models {
namespace {

constexpr int kActions = 4;

struct Demonstrations {
  std::vector<uint8_t> frames;
  std::vector<int32_t> actions;
  int32_t count = 0;
};

Demonstrations collect(int grid) {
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

// P, its trainer and the kernel scratch carved from one region sized by one plan.
struct TrainingRig {
  TrainingRig(const PotentialTrainingConfig& config, int max_samples, bool trainable = true)
      : network_config{config.batch > 32 ? config.batch : 32, kActions, trainable} {
    Plan plan;
    Network::plan(network_config, "p", plan);
    PotentialTrainer::plan(config, max_samples, kActions, plan);
    scratch_bytes = Network::scratch_bytes(network_config);
    plan.add("p.scratch", scratch_bytes);
    plan_status = plan.status();
    planned = plan.total_bytes();
    memory = static_cast<uint8_t*>(std::aligned_alloc(64, (planned + 64) / 64 * 64));
    arena = Arena(memory, planned);
    bind_status = p.bind(network_config, "p", arena);
    if (bind_status.ok()) bind_status = trainer.bind(config, max_samples, kActions, arena);
    if (bind_status.ok()) bind_status = arena.allocate("p.scratch", scratch_bytes, 64, &scratch);
  }
  ~TrainingRig() { std::free(memory); }
  TrainingRig(const TrainingRig&) = delete;
  TrainingRig& operator=(const TrainingRig&) = delete;

  Status train(const Demonstrations& demos, uint64_t seed, PotentialReport* report) {
    Rng init(seed, 1);
    p.initialise(init);
    Rng shuffle(seed, 2);
    return trainer.train(p, demos.frames.data(), demos.actions.data(), demos.count, shuffle,
                         scratch, scratch_bytes, report);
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

void train_and_check(int grid) {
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

TEST(PotentialTrainerTest, Learns5x5TeacherOnEveryDemonstrationState) {
  train_and_check(5);
}

TEST(PotentialTrainerTest, Learns15x15TeacherOnEveryDemonstrationState) {
  train_and_check(15);
}

// 30x30 (285 samples) is slow under sanitizers and the issue asks only for 5x5 and 15x15;
// run with --gtest_also_run_disabled_tests for the numbers.
TEST(PotentialTrainerTest, DISABLED_Learns30x30Teacher) {
  train_and_check(30);
}

TEST(PotentialTrainerTest, SameSeedSameWeights) {
  const Demonstrations demos = collect(5);
  PotentialTrainingConfig config;
  config.epochs = 3;
  TrainingRig a(config, demos.count);
  TrainingRig b(config, demos.count);
  ASSERT_TRUE(a.bind_status.ok() && b.bind_status.ok());
  PotentialReport ra, rb;
  ASSERT_TRUE(a.train(demos, 7, &ra).ok());
  ASSERT_TRUE(b.train(demos, 7, &rb).ok());
  EXPECT_EQ(std::memcmp(a.p.parameters(), b.p.parameters(),
                        Network::parameter_count(kActions) * sizeof(float)),
            0);
  EXPECT_EQ(ra.final_loss, rb.final_loss);
  // Training again on the same trainer starts from a fresh optimiser state: same result again.
  ASSERT_TRUE(a.train(demos, 7, &ra).ok());
  EXPECT_EQ(std::memcmp(a.p.parameters(), b.p.parameters(),
                        Network::parameter_count(kActions) * sizeof(float)),
            0);
}

// One update of plain SGD on one full batch equals p - lr * dMSE/dp computed here: the targets are
// one-hot, the mean runs over batch and actions (gradient 2 (q - t) / (B A)), the output linear.
TEST(PotentialTrainerTest, OneStepMatchesHandComputedMseGradient) {
  const Demonstrations demos = collect(5);
  constexpr int kBatch = 8;
  PotentialTrainingConfig config;
  config.epochs = 1;
  config.batch = kBatch;
  config.optimizer = nesterov_sgd_defaults();
  config.optimizer.momentum = 0.0f;  // p -= lr * grad
  TrainingRig setup(config, kBatch);
  ASSERT_TRUE(setup.bind_status.ok()) << setup.bind_status.message();
  Demonstrations first = demos;
  first.count = kBatch;

  // The expected update, from a copy of the initial P.
  TrainingRig reference(config, kBatch);
  ASSERT_TRUE(reference.bind_status.ok());
  Rng init(3, 1);
  reference.p.initialise(init);
  const uint8_t* frames[kBatch];
  for (int i = 0; i < kBatch; ++i)
    frames[i] = first.frames.data() + static_cast<size_t>(i) * kFrameBytes;
  float q[kBatch * kActions];
  ASSERT_TRUE(
      reference.p.forward(frames, kBatch, q, reference.scratch, reference.scratch_bytes).ok());
  float grad_q[kBatch * kActions];
  double loss = 0.0;
  for (int b = 0; b < kBatch; ++b) {
    for (int a = 0; a < kActions; ++a) {
      const double d = q[b * kActions + a] - (a == first.actions[b] ? 1.0 : 0.0);
      loss += d * d / (kBatch * kActions);
      grad_q[b * kActions + a] = static_cast<float>(2.0 * d / (kBatch * kActions));
    }
  }
  ASSERT_TRUE(reference.p.backward(grad_q, reference.scratch, reference.scratch_bytes).ok());

  PotentialReport report;
  ASSERT_TRUE(setup.train(first, 3, &report).ok());
  EXPECT_EQ(report.updates, 1u);
  EXPECT_NEAR(report.last_epoch_loss, loss, 1e-6 * (1.0 + loss));
  const size_t count = Network::parameter_count(kActions);
  const float lr = config.optimizer.learning_rate;
  size_t mismatches = 0;
  double max_step = 0.0;
  for (size_t i = 0; i < count; ++i) {
    const double expected =
        static_cast<double>(reference.p.parameters()[i]) - lr * reference.p.gradients()[i];
    const double step = std::fabs(lr * reference.p.gradients()[i]);
    max_step = std::max(max_step, step);
    // The shuffle reorders the batch, so sums run in another order: allow float rounding.
    if (std::fabs(setup.p.parameters()[i] - expected) > 1e-7 + 1e-3 * step) ++mismatches;
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_GT(max_step, 1e-6);  // the step was not trivially zero

  // evaluate() is the same MSE over all samples, and argmax agreement, without updating.
  float eval_loss = 0.0f, agreement = 0.0f;
  ASSERT_TRUE(reference.trainer
                  .evaluate(reference.p, first.frames.data(), first.actions.data(), kBatch,
                            reference.scratch, reference.scratch_bytes, &eval_loss, &agreement)
                  .ok());
  EXPECT_NEAR(eval_loss, loss, 1e-6);
  int agree = 0;
  for (int b = 0; b < kBatch; ++b) {
    int best = 0;
    for (int a = 1; a < kActions; ++a) {
      if (q[b * kActions + a] > q[b * kActions + best]) best = a;
    }
    agree += best == first.actions[b];
  }
  EXPECT_FLOAT_EQ(agreement, static_cast<float>(agree) / kBatch);
}

TEST(PotentialTrainerTest, BadInputsAreStatuses) {
  const Demonstrations demos = collect(5);
  const PotentialTrainingConfig config;
  {
    TrainingRig inference(config, demos.count, /*trainable=*/false);
    ASSERT_TRUE(inference.bind_status.ok());
    PotentialReport report;
    EXPECT_EQ(inference.train(demos, 1, &report).code(), StatusCode::kInvalidArgument);
  }
  TrainingRig setup(config, 10);
  ASSERT_TRUE(setup.bind_status.ok());
  EXPECT_EQ(setup.train(demos, 1, nullptr).code(), StatusCode::kOutOfRange);  // 35 > 10
  Demonstrations bad = demos;
  bad.count = 10;
  bad.actions[4] = kActions;
  EXPECT_EQ(setup.train(bad, 1, nullptr).code(), StatusCode::kOutOfRange);
  PotentialTrainer unbound;
  Rng rng(1, 1);
  EXPECT_EQ(unbound
                .train(setup.p, demos.frames.data(), demos.actions.data(), 1, rng, setup.scratch,
                       setup.scratch_bytes, nullptr)
                .code(),
            StatusCode::kFailedPrecondition);
  PotentialTrainingConfig zero_epochs;
  zero_epochs.epochs = 0;
  EXPECT_FALSE(PotentialTrainer::validate(zero_epochs, 10, kActions).ok());
  Plan plan;
  PotentialTrainer::plan(zero_epochs, 10, kActions, plan);
  EXPECT_FALSE(plan.status().ok());
}

}  // namespace
}  // namespace rls::models
