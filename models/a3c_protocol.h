// The paper's protocol for A3C, as for A2C (models/a2c_protocol.h): epochs of S environment steps
// counted over every learner, then a greedy and a sampled test session on the shared parameters
// with the learners paused. An epoch ends when the learners, each finishing the rollout it is in,
// have brought the steps to a multiple of S or past it (by less than actors x rollout).
#pragma once

#include <csignal>

#include "models/a2c_protocol.h"
#include "models/a3c.h"
#include "models/protocol.h"
#include "runtime/status.h"

namespace rls::models {

// Trains one epoch (or the rest of a stopped one) and runs its two test sessions. When *stop
// becomes non-zero the learners pause after their rollouts; calling again continues the epoch.
Status run_a3c_epoch(A3c& learner, const ProtocolConfig& config, A2cProtocolState& state,
                     const volatile std::sig_atomic_t* stop, A2cEpochResult* result);

}  // namespace rls::models
