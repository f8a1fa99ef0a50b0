// Each optimiser against its update rule computed here in double, step by step, on a few
// parameters; plus the DeepMind-vs-PyTorch epsilon placement pinned by a literal number.
#include "models/optimizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "runtime/arena.h"
#include "runtime/plan.h"

namespace rls::models {
namespace {

constexpr int kCount = 3;
constexpr int kSteps = 3;
const double kInitial[kCount] = {1.0, -0.5, 0.25};
const double kGrads[kSteps][kCount] = {{0.5, -1.0, 0.1}, {0.2, 0.3, -0.4}, {-0.1, 0.0, 2.0}};

struct BoundOptimizer {
  explicit BoundOptimizer(const OptimizerConfig& config, size_t count = kCount) {
    Plan plan;
    Optimizer::plan(config, count, "q.optimizer", plan);
    plan_status = plan.status();
    planned = plan.total_bytes();
    memory = static_cast<uint8_t*>(std::aligned_alloc(64, (planned + 64) / 64 * 64));
    arena = Arena(memory, planned);
    bind_status = optimizer.bind(config, count, "q.optimizer", arena);
  }
  ~BoundOptimizer() { std::free(memory); }
  BoundOptimizer(const BoundOptimizer&) = delete;
  BoundOptimizer& operator=(const BoundOptimizer&) = delete;

  uint8_t* memory = nullptr;
  size_t planned = 0;
  Arena arena;
  Optimizer optimizer;
  Status plan_status;
  Status bind_status;
};

// Runs kSteps of `optimizer` and compares with `expected` after each.
template <typename Reference>
void check_steps(Optimizer& optimizer, Reference reference) {
  float params[kCount];
  double expected[kCount];
  for (int i = 0; i < kCount; ++i) {
    params[i] = static_cast<float>(kInitial[i]);
    expected[i] = kInitial[i];
  }
  for (int s = 0; s < kSteps; ++s) {
    float grads[kCount];
    for (int i = 0; i < kCount; ++i)
      grads[i] = static_cast<float>(kGrads[s][i]);
    ASSERT_TRUE(optimizer.step(params, grads).ok());
    reference(s + 1, kGrads[s], expected);
    for (int i = 0; i < kCount; ++i) {
      EXPECT_NEAR(params[i], expected[i], 1e-6 * (1.0 + std::fabs(expected[i])))
          << "step " << s + 1 << " parameter " << i;
    }
  }
  EXPECT_EQ(optimizer.step_count(), static_cast<uint64_t>(kSteps));
}

TEST(OptimizerTest, Defaults) {
  const OptimizerConfig rms = centred_rmsprop_defaults();
  EXPECT_EQ(rms.kind, OptimizerKind::kCentredRmsProp);
  EXPECT_FLOAT_EQ(rms.learning_rate, 0.00025f);
  EXPECT_FLOAT_EQ(rms.rho, 0.95f);
  EXPECT_FLOAT_EQ(rms.epsilon, 0.01f);
  const OptimizerConfig sgd = nesterov_sgd_defaults();
  EXPECT_EQ(sgd.kind, OptimizerKind::kNesterovSgd);
  EXPECT_FLOAT_EQ(sgd.learning_rate, 0.01f);
  EXPECT_FLOAT_EQ(sgd.momentum, 0.9f);
  const OptimizerConfig adam = adam_defaults();
  EXPECT_EQ(adam.kind, OptimizerKind::kAdam);
  EXPECT_FLOAT_EQ(adam.learning_rate, 0.0001f);
  EXPECT_FLOAT_EQ(adam.beta1, 0.9f);
  EXPECT_FLOAT_EQ(adam.beta2, 0.999f);
  EXPECT_FLOAT_EQ(adam.adam_epsilon, 1e-8f);
}

TEST(OptimizerTest, CentredRmsPropMatchesDeepMindRule) {
  OptimizerConfig config = centred_rmsprop_defaults();
  config.learning_rate = 0.01f;  // large enough that the steps are visible in float
  BoundOptimizer bound(config);
  ASSERT_TRUE(bound.plan_status.ok()) << bound.plan_status.message();
  ASSERT_TRUE(bound.bind_status.ok()) << bound.bind_status.message();
  EXPECT_EQ(bound.optimizer.state_count(), 2u * kCount);
  EXPECT_EQ(bound.arena.high_water(), bound.planned);
  double g[kCount] = {}, g2[kCount] = {};
  const double rho = static_cast<double>(0.95f), lr = static_cast<double>(0.01f),
               eps = static_cast<double>(0.01f);
  check_steps(bound.optimizer, [&](int, const double* grad, double* p) {
    for (int i = 0; i < kCount; ++i) {
      g[i] = rho * g[i] + (1 - rho) * grad[i];
      g2[i] = rho * g2[i] + (1 - rho) * grad[i] * grad[i];
      p[i] -= lr * grad[i] / std::sqrt(g2[i] - g[i] * g[i] + eps);  // eps inside the root
    }
  });
  // The state a checkpoint saves: [g][g^2].
  for (int i = 0; i < kCount; ++i) {
    EXPECT_NEAR(bound.optimizer.state()[i], g[i], 1e-7);
    EXPECT_NEAR(bound.optimizer.state()[kCount + i], g2[i], 1e-7);
  }
}

TEST(OptimizerTest, CentredRmsPropFirstStepPinsEpsilonInsideTheRoot) {
  // Defaults, gradient 1: g = 0.05, g2 = 0.05, step = 0.00025 / sqrt(0.05 - 0.0025 + 0.01)
  // = 0.00104257...; PyTorch's centered=True (eps outside) would step 0.00109676.
  BoundOptimizer bound(centred_rmsprop_defaults(), 1);
  ASSERT_TRUE(bound.bind_status.ok());
  float p = 0.0f;
  const float grad = 1.0f;
  ASSERT_TRUE(bound.optimizer.step(&p, &grad).ok());
  EXPECT_NEAR(p, -0.00104257207f, 1e-9);
}

TEST(OptimizerTest, NesterovMatchesLasagne) {
  const OptimizerConfig config = nesterov_sgd_defaults();
  BoundOptimizer bound(config);
  ASSERT_TRUE(bound.bind_status.ok());
  EXPECT_EQ(bound.optimizer.state_count(), static_cast<size_t>(kCount));
  EXPECT_EQ(bound.arena.high_water(), bound.planned);
  double v[kCount] = {};
  const double lr = static_cast<double>(0.01f), mu = static_cast<double>(0.9f);
  check_steps(bound.optimizer, [&](int, const double* grad, double* p) {
    for (int i = 0; i < kCount; ++i) {
      v[i] = mu * v[i] - lr * grad[i];
      p[i] += mu * v[i] - lr * grad[i];
    }
  });
  for (int i = 0; i < kCount; ++i)
    EXPECT_NEAR(bound.optimizer.state()[i], v[i], 1e-8);
}

TEST(OptimizerTest, NesterovFirstStepByHand) {
  BoundOptimizer bound(nesterov_sgd_defaults(), 1);
  ASSERT_TRUE(bound.bind_status.ok());
  float p = 1.0f;
  float grad = 0.5f;
  ASSERT_TRUE(bound.optimizer.step(&p, &grad).ok());
  EXPECT_NEAR(p, 0.9905f, 1e-7);  // v = -0.005; p += 0.9 v - 0.005
  grad = 0.2f;
  ASSERT_TRUE(bound.optimizer.step(&p, &grad).ok());
  // v = 0.9 * -0.005 - 0.002 = -0.0065; p = 0.9905 + 0.9 * -0.0065 - 0.002 = 0.98265
  EXPECT_NEAR(p, 0.98265f, 1e-7);
}

TEST(OptimizerTest, AdamMatchesBiasCorrectedRule) {
  OptimizerConfig config = adam_defaults();
  config.learning_rate = 0.01f;
  BoundOptimizer bound(config);
  ASSERT_TRUE(bound.bind_status.ok());
  EXPECT_EQ(bound.optimizer.state_count(), 2u * kCount);
  double m[kCount] = {}, v[kCount] = {};
  const double lr = static_cast<double>(0.01f), b1 = static_cast<double>(0.9f),
               b2 = static_cast<double>(0.999f), eps = static_cast<double>(1e-8f);
  check_steps(bound.optimizer, [&](int t, const double* grad, double* p) {
    for (int i = 0; i < kCount; ++i) {
      m[i] = b1 * m[i] + (1 - b1) * grad[i];
      v[i] = b2 * v[i] + (1 - b2) * grad[i] * grad[i];
      const double m_hat = m[i] / (1 - std::pow(b1, t));
      const double v_hat = v[i] / (1 - std::pow(b2, t));
      p[i] -= lr * m_hat / (std::sqrt(v_hat) + eps);
    }
  });
  // The state a checkpoint saves: [m][v].
  for (int i = 0; i < kCount; ++i) {
    EXPECT_NEAR(bound.optimizer.state()[i], m[i], 1e-7);
    EXPECT_NEAR(bound.optimizer.state()[kCount + i], v[i], 1e-7);
  }
}

// begin_step() plus update() on ranges in any order (as the backward pass hands out layers,
// last first) gives step()'s bits for every rule, over several steps; a range outside the
// parameters is refused.
TEST(OptimizerTest, UpdatesInRangesEqualOneStep) {
  constexpr size_t kMany = 1000;
  const OptimizerConfig configs[] = {centred_rmsprop_defaults(), nesterov_sgd_defaults(),
                                     adam_defaults()};
  for (const OptimizerConfig& config : configs) {
    SCOPED_TRACE(static_cast<int>(config.kind));
    BoundOptimizer whole(config, kMany);
    BoundOptimizer pieces(config, kMany);
    ASSERT_TRUE(whole.bind_status.ok() && pieces.bind_status.ok());
    std::vector<float> p_whole(kMany), p_pieces(kMany), grad(kMany);
    for (size_t i = 0; i < kMany; ++i)
      p_whole[i] = p_pieces[i] = std::sin(static_cast<float>(i));
    const size_t cuts[] = {0, 3, 17, 640, 999, kMany};
    for (int step = 0; step < 4; ++step) {
      for (size_t i = 0; i < kMany; ++i)
        grad[i] = std::cos(static_cast<float>(i * (step + 2)));
      ASSERT_TRUE(whole.optimizer.step(p_whole.data(), grad.data()).ok());
      ASSERT_TRUE(pieces.optimizer.begin_step().ok());
      for (int r = 4; r >= 0; --r) {
        ASSERT_TRUE(
            pieces.optimizer.update(p_pieces.data(), grad.data(), cuts[r], cuts[r + 1] - cuts[r])
                .ok());
      }
      ASSERT_EQ(std::memcmp(p_whole.data(), p_pieces.data(), kMany * sizeof(float)), 0)
          << "step " << step;
    }
    EXPECT_EQ(pieces.optimizer.step_count(), whole.optimizer.step_count());
    EXPECT_EQ(pieces.optimizer.update(p_pieces.data(), grad.data(), 990, 11).code(),
              StatusCode::kOutOfRange);
  }
}

TEST(OptimizerTest, ResetZeroesStateAndStepCount) {
  for (const OptimizerConfig& config :
       {centred_rmsprop_defaults(), nesterov_sgd_defaults(), adam_defaults()}) {
    BoundOptimizer bound(config);
    ASSERT_TRUE(bound.bind_status.ok());
    float fresh[kCount] = {1.0f, -0.5f, 0.25f};
    const float grads[kCount] = {0.5f, -1.0f, 0.1f};
    ASSERT_TRUE(bound.optimizer.step(fresh, grads).ok());
    float again[kCount] = {1.0f, -0.5f, 0.25f};
    ASSERT_TRUE(bound.optimizer.step(again, grads).ok());
    ASSERT_TRUE(bound.optimizer.step(again, grads).ok());
    bound.optimizer.reset();
    EXPECT_EQ(bound.optimizer.step_count(), 0u);
    for (size_t i = 0; i < bound.optimizer.state_count(); ++i) {
      EXPECT_EQ(bound.optimizer.state()[i], 0.0f);
    }
    float after_reset[kCount] = {1.0f, -0.5f, 0.25f};
    ASSERT_TRUE(bound.optimizer.step(after_reset, grads).ok());
    for (int i = 0; i < kCount; ++i)
      EXPECT_EQ(after_reset[i], fresh[i]);
    EXPECT_EQ(bound.optimizer.step_count(), 1u);
  }
}

TEST(OptimizerTest, BadConfigsAndUnboundStepAreErrors) {
  Optimizer unbound;
  float p = 0.0f, grad = 1.0f;
  EXPECT_EQ(unbound.step(&p, &grad).code(), StatusCode::kFailedPrecondition);
  OptimizerConfig bad = centred_rmsprop_defaults();
  bad.epsilon = 0.0f;
  BoundOptimizer no_epsilon(bad);
  EXPECT_EQ(no_epsilon.bind_status.code(), StatusCode::kInvalidArgument);
  bad = nesterov_sgd_defaults();
  bad.momentum = 1.0f;
  BoundOptimizer no_momentum(bad);
  EXPECT_EQ(no_momentum.bind_status.code(), StatusCode::kInvalidArgument);
  Plan plan;
  Optimizer::plan(bad, 10, "p", plan);
  EXPECT_FALSE(plan.status().ok());
  // Bound twice is refused.
  BoundOptimizer twice(adam_defaults());
  ASSERT_TRUE(twice.bind_status.ok());
  EXPECT_EQ(twice.optimizer.bind(adam_defaults(), kCount, "q.optimizer", twice.arena).code(),
            StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace rls::models
