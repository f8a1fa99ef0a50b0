#include "models/a2c_protocol.h"

namespace rls::models {

void record_a2c_epoch(bool success, bool sampled_success, int steps, const A2cCounters& counters,
                      A2cProtocolState& state, A2cEpochResult* result) {
  ++state.epoch;
  if (success) {
    ++state.score;
    if (state.first_success_epoch < 0) state.first_success_epoch = state.epoch;
  }
  if (sampled_success) ++state.sampled_score;
  result->epoch = state.epoch;
  result->test_success = success;
  result->sampled_success = sampled_success;
  result->test_steps = steps;
  result->score = state.score;
  result->sampled_score = state.sampled_score;
  result->env_steps = counters.env_steps;
  result->updates = counters.updates;
  result->episodes = counters.episodes;
  if (counters.statistic_count > 0) {
    const double n = static_cast<double>(counters.statistic_count);
    result->policy_loss = static_cast<float>(counters.policy_loss / n);
    result->value_loss = static_cast<float>(counters.value_loss / n);
    result->entropy = static_cast<float>(counters.entropy / n);
    result->grad_norm = static_cast<float>(counters.grad_norm / n);
  }
}

Status run_a2c_epoch(A2c& learner, Environment& env, const ProtocolConfig& config,
                     A2cProtocolState& state, const volatile int* stop, A2cEpochResult* result) {
  RLS_RETURN_IF_ERROR(validate_protocol(config));
  *result = A2cEpochResult();
  const int64_t epoch_end = (state.epoch + 1) * config.steps_per_epoch;
  while (learner.counters().env_steps < epoch_end) {
    if (stop != nullptr && *stop != 0) {
      result->interrupted = true;
      return Status::Ok();
    }
    RLS_RETURN_IF_ERROR(learner.step(env));
  }
  bool success = false;
  bool sampled_success = false;
  int steps = 0;
  RLS_RETURN_IF_ERROR(learner.test_session(env, config.test_steps, false, &success, &steps));
  RLS_RETURN_IF_ERROR(
      learner.test_session(env, config.test_steps, true, &sampled_success, nullptr));
  record_a2c_epoch(success, sampled_success, steps, learner.counters(), state, result);
  learner.reset_statistics();
  return Status::Ok();
}

}  // namespace rls::models
