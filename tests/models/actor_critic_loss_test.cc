// The actor-critic arithmetic against independent references: n-step returns written out by
// hand across terminals and the rollout's end, the loss's gradient against central finite
// differences of a double-precision loss, the gradient-norm clip against a naive norm, and the
// sampled actions' frequencies against the softmax.
#include "models/actor_critic_loss.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "runtime/rng.h"

namespace rls::models::actor_critic {
namespace {

TEST(NStepReturns, CutAtTerminalsAndBootstrappedAtTheEnd) {
  // Two actors, three steps; actor 0 ends an episode at step 1, actor 1 never.
  const float gamma = 0.9f;
  const float rewards[6] = {1.0f,  -1.0f,  // t = 0: actor 0, actor 1
                            2.0f,  0.5f,   // t = 1
                            -3.0f, 4.0f};  // t = 2
  const uint8_t terminals[6] = {0, 0, 1, 0, 0, 0};
  const float bootstrap[2] = {10.0f, 20.0f};
  float returns[6];
  n_step_returns(rewards, terminals, bootstrap, 3, 2, gamma, returns);
  // Actor 0: R2 = -3 + 0.9 * 10 = 6; R1 = 2 (terminal); R0 = 1 + 0.9 * 2 = 2.8.
  EXPECT_FLOAT_EQ(returns[4], 6.0f);
  EXPECT_FLOAT_EQ(returns[2], 2.0f);
  EXPECT_FLOAT_EQ(returns[0], 2.8f);
  // Actor 1: R2 = 4 + 18 = 22; R1 = 0.5 + 19.8 = 20.3; R0 = -1 + 18.27 = 17.27.
  EXPECT_FLOAT_EQ(returns[5], 22.0f);
  EXPECT_FLOAT_EQ(returns[3], 20.3f);
  EXPECT_FLOAT_EQ(returns[1], 17.27f);
}

TEST(NStepReturns, TerminalAtTheLastStepIgnoresTheBootstrap) {
  const float rewards[2] = {0.0f, 5.0f};
  const uint8_t terminals[2] = {0, 1};
  const float bootstrap[1] = {1000.0f};
  float returns[2];
  n_step_returns(rewards, terminals, bootstrap, 2, 1, 0.5f, returns);
  EXPECT_FLOAT_EQ(returns[1], 5.0f);
  EXPECT_FLOAT_EQ(returns[0], 2.5f);
}

// The loss in double, written from its definition, with the advantages given (held constant).
double reference_loss(const std::vector<double>& outputs, const int32_t* actions,
                      const float* returns, const std::vector<double>& advantages, int batch,
                      int action_count, const LossConfig& config) {
  const int width = action_count + 1;
  double total = 0.0;
  for (int b = 0; b < batch; ++b) {
    const double* z = &outputs[static_cast<size_t>(b * width)];
    double normaliser = 0.0;
    for (int j = 0; j < action_count; ++j)
      normaliser += std::exp(z[j]);
    double entropy = 0.0;
    for (int j = 0; j < action_count; ++j) {
      const double p = std::exp(z[j]) / normaliser;
      entropy -= p * std::log(p);
    }
    const double log_pi = z[actions[b]] - std::log(normaliser);
    const double error = returns[b] - z[action_count];
    total += -advantages[static_cast<size_t>(b)] * log_pi + config.value_coef * error * error -
             config.entropy_coef * entropy;
  }
  return total / batch;
}

void expect_gradient_matches_differences(const LossConfig& config) {
  const int batch = 6, actions = 4, width = actions + 1;
  Rng rng(7, 1);
  std::vector<float> outputs(static_cast<size_t>(batch * width));
  for (float& v : outputs)
    v = rng.uniform_float(-2.0f, 2.0f);
  int32_t taken[batch];
  float returns[batch];
  for (int b = 0; b < batch; ++b) {
    taken[b] = static_cast<int32_t>(rng.uniform_below(actions));
    returns[b] = rng.uniform_float(-3.0f, 3.0f);
  }
  // The advantages the policy term holds constant, normalised as the function does.
  std::vector<double> advantages(batch);
  double mean = 0.0, squares = 0.0;
  for (int b = 0; b < batch; ++b) {
    advantages[static_cast<size_t>(b)] =
        returns[b] - outputs[static_cast<size_t>(b * width + actions)];
    mean += advantages[static_cast<size_t>(b)];
    squares += advantages[static_cast<size_t>(b)] * advantages[static_cast<size_t>(b)];
  }
  if (config.normalise_advantage) {
    mean /= batch;
    const double spread = std::sqrt(squares / batch - mean * mean) + 1e-8;
    for (double& a : advantages)
      a = (a - mean) / spread;
  }
  std::vector<float> grad(outputs.size());
  LossStats stats;
  loss_gradient(outputs.data(), taken, returns, batch, actions, config, grad.data(), &stats);
  std::vector<double> point(outputs.begin(), outputs.end());
  const double h = 1e-5;
  for (size_t k = 0; k < point.size(); ++k) {
    std::vector<double> up = point, down = point;
    up[k] += h;
    down[k] -= h;
    const double numeric =
        (reference_loss(up, taken, returns, advantages, batch, actions, config) -
         reference_loss(down, taken, returns, advantages, batch, actions, config)) /
        (2 * h);
    EXPECT_NEAR(grad[k], numeric, 1e-5 + 1e-4 * std::fabs(numeric)) << "output " << k;
  }
  // The statistics are the loss's three terms.
  double entropy = 0.0, value = 0.0;
  for (int b = 0; b < batch; ++b) {
    const double error = returns[b] - point[static_cast<size_t>(b * width + actions)];
    value += error * error;
  }
  EXPECT_NEAR(stats.value_loss, value / batch, 1e-5);
  LossConfig only_entropy;
  only_entropy.value_coef = 0.0f;
  only_entropy.entropy_coef = 1.0f;
  const std::vector<double> zero(batch, 0.0);
  entropy = -reference_loss(point, taken, returns, zero, batch, actions, only_entropy);
  EXPECT_NEAR(stats.entropy, entropy, 1e-5);
}

TEST(LossGradient, MatchesFiniteDifferences) {
  LossConfig config;
  config.value_coef = 0.5f;
  config.entropy_coef = 0.05f;
  expect_gradient_matches_differences(config);
}

TEST(LossGradient, MatchesFiniteDifferencesWithNormalisedAdvantages) {
  LossConfig config;
  config.value_coef = 0.25f;
  config.entropy_coef = 0.01f;
  config.normalise_advantage = true;
  expect_gradient_matches_differences(config);
}

TEST(LossGradient, LargeLogitsStayFinite) {
  const float outputs[5] = {80.0f, -80.0f, 0.0f, 79.0f, 1.0f};
  const int32_t taken[1] = {1};
  const float returns[1] = {2.0f};
  float grad[5];
  LossStats stats;
  loss_gradient(outputs, taken, returns, 1, 4, LossConfig(), grad, &stats);
  for (float g : grad)
    EXPECT_TRUE(std::isfinite(g));
  EXPECT_TRUE(std::isfinite(stats.policy_loss));
  EXPECT_TRUE(std::isfinite(stats.entropy));
}

TEST(SampleAction, FrequenciesFollowTheSoftmax) {
  const float logits[4] = {0.5f, -1.0f, 1.5f, 0.0f};
  float pi[4];
  softmax(logits, 4, pi);
  double sum = 0.0;
  for (float p : pi)
    sum += p;
  EXPECT_NEAR(sum, 1.0, 1e-6);
  // exp(z_j) / sum exp(z), by hand: 1.6487, 0.3679, 4.4817, 1.0 over 7.4983.
  EXPECT_NEAR(pi[2], 4.48169 / 7.49829, 1e-5);
  Rng rng(3, 9);
  int counts[4] = {0, 0, 0, 0};
  const int draws = 200000;
  for (int i = 0; i < draws; ++i)
    ++counts[sample_action(logits, 4, rng)];
  for (int j = 0; j < 4; ++j) {
    // Four standard deviations of a binomial count.
    const double expected = draws * pi[j];
    EXPECT_NEAR(counts[j], expected, 4.0 * std::sqrt(expected * (1.0 - pi[j]))) << j;
  }
}

TEST(GreedyAction, FirstLargestLogit) {
  const float logits[4] = {0.1f, 0.7f, 0.7f, -2.0f};
  EXPECT_EQ(greedy_action(logits, 4), 1);
}

TEST(ClipGradientNorm, ScalesToTheBoundAndLeavesSmallerNormsAlone) {
  std::vector<float> g(1003);
  Rng rng(5, 2);
  for (float& v : g)
    v = rng.uniform_float(-1.0f, 1.0f);
  double naive = 0.0;
  for (float v : g)
    naive += static_cast<double>(v) * v;
  naive = std::sqrt(naive);
  const std::vector<float> before = g;
  EXPECT_NEAR(clip_gradient_norm(g.data(), g.size(), 0.0f), naive, 1e-4);
  EXPECT_EQ(g, before);  // 0: no clip
  EXPECT_NEAR(clip_gradient_norm(g.data(), g.size(), static_cast<float>(naive) * 2), naive, 1e-4);
  EXPECT_EQ(g, before);  // under the bound
  clip_gradient_norm(g.data(), g.size(), 0.5f);
  double after = 0.0;
  for (size_t i = 0; i < g.size(); ++i) {
    after += static_cast<double>(g[i]) * g[i];
    EXPECT_NEAR(g[i], before[i] * 0.5 / naive, 1e-6);
  }
  EXPECT_NEAR(std::sqrt(after), 0.5, 1e-5);
}

}  // namespace
}  // namespace rls::models::actor_critic
