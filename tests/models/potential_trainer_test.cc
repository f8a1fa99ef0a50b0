// P trained on the teacher's demonstrations (env/) must pick the teacher's action on every
// demonstration state; the loss and its gradient scale are checked against a hand computation.
#include "models/potential_trainer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "models/network.h"
#include "models/optimizer.h"
#include "runtime/plan.h"
#include "runtime/rng.h"
#include "tests/models/potential_trainer_rig.h"

namespace rls::models {
namespace {

using potential_rig::collect;
using potential_rig::Demonstrations;
using potential_rig::kActions;
using potential_rig::train_and_check;
using potential_rig::TrainingRig;

TEST(PotentialTrainerTest, Learns5x5TeacherOnEveryDemonstrationState) {
  train_and_check(5);
}

TEST(PotentialTrainerTest, Learns15x15TeacherOnEveryDemonstrationState) {
  train_and_check(15);
}

// 30x30 is in potential_trainer_30x30_test.cc, labelled slow.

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
                        Network::parameter_count(kActions, 1) * sizeof(float)),
            0);
  EXPECT_EQ(ra.final_loss, rb.final_loss);
  // Training again on the same trainer starts from a fresh optimiser state: same result again.
  ASSERT_TRUE(a.train(demos, 7, &ra).ok());
  EXPECT_EQ(std::memcmp(a.p.parameters(), b.p.parameters(),
                        Network::parameter_count(kActions, 1) * sizeof(float)),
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
  const size_t count = Network::parameter_count(kActions, 1);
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
                  .evaluate(reference.p, first.frames.data(), nullptr, first.actions.data(), kBatch,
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
                .train(setup.p, demos.frames.data(), nullptr, demos.actions.data(), 1, rng,
                       setup.scratch, setup.scratch_bytes, nullptr)
                .code(),
            StatusCode::kFailedPrecondition);
  PotentialTrainingConfig zero_epochs;
  zero_epochs.epochs = 0;
  EXPECT_FALSE(PotentialTrainer::validate(zero_epochs, 10, kActions, 1).ok());
  Plan plan;
  PotentialTrainer::plan(zero_epochs, 10, kActions, 1, plan);
  EXPECT_FALSE(plan.status().ok());
}

}  // namespace
}  // namespace rls::models
