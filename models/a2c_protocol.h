// The paper's protocol for A2C: epochs of S environment steps (every actor's step counts), each
// followed by test sessions from the task's start: greedy on the logits (what the firmware does,
// and what the score counts, as for DQN) and sampled from the policy. An epoch ends at the first
// lock-step that brings the environment steps to a multiple of S or past it, so with N actors an
// epoch is within N - 1 steps of S and the tests fall where DQN's do.
#pragma once

#include <cstdint>

#include "models/a2c.h"
#include "models/protocol.h"
#include "runtime/environment.h"
#include "runtime/status.h"

namespace rls::models {

struct A2cProtocolState {
  int64_t epoch = 0;          // epochs completed
  int64_t score = 0;          // successful greedy test sessions so far
  int64_t sampled_score = 0;  // successful sampled test sessions so far
  int64_t first_success_epoch = -1;
};

struct A2cEpochResult {
  int64_t epoch = 0;
  bool test_success = false;     // greedy
  bool sampled_success = false;  // sampled from the policy
  int test_steps = 0;
  int64_t score = 0;
  int64_t sampled_score = 0;
  int64_t env_steps = 0;
  int64_t updates = 0;
  int64_t episodes = 0;
  // Means over the epoch's updates.
  float policy_loss = 0, value_loss = 0, entropy = 0, grad_norm = 0;
  bool interrupted = false;  // stopped by the stop flag before the epoch ended; nothing counted
};

// An epoch's end, for A2C and A3C alike: the two test sessions' outcome counted into the score and
// the counters' means (the loss's terms and the gradient's norm) since the last reset into *result.
void record_a2c_epoch(bool success, bool sampled_success, int steps, const A2cCounters& counters,
                      A2cProtocolState& state, A2cEpochResult* result);

// Trains one epoch (or the rest of a stopped one) and runs its two test sessions. When *stop
// becomes non-zero the epoch stops after the current lock-step; calling again continues it.
Status run_a2c_epoch(A2c& learner, Environment& env, const ProtocolConfig& config,
                     A2cProtocolState& state, const volatile int* stop, A2cEpochResult* result);

}  // namespace rls::models
