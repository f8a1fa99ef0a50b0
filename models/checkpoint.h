// Checkpoints: the whole training state (Q, Q', P, the optimiser, the replay with its frames, the
// random streams, the counters and the protocol's score), so that a run stopped and resumed ends
// with the same weights and scores as one that never stopped. The byte layout is written down
// once, as the walk over the training state in checkpoint.cc that save_checkpoint writes and
// load_checkpoint reads back part by part. Loading checks the magic, the version, every
// configuration field against the agent it is loaded into (by name, with both values in the
// error), every count and index, and the CRC32 of the payload; a failed load leaves the agent
// unusable (the caller must not continue).
#pragma once

#include <cstdint>

#include "models/agent.h"
#include "models/protocol.h"
#include "runtime/byte_stream.h"
#include "runtime/status.h"

namespace rls::models {

// A named configuration value that must match between the file and the run that loads it
// (the task's fields, e.g. the grid size, beside the agent's own).
struct CheckpointField {
  const char* name;  // at most 31 chars
  double value;
};

constexpr uint32_t kCheckpointVersion = 1;

Status save_checkpoint(const Agent& agent, const ProtocolState& protocol,
                       const CheckpointField* task_fields, int task_field_count, ByteSink& sink);

Status load_checkpoint(Agent& agent, ProtocolState* protocol, const CheckpointField* task_fields,
                       int task_field_count, ByteSource& source);

}  // namespace rls::models
