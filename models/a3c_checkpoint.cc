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

Status read_a3c_networks(const A2cConfig& config, const CheckpointField* task_fields,
                         int task_field_count, ByteSource& in, float* shared, float* p,
                         bool* potential_trained) {
  int32_t progress[2] = {};
  static_assert(sizeof(progress) == A3c::kProgressBytes, "the progress section's layout");
  sectioned::WantedSection wanted[3] = {
      {"progress", progress, sizeof(progress), false},
      {"shared.parameters", shared,
       Network::parameter_count(config.actions + 1, config.history) * sizeof(float), false},
      {"p.parameters", p, Network::parameter_count(config.actions, config.history) * sizeof(float),
       false},
  };
  const int count = config.shaping ? 3 : 2;
  RLS_RETURN_IF_ERROR(sectioned::read_sections(kFormat, config, task_fields, task_field_count, in,
                                               wanted, count, nullptr));
  for (int i = 0; i < count; ++i) {
    if (!wanted[i].found) {
      return Status::Error(StatusCode::kDataLoss, "a3c checkpoint: no '%s' section",
                           wanted[i].name);
    }
  }
  if (progress[0] < 0 || progress[0] > 1 || (progress[0] == 1 && !config.shaping)) {
    return Status::Error(StatusCode::kDataLoss,
                         "a3c checkpoint: P trained %d: not a state a run reaches", progress[0]);
  }
  *potential_trained = progress[0] == 1;
  return Status::Ok();
}

}  // namespace rls::models
