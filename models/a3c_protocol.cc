#include "models/a3c_protocol.h"

namespace rls::models {

Status run_a3c_epoch(A3c& learner, const ProtocolConfig& config, A2cProtocolState& state,
                     const volatile std::sig_atomic_t* stop, A2cEpochResult* result) {
  RLS_RETURN_IF_ERROR(validate_protocol(config));
  *result = A2cEpochResult();
  const int64_t epoch_end = (state.epoch + 1) * config.steps_per_epoch;
  bool interrupted = false;
  RLS_RETURN_IF_ERROR(learner.train_until(epoch_end, stop, &interrupted));
  if (interrupted) {
    result->interrupted = true;
    return Status::Ok();
  }
  bool success = false;
  bool sampled_success = false;
  int steps = 0;
  RLS_RETURN_IF_ERROR(learner.test_session(config.test_steps, false, &success, &steps));
  RLS_RETURN_IF_ERROR(learner.test_session(config.test_steps, true, &sampled_success, nullptr));
  ++state.epoch;
  if (success) {
    ++state.score;
    if (state.first_success_epoch < 0) state.first_success_epoch = state.epoch;
  }
  if (sampled_success) ++state.sampled_score;
  const A2cCounters& counters = learner.counters();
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
  learner.reset_statistics();
  return Status::Ok();
}

}  // namespace rls::models
