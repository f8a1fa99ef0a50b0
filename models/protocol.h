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
  // Optional: called after every `progress_every` training steps with the steps done in the epoch
  // (a terminal's progress line). It runs inside the training loop, so it must not allocate.
  void (*on_progress)(void* context, int64_t step_in_epoch) = nullptr;
  void* progress_context = nullptr;
  int64_t progress_every = 250;
};

struct ProtocolState {
  int64_t epoch = 0;                 // epochs completed
  int64_t score = 0;                 // successful test sessions so far
  int64_t first_success_epoch = -1;  // -1 until the first success
  // Where a stopped epoch stands: training steps already taken in it (0 between epochs), and the
  // task's state then (Environment::save_state), so that it resumes mid-episode.
  int64_t step_in_epoch = 0;
  int64_t env_state = 0;
};

struct EpochResult {
  int64_t epoch = 0;
  bool test_success = false;
  int test_steps = 0;
  int64_t score = 0;
  int64_t env_steps = 0;
  int64_t grad_steps = 0;
  int64_t target_updates = 0;
  float mean_loss = 0;       // mean summed-Huber minibatch loss of this epoch's gradient steps
  float epsilon = 0;         // at the end of the epoch
  bool interrupted = false;  // stopped by the stop flag before the epoch ended; nothing counted
};

Status validate_protocol(const ProtocolConfig& config);

// Trains one epoch (or the rest of a stopped one), runs its test session and advances `state`.
// When *stop becomes non-zero (a signal handler sets it) the epoch stops after the current step,
// with state.step_in_epoch and state.env_state saying where; calling again continues it exactly
// (or, on a task whose restore_state is kUnimplemented, restarts the episode that was in flight).
Status run_epoch(Agent& agent, Environment& env, const ProtocolConfig& config, ProtocolState& state,
                 const volatile int* stop, EpochResult* result);

}  // namespace rls::models
