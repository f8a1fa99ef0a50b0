#include "models/protocol.h"

namespace rls::models {

Status validate_protocol(const ProtocolConfig& config) {
  if (config.steps_per_epoch < 1 || config.steps_per_epoch > 100000000) {
    return Status::Error(StatusCode::kOutOfRange, "protocol: %lld steps per epoch outside 1..10^8",
                         static_cast<long long>(config.steps_per_epoch));
  }
  if (config.progress_every < 1) {
    return Status::Error(StatusCode::kOutOfRange,
                         "protocol: progress every %lld steps, must be >= 1",
                         static_cast<long long>(config.progress_every));
  }
  if (config.test_steps < 1 || config.test_steps > 1000000) {
    return Status::Error(StatusCode::kOutOfRange, "protocol: %d test steps outside 1..10^6",
                         config.test_steps);
  }
  return Status::Ok();
}

Status run_epoch(Agent& agent, Environment& env, const ProtocolConfig& config, ProtocolState& state,
                 const volatile int* stop, EpochResult* result) {
  RLS_RETURN_IF_ERROR(validate_protocol(config));
  AgentCounters& counters = agent.counters();
  *result = EpochResult();
  if (state.step_in_epoch < 0 || state.step_in_epoch >= config.steps_per_epoch) {
    return Status::Error(StatusCode::kOutOfRange, "protocol: step %lld of an epoch of %lld",
                         static_cast<long long>(state.step_in_epoch),
                         static_cast<long long>(config.steps_per_epoch));
  }
  if (state.step_in_epoch == 0) {
    counters.loss_accumulator = 0;
    counters.loss_count = 0;
    RLS_RETURN_IF_ERROR(agent.begin_episode(env));
  } else {
    const Status restored = env.restore_state(state.env_state);
    if (restored.code() == StatusCode::kUnimplemented) {
      // A task that cannot put its state back (an external program without save/restore)
      // starts the episode that was in flight again; the rest of the epoch is the same length.
      RLS_RETURN_IF_ERROR(agent.begin_episode(env));
    } else {
      RLS_RETURN_IF_ERROR(restored);
    }
  }
  for (int64_t step = state.step_in_epoch; step < config.steps_per_epoch; ++step) {
    if (stop != nullptr && *stop != 0) {
      state.step_in_epoch = step;
      state.env_state = env.save_state();
      result->interrupted = true;
      return Status::Ok();
    }
    bool episode_ended = false;
    // The epoch's budget ends the episode in progress; its last transition is stored as terminal.
    const bool last = step + 1 == config.steps_per_epoch;
    RLS_RETURN_IF_ERROR(agent.train_step(env, last, &episode_ended));
    if (config.on_progress != nullptr && (step + 1) % config.progress_every == 0) {
      config.on_progress(config.progress_context, step + 1);
    }
  }
  agent.end_episode();
  state.step_in_epoch = 0;
  state.env_state = 0;

  bool success = false;
  int steps = 0;
  RLS_RETURN_IF_ERROR(agent.test_session(env, config.test_steps, &success, &steps));
  ++state.epoch;
  if (success) {
    ++state.score;
    if (state.first_success_epoch < 0) state.first_success_epoch = state.epoch;
  }
  result->epoch = state.epoch;
  result->test_success = success;
  result->test_steps = steps;
  result->score = state.score;
  result->env_steps = counters.env_steps;
  result->grad_steps = counters.grad_steps;
  result->target_updates = counters.target_updates;
  result->mean_loss =
      counters.loss_count > 0
          ? static_cast<float>(counters.loss_accumulator / static_cast<double>(counters.loss_count))
          : 0.0f;
  result->epsilon = agent.epsilon();
  return Status::Ok();
}

}  // namespace rls::models
