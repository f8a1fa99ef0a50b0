#include "models/a3c_checkpoint.h"

#include "models/actor_critic_checkpoint.h"

namespace rls::models {
namespace {

constexpr sectioned::Format kFormat = {
    "a3c", {'R', 'L', 'S', 'A', '3', 'C', 'K', '1'}, kA3cCheckpointVersion};

}  // namespace

Status save_a3c_checkpoint(A3c& learner, const A2cProtocolState& protocol,
                           const CheckpointField* task_fields, int task_field_count,
                           ByteSink& out) {
  return sectioned::save(kFormat, learner, protocol, task_fields, task_field_count, out);
}

Status load_a3c_checkpoint(A3c& learner, A2cProtocolState* protocol,
                           const CheckpointField* task_fields, int task_field_count,
                           ByteSource& in) {
  return sectioned::load(kFormat, learner, protocol, task_fields, task_field_count, in);
}

}  // namespace rls::models
