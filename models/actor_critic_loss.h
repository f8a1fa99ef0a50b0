// The arithmetic of actor-critic learning on one rollout, apart from any network: n-step returns
// (the shaped reward inside them), the loss's gradient with respect to the network's outputs,
// the global gradient-norm clip, and drawing an action from the policy. The actor-critic network
// ends in actions + 1 outputs: the policy's logits, then the state's value (models/a2c.h).
//
// Rollouts are laid out step-major: row t * actors + i is actor i's step t.
#pragma once

#include <cstddef>
#include <cstdint>

#include "runtime/rng.h"

namespace rls::models::actor_critic {

struct LossConfig {
  float value_coef = 0.5f;     // c_v: weight of the value's squared error
  float entropy_coef = 0.01f;  // c_e: weight of the policy's entropy bonus
  // Advantages scaled to zero mean and unit variance over the batch before the policy term.
  bool normalise_advantage = false;
};

// The returns of a rollout of `steps` x `actors`:
//   R[t] = r[t] + gamma * R[t + 1] * (1 - terminal[t]),  R[steps] = bootstrap[i]
// rewards are the shaped rewards (r + F); terminal[t] is 1 where step t ended its actor's episode,
// cutting the sum there; bootstrap[i] is V(s_steps) of actor i.
void n_step_returns(const float* rewards, const uint8_t* terminals, const float* bootstrap,
                    int steps, int actors, float gamma, float* returns);

struct LossStats {
  double policy_loss = 0;  // mean of -A log pi(a | s)
  double value_loss = 0;   // mean of (R - V)^2
  double entropy = 0;      // mean of H(pi(. | s))
};

// d loss / d outputs for
//   loss = mean_b [ -A_b log pi(a_b | s_b) + c_v (R_b - V_b)^2 - c_e H(pi(. | s_b)) ],
// A_b = R_b - V_b held constant (the policy term does not move the value). outputs and grad are
// batch x (action_count + 1): logits, then the value.
void loss_gradient(const float* outputs, const int32_t* actions, const float* returns, int batch,
                   int action_count, const LossConfig& config, float* grad, LossStats* stats);

// pi = softmax(logits), computed from the largest logit down so no exponent overflows.
void softmax(const float* logits, int count, float* probabilities);

// An action drawn from softmax(logits) with one uniform of `rng`.
int sample_action(const float* logits, int count, Rng& rng);

// The first largest logit: the greedy action the firmware takes.
int greedy_action(const float* logits, int count);

// Scales `gradients` so that their L2 norm is at most max_norm (no clip when max_norm <= 0);
// returns the norm before. The sum runs in one fixed order whatever the thread count.
float clip_gradient_norm(float* gradients, size_t count, float max_norm);

}  // namespace rls::models::actor_critic
