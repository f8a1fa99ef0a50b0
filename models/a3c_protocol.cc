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
  record_a2c_epoch(success, sampled_success, steps, learner.counters(), state, result);
  learner.reset_statistics();
  return Status::Ok();
}

}  // namespace rls::models
