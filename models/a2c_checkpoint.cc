#include "models/a2c_checkpoint.h"

#include "models/actor_critic_checkpoint.h"

namespace rls::models {
namespace {

constexpr sectioned::Format kFormat = {
    "a2c", {'R', 'L', 'S', 'A', '2', 'C', 'K', '1'}, kA2cCheckpointVersion};

}  // namespace

Status save_a2c_checkpoint(A2c& learner, const A2cProtocolState& protocol,
                           const CheckpointField* task_fields, int task_field_count,
                           ByteSink& out) {
  return sectioned::save(kFormat, learner, protocol, task_fields, task_field_count, out);
}

Status load_a2c_checkpoint(A2c& learner, A2cProtocolState* protocol,
                           const CheckpointField* task_fields, int task_field_count,
                           ByteSource& in) {
  return sectioned::load(kFormat, learner, protocol, task_fields, task_field_count, in);
}

}  // namespace rls::models
