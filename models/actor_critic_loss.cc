#include "models/actor_critic_loss.h"

#include <cmath>

namespace rls::models::actor_critic {

void n_step_returns(const float* rewards, const uint8_t* terminals, const float* bootstrap,
                    int steps, int actors, float gamma, float* returns) {
  for (int i = 0; i < actors; ++i) {
    float next = bootstrap[i];
    for (int t = steps - 1; t >= 0; --t) {
      const int row = t * actors + i;
      next = rewards[row] + (terminals[row] != 0 ? 0.0f : gamma * next);
      returns[row] = next;
    }
  }
}

void softmax(const float* logits, int count, float* probabilities) {
  float largest = logits[0];
  for (int j = 1; j < count; ++j)
    largest = logits[j] > largest ? logits[j] : largest;
  float sum = 0.0f;
  for (int j = 0; j < count; ++j) {
    probabilities[j] = std::exp(logits[j] - largest);
    sum += probabilities[j];
  }
  const float scale = 1.0f / sum;
  for (int j = 0; j < count; ++j)
    probabilities[j] *= scale;
}

int sample_action(const float* logits, int count, Rng& rng) {
  constexpr int kMaxActions = 64;
  float probabilities[kMaxActions];
  const int n = count < kMaxActions ? count : kMaxActions;
  softmax(logits, n, probabilities);
  const float u = rng.uniform_float();
  float cumulative = 0.0f;
  for (int j = 0; j + 1 < n; ++j) {
    cumulative += probabilities[j];
    if (u < cumulative) return j;
  }
  // What rounding leaves above the last partial sum belongs to the last action.
  return n - 1;
}

int greedy_action(const float* logits, int count) {
  int best = 0;
  for (int j = 1; j < count; ++j) {
    if (logits[j] > logits[best]) best = j;
  }
  return best;
}

void loss_gradient(const float* outputs, const int32_t* actions, const float* returns, int batch,
                   int action_count, const LossConfig& config, float* grad, LossStats* stats) {
  constexpr int kMaxActions = 64;
  const int width = action_count + 1;
  // The advantages' mean and spread, for their normalisation.
  double mean = 0.0, spread = 1.0;
  if (config.normalise_advantage && batch > 1) {
    double sum = 0.0, squares = 0.0;
    for (int b = 0; b < batch; ++b) {
      const double advantage = returns[b] - outputs[b * width + action_count];
      sum += advantage;
      squares += advantage * advantage;
    }
    mean = sum / batch;
    const double variance = squares / batch - mean * mean;
    spread = std::sqrt(variance > 0.0 ? variance : 0.0) + 1e-8;
  }
  LossStats totals;
  const float scale = 1.0f / static_cast<float>(batch);
  for (int b = 0; b < batch; ++b) {
    const float* logits = outputs + b * width;
    float* g = grad + b * width;
    const float value = logits[action_count];
    const float error = returns[b] - value;  // R - V
    const float advantage =
        config.normalise_advantage ? static_cast<float>((error - mean) / spread) : error;
    float pi[kMaxActions];
    softmax(logits, action_count, pi);
    // log pi from the logits (log-sum-exp), not log of a probability that may round to 0.
    float largest = logits[0];
    for (int j = 1; j < action_count; ++j)
      largest = logits[j] > largest ? logits[j] : largest;
    float sum = 0.0f;
    for (int j = 0; j < action_count; ++j)
      sum += std::exp(logits[j] - largest);
    const float log_normaliser = largest + std::log(sum);
    float entropy = 0.0f;
    float log_pi[kMaxActions];
    for (int j = 0; j < action_count; ++j) {
      log_pi[j] = logits[j] - log_normaliser;
      entropy -= pi[j] * log_pi[j];
    }
    const int taken = actions[b];
    // d(-A log pi_a)/dz_j = -A (1[j = a] - pi_j); d(-H)/dz_j = pi_j (log pi_j + H).
    for (int j = 0; j < action_count; ++j) {
      const float chosen = j == taken ? 1.0f : 0.0f;
      g[j] = scale *
             (-advantage * (chosen - pi[j]) + config.entropy_coef * pi[j] * (log_pi[j] + entropy));
    }
    g[action_count] = scale * 2.0f * config.value_coef * (value - returns[b]);
    totals.policy_loss += -static_cast<double>(advantage) * log_pi[taken];
    totals.value_loss += static_cast<double>(error) * error;
    totals.entropy += entropy;
  }
  if (stats != nullptr) {
    stats->policy_loss = totals.policy_loss / batch;
    stats->value_loss = totals.value_loss / batch;
    stats->entropy = totals.entropy / batch;
  }
}

float clip_gradient_norm(float* gradients, size_t count, float max_norm) {
  // Eight partial sums in double: fast enough for 1.7 M gradients, and always the same order.
  double partial[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  size_t i = 0;
  for (; i + 8 <= count; i += 8) {
    for (int lane = 0; lane < 8; ++lane) {
      const double g = gradients[i + lane];
      partial[lane] += g * g;
    }
  }
  for (; i < count; ++i)
    partial[0] += static_cast<double>(gradients[i]) * gradients[i];
  const double squares = ((partial[0] + partial[1]) + (partial[2] + partial[3])) +
                         ((partial[4] + partial[5]) + (partial[6] + partial[7]));
  const float norm = static_cast<float>(std::sqrt(squares));
  if (max_norm > 0.0f && norm > max_norm) {
    const float scale = max_norm / norm;
    for (size_t j = 0; j < count; ++j)
      gradients[j] *= scale;
  }
  return norm;
}

}  // namespace rls::models::actor_critic
