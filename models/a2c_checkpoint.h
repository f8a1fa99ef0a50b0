// A2C checkpoints: the learner's whole state (its sections, models/a2c.h), the optimiser's step
// count and the protocol's score, so a run stopped and resumed ends with the same weights and
// scores as one that never stopped. Layout: magic "RLSA2CK1", version, then (checksummed) the
// configuration fields by name, each section as its name and byte count then its bytes, the
// protocol state, and the CRC32 of all that. Loading checks every field against the learner it
// loads into (by name, both values in the error), every section's name and size, the state's
// sanity and the CRC; a failed load leaves the learner unusable (the caller must not continue).
#pragma once

#include "models/a2c.h"
#include "models/a2c_protocol.h"
#include "models/checkpoint.h"
#include "runtime/byte_stream.h"
#include "runtime/status.h"

namespace rls::models {

constexpr uint32_t kA2cCheckpointVersion = 1;

Status save_a2c_checkpoint(A2c& learner, const A2cProtocolState& protocol,
                           const CheckpointField* task_fields, int task_field_count,
                           ByteSink& sink);

Status load_a2c_checkpoint(A2c& learner, A2cProtocolState* protocol,
                           const CheckpointField* task_fields, int task_field_count,
                           ByteSource& source);

}  // namespace rls::models
