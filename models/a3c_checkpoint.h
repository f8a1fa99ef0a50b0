// A3C checkpoints, A2C's layout (models/actor_critic_checkpoint.h) with the magic "RLSA3CK1": the
// shared parameters and optimiser state, P, and every learner's environment state, frames,
// potential, stream and counters, taken with the learners paused between rollouts. A resumed run
// continues from there but is not bit-identical to one never stopped: the learners' interleaving
// is the scheduler's.
#pragma once

#include "models/a2c_protocol.h"
#include "models/a3c.h"
#include "models/checkpoint.h"
#include "runtime/byte_stream.h"
#include "runtime/status.h"

namespace rls::models {

constexpr uint32_t kA3cCheckpointVersion = 1;

Status save_a3c_checkpoint(A3c& learner, const A2cProtocolState& protocol,
                           const CheckpointField* task_fields, int task_field_count,
                           ByteSink& sink);

// A failed load leaves the learner unusable (the caller must not continue).
Status load_a3c_checkpoint(A3c& learner, A2cProtocolState* protocol,
                           const CheckpointField* task_fields, int task_field_count,
                           ByteSource& source);

// An A3C run's networks without its learners (export and eval): the shared actor-critic
// parameters, A2C's network (actions + 1 outputs, Network::parameter_count(actions + 1, history)
// floats into `shared`), and P's (parameter_count(actions, history) into `p`) when the run
// shapes and trained P; `potential_trained` says whether it did. Every check a resume makes of
// the file but those of the learners' environment states.
Status read_a3c_networks(const A2cConfig& config, const CheckpointField* task_fields,
                         int task_field_count, ByteSource& source, float* shared, float* p,
                         bool* potential_trained);

}  // namespace rls::models
