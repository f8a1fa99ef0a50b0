// The paper's protocol: epochs of S training steps, each followed by a greedy test session from the
// start; the score at epoch e is the number of successful test sessions in epochs 1..e.
#pragma once

#include <cstdint>

#include "models/agent.h"
#include "runtime/environment.h"
#include "runtime/status.h"

namespace rls::models {

struct ProtocolConfig {
  int64_t steps_per_epoch = 2500;
  int test_steps = 100;
};

struct ProtocolState {
  int64_t epoch = 0;                 // epochs completed
  int64_t score = 0;                 // successful test sessions so far
  int64_t first_success_epoch = -1;  // -1 until the first success
};

struct EpochResult {
  int64_t epoch = 0;
  bool test_success = false;
  int test_steps = 0;
  int64_t score = 0;
  int64_t env_steps = 0;
  int64_t grad_steps = 0;
  int64_t target_updates = 0;
  float mean_loss = 0;  // mean summed-Huber minibatch loss of this epoch's gradient steps
  float epsilon = 0;    // at the end of the epoch
};

Status validate_protocol(const ProtocolConfig& config);

// Trains one epoch, runs its test session and advances `state`.
Status run_epoch(Agent& agent, Environment& env, const ProtocolConfig& config, ProtocolState& state,
                 EpochResult* result);

}  // namespace rls::models
